//! The uploaded geofence (MAV_MISSION_TYPE_FENCE): the items kept as they came, so a
//! download returns them unchanged, and the zones they describe.
//!
//! PX4's encoding: each polygon vertex is one MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION or
//! _EXCLUSION item whose param1 is the polygon's vertex count, the same on every vertex of
//! the polygon, its vertices consecutive; a circle is one NAV_FENCE_CIRCLE_INCLUSION or
//! _EXCLUSION item whose param1 is the radius; NAV_FENCE_RETURN_POINT is stored and not
//! used, as in PX4. Only the global frames place a point.

use super::polygon::{self, PolygonFault};
use super::zone::{Shape, Zone};
use crate::vehicle::geo::TangentPlane;
use crate::vehicle::mission::{MissionError, MissionItem};

/// MAV_CMD_NAV_FENCE_RETURN_POINT.
pub const FENCE_RETURN_POINT: u16 = 5000;
/// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION.
pub const FENCE_POLYGON_INCLUSION: u16 = 5001;
/// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION.
pub const FENCE_POLYGON_EXCLUSION: u16 = 5002;
/// MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION.
pub const FENCE_CIRCLE_INCLUSION: u16 = 5003;
/// MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION.
pub const FENCE_CIRCLE_EXCLUSION: u16 = 5004;

/// Most fence items stored: PX4's DM_KEY_FENCE_POINTS_MAX; it also bounds the quadratic
/// crossing-edge check of a polygon.
pub const MAX_FENCE_ITEMS: u16 = 64;

/// Largest circle radius accepted, m: the reach of any target (a larger inclusion circle
/// fences nothing a command could reach; a larger exclusion circle is a typing error).
const MAX_RADIUS: f64 = 10_000.0;

/// The stored geofence.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GeoFence {
    items: Vec<MissionItem>,
    zones: Vec<Zone>,
}

impl GeoFence {
    /// The items, as uploaded.
    pub fn items(&self) -> &[MissionItem] {
        &self.items
    }

    /// The zones, in upload order.
    pub fn zones(&self) -> &[Zone] {
        &self.zones
    }

    /// The zones, to mark the ones not enforced after an upload.
    pub fn zones_mut(&mut self) -> &mut [Zone] {
        &mut self.zones
    }

    /// Replaces the fence with `items` if they decode; the old fence stays otherwise.
    pub fn upload(
        &mut self,
        items: Vec<MissionItem>,
        plane: &TangentPlane,
    ) -> Result<(), MissionError> {
        let zones = decode(&items, plane)?;
        *self = GeoFence { items, zones };
        Ok(())
    }

    /// Removes every item.
    pub fn clear(&mut self) {
        *self = GeoFence::default();
    }
}

/// Why the vertices of one polygon are refused.
fn polygon_error(first: u16, last: u16, fault: PolygonFault) -> MissionError {
    let what = match fault {
        PolygonFault::TooFewVertices => "too few vertices (at least 3)".to_string(),
        PolygonFault::NotFinite => "a vertex is not a finite position".to_string(),
        PolygonFault::CrossingEdges(a, b) => format!(
            "edges {a} and {b} cross (from vertex {a} and from vertex {b}): not a simple polygon"
        ),
        PolygonFault::Degenerate => "no area (vertices repeated or on one line)".to_string(),
    };
    MissionError::Geometry {
        what: format!("polygon (items {first}-{last}): {what}"),
        result: 1,
    }
}

