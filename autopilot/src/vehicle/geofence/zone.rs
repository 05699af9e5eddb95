//! One area of an uploaded geofence: a polygon or a circle, to stay inside (inclusion) or
//! out of (exclusion), on the local tangent plane, with the upload items it came from so a
//! refusal can name it.

use super::polygon;
use nalgebra::Vector2;

/// The outline of a zone, north and east in metres on the vehicle's tangent plane.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A simple polygon (checked at upload).
    Polygon(Vec<Vector2<f64>>),
    /// A circle.
    Circle {
        /// Centre.
        center: Vector2<f64>,
        /// Radius, m (positive, finite).
        radius: f64,
    },
}

/// One fence area.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// Its outline.
    pub shape: Shape,
    /// Stay inside (true) or outside (false).
    pub inclusion: bool,
    /// The first and last upload items that define it.
    pub items: (u16, u16),
    /// Whether it is enforced: PX4 keeps but ignores a zone that did not contain home (or,
    /// in flight, the vehicle) when it was uploaded.
    pub enforced: bool,
}

impl Zone {
    /// Whether the horizontal point `p` lies inside the outline.
    pub fn covers(&self, p: &Vector2<f64>) -> bool {
        match &self.shape {
            Shape::Polygon(v) => polygon::contains(v, p),
            Shape::Circle { center, radius } => (p - center).norm_squared() < radius * radius,
        }
    }

    /// Whether `p` is where this zone allows the vehicle.
    pub fn allows(&self, p: &Vector2<f64>) -> bool {
        self.covers(p) == self.inclusion
    }

    /// The zone as an operator would name it: "inclusion polygon (items 0-3)".
    pub fn name(&self) -> String {
        let kind = if self.inclusion {
            "inclusion"
        } else {
            "exclusion"
        };
        let shape = match self.shape {
            Shape::Polygon(_) => "polygon",
            Shape::Circle { .. } => "circle",
        };
        let (a, b) = self.items;
        if a == b {
            format!("{kind} {shape} (item {a})")
        } else {
            format!("{kind} {shape} (items {a}-{b})")
        }
    }

    /// Why `p` is not allowed by this zone, if it is not: "outside the geofence inclusion
    /// polygon (items 0-3)".
    pub fn refuses(&self, p: &Vector2<f64>) -> Option<String> {
        if !self.enforced || self.allows(p) {
            return None;
        }
        let side = if self.inclusion { "outside" } else { "inside" };
        Some(format!("{side} the geofence {}", self.name()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_allows_inside_or_outside_by_its_kind_and_names_itself() {
        let mut z = Zone {
            shape: Shape::Circle {
                center: Vector2::new(10.0, 0.0),
                radius: 5.0,
            },
            inclusion: true,
            items: (4, 4),
            enforced: true,
        };
        assert!(z.allows(&Vector2::new(12.0, 3.0)));
        assert_eq!(
            z.refuses(&Vector2::new(10.0, 5.5)).as_deref(),
            Some("outside the geofence inclusion circle (item 4)")
        );
        z.inclusion = false;
        assert!(z.allows(&Vector2::new(10.0, 5.5)));
        assert_eq!(
            z.refuses(&Vector2::new(9.0, 1.0)).as_deref(),
            Some("inside the geofence exclusion circle (item 4)")
        );
        z.enforced = false;
        assert_eq!(z.refuses(&Vector2::new(9.0, 1.0)), None);
    }
}