/// The zones `items` describe, checked: every item a fence command in a global frame on the
/// globe, every polygon whole (its vertex count repeated on each of its consecutive
/// vertices) and simple, every radius positive and finite.
pub fn decode(items: &[MissionItem], plane: &TangentPlane) -> Result<Vec<Zone>, MissionError> {
    if items.len() > usize::from(MAX_FENCE_ITEMS) {
        return Err(MissionError::TooMany {
            count: items.len(),
            limit: MAX_FENCE_ITEMS,
        });
    }
    let mut zones = Vec::new();
    let mut seq = 0usize;
    while seq < items.len() {
        let it = &items[seq];
        let s = seq as u16;
        match it.command {
            FENCE_RETURN_POINT => {
                it.check_global(s)?;
                seq += 1;
            }
            FENCE_POLYGON_INCLUSION | FENCE_POLYGON_EXCLUSION => {
                let count = it.params[0];
                if !count.is_finite() || count < 0.0 || count > f32::from(MAX_FENCE_ITEMS) {
                    return Err(MissionError::OutOfRange {
                        seq: s,
                        what: "param1 (vertex count)",
                        result: 6,
                    });
                }
                // PX4 rounds the count to the nearest integer
                let n = (count + 0.5) as usize;
                let last = (seq + n.max(1) - 1).min(items.len() - 1) as u16;
                if n < 3 {
                    return Err(polygon_error(s, last, PolygonFault::TooFewVertices));
                }
                if seq + n > items.len() {
                    return Err(MissionError::Geometry {
                        what: format!(
                            "polygon from item {s}: {n} vertices announced, {} items left",
                            items.len() - seq
                        ),
                        result: 6,
                    });
                }
                let mut vertices = Vec::with_capacity(n);
                for (k, v) in items[seq..seq + n].iter().enumerate() {
                    let vs = (seq + k) as u16;
                    let same = v.command == it.command && (v.params[0] + 0.5) as usize == n;
                    if !same || !v.params[0].is_finite() {
                        return Err(MissionError::Geometry {
                            what: format!(
                                "item {vs}: vertex {k} of the polygon from item {s} ({n} \
                                 vertices) has command {} and vertex count {}",
                                v.command, v.params[0]
                            ),
                            result: 6,
                        });
                    }
                    v.check_global(vs)?;
                    vertices.push(v.horizontal(plane));
                }
                polygon::check(&vertices).map_err(|f| polygon_error(s, last, f))?;
                zones.push(Zone {
                    shape: Shape::Polygon(vertices),
                    inclusion: it.command == FENCE_POLYGON_INCLUSION,
                    items: (s, last),
                    enforced: true,
                });
                seq += n;
            }
            FENCE_CIRCLE_INCLUSION | FENCE_CIRCLE_EXCLUSION => {
                it.check_global(s)?;
                let radius = f64::from(it.params[0]);
                if !(radius > 0.0 && radius <= MAX_RADIUS) {
                    return Err(MissionError::OutOfRange {
                        seq: s,
                        what: "param1 (circle radius)",
                        result: 6,
                    });
                }
                zones.push(Zone {
                    shape: Shape::Circle {
                        center: it.horizontal(plane),
                        radius,
                    },
                    inclusion: it.command == FENCE_CIRCLE_INCLUSION,
                    items: (s, s),
                    enforced: true,
                });
                seq += 1;
            }
            command => return Err(MissionError::Unsupported { seq: s, command }),
        }
    }
    Ok(zones)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    /// A fence item at `north`, `east` m from the plane's origin.
    pub(crate) fn at(command: u16, param1: f32, north: f64, east: f64) -> MissionItem {
        let g = TangentPlane::default().to_geodetic(&Vector3::new(north, east, 0.0));
        MissionItem {
            frame: 5,
            command,
            autocontinue: false,
            params: [param1, 0.0, 0.0, 0.0],
            x: (g.lat_deg * 1e7).round() as i32,
            y: (g.lon_deg * 1e7).round() as i32,
            z: 0.0,
        }
    }

    fn square(command: u16, half: f64) -> Vec<MissionItem> {
        [(-half, -half), (half, -half), (half, half), (-half, half)]
            .iter()
            .map(|&(n, e)| at(command, 4.0, n, e))
            .collect()
    }

    fn refusal(items: &[MissionItem]) -> (u8, String) {
        let e = decode(items, &TangentPlane::default()).expect_err("refused");
        (e.result(), e.to_string())
    }

    #[test]
    fn a_square_inclusion_and_a_circle_exclusion_decode_in_order() {
        let mut items = square(FENCE_POLYGON_INCLUSION, 50.0);
        items.push(at(FENCE_CIRCLE_EXCLUSION, 10.0, 20.0, 0.0));
        let zones = decode(&items, &TangentPlane::default()).unwrap();
        assert_eq!(zones.len(), 2);
        assert_eq!(zones[0].name(), "inclusion polygon (items 0-3)");
        assert_eq!(zones[1].name(), "exclusion circle (item 4)");
        let p = |n, e| Vector2::new(n, e);
        // the square's corners land within a centimetre of where they were put
        let Shape::Polygon(v) = &zones[0].shape else {
            panic!()
        };
        assert!((v[2] - p(50.0, 50.0)).norm() < 0.02, "{}", v[2]);
        assert!(zones[0].allows(&p(49.0, -49.0)) && !zones[0].allows(&p(51.0, 0.0)));
        assert!(!zones[1].allows(&p(25.0, 5.0)) && zones[1].allows(&p(25.0, 11.0)));
    }

    #[test]
    fn hostile_fences_are_refused_with_px4_s_results_naming_the_items() {
        // one vertex, two vertices: PX4's "too few vertices" is MAV_MISSION_ERROR
        let one = [at(FENCE_POLYGON_INCLUSION, 1.0, 0.0, 0.0)];
        assert_eq!(
            refusal(&one),
            (
                1,
                "polygon (items 0-0): too few vertices (at least 3)".into()
            )
        );
        let mut bow = square(FENCE_POLYGON_EXCLUSION, 10.0);
        bow.swap(1, 2);
        let (r, why) = refusal(&bow);
        assert_eq!(r, 1);
        assert!(why.contains("items 0-3") && why.contains("cross"), "{why}");
        // vertex counts that disagree, or run past the end
        let mut short = square(FENCE_POLYGON_INCLUSION, 10.0);
        short[2].params[0] = 3.0;
        assert_eq!(refusal(&short).0, 6);
        assert_eq!(refusal(&square(FENCE_POLYGON_INCLUSION, 10.0)[..3]).0, 6);
        let mut mixed = square(FENCE_POLYGON_INCLUSION, 10.0);
        mixed[3].command = FENCE_POLYGON_EXCLUSION;
        assert!(refusal(&mixed).1.contains("item 3"));
        for bad in [f32::NAN, f32::INFINITY, -4.0, 1e9] {
            let mut s = square(FENCE_POLYGON_INCLUSION, 10.0);
            s[0].params[0] = bad;
            assert_eq!(refusal(&s).0, 6, "{bad}");
        }
        // circles: radius by param1; frames, globe and commands as for missions
        for bad in [0.0, -5.0, f32::NAN, f32::INFINITY, 1e7] {
            assert_eq!(refusal(&[at(FENCE_CIRCLE_INCLUSION, bad, 0.0, 0.0)]).0, 6);
        }
        let mut local = at(FENCE_CIRCLE_INCLUSION, 5.0, 0.0, 0.0);
        local.frame = 1;
        assert_eq!(refusal(&[local]).0, 2);
        let mut off = at(FENCE_CIRCLE_INCLUSION, 5.0, 0.0, 0.0);
        off.x = 950_000_000;
        assert_eq!(refusal(&[off]).0, 9);
        assert_eq!(refusal(&[at(16, 5.0, 0.0, 0.0)]).0, 3);
        let many = vec![at(FENCE_CIRCLE_INCLUSION, 5.0, 0.0, 0.0); 65];
        assert_eq!(refusal(&many).0, 4);
        // a refused upload keeps the fence there was
        let mut fence = GeoFence::default();
        let plane = TangentPlane::default();
        fence
            .upload(square(FENCE_POLYGON_INCLUSION, 10.0), &plane)
            .unwrap();
        assert!(fence.upload(one.to_vec(), &plane).is_err());
        assert_eq!(fence.items().len(), 4);
    }
}
