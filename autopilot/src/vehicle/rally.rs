//! Rally points (MAV_MISSION_TYPE_RALLY, PX4's "safe points"): where RTL may land instead of
//! home, chosen by RTL_TYPE as PX4 v1.15 chooses.
//!
//! Each point is one MAV_CMD_NAV_RALLY_POINT item in a global frame; its altitude is the
//! destination's (above home in the relative frames, AMSL otherwise), so RTL climbs to
//! RTL_RETURN_ALT and descends to RTL_DESCEND_ALT above it, as above home.

use super::geo::TangentPlane;
use super::mission::{MissionError, MissionItem};
use nalgebra::Vector3;

/// MAV_CMD_NAV_RALLY_POINT.
pub const NAV_RALLY_POINT: u16 = 5100;

/// Most rally points stored: PX4's DM_KEY_SAFE_POINTS_MAX.
pub const MAX_RALLY_POINTS: u16 = 8;

/// Highest or lowest rally altitude accepted, m: the reach of any target.
const MAX_ALTITUDE: f64 = 10_000.0;

/// The stored rally points, as uploaded.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RallyPoints {
    items: Vec<MissionItem>,
}

/// Where an RTL goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Destination {
    /// Home.
    Home,
    /// Rally point `index` (upload order).
    Rally(usize),
}

impl RallyPoints {
    /// Replaces the points with `items` if every one is a rally point the vehicle can place.
    pub fn upload(&mut self, items: Vec<MissionItem>) -> Result<(), MissionError> {
        if items.len() > usize::from(MAX_RALLY_POINTS) {
            return Err(MissionError::TooMany {
                count: items.len(),
                limit: MAX_RALLY_POINTS,
            });
        }
        for (seq, it) in items.iter().enumerate() {
            let seq = seq as u16;
            if it.command != NAV_RALLY_POINT {
                return Err(MissionError::Unsupported {
                    seq,
                    command: it.command,
                });
            }
            it.check_global(seq)?;
            let z = f64::from(it.z);
            if !z.is_finite() || z.abs() > MAX_ALTITUDE {
                return Err(MissionError::OutOfRange {
                    seq,
                    what: "z (altitude)",
                    result: 11,
                });
            }
        }
        self.items = items;
        Ok(())
    }

    /// Removes every point.
    pub fn clear(&mut self) {
        self.items.clear();
    }

    /// The items, as uploaded.
    pub fn items(&self) -> &[MissionItem] {
        &self.items
    }

    /// The world points (NED, m): relative altitudes above `home`.
    pub fn points(&self, plane: &TangentPlane, home: &Vector3<f64>) -> Vec<Vector3<f64>> {
        self.items
            .iter()
            .map(|it| {
                let xy = it.horizontal(plane);
                let z = f64::from(it.z);
                let down = if matches!(it.frame, 3 | 6) {
                    home.z - z
                } else {
                    plane.origin().alt_m - z
                };
                Vector3::new(xy.x, xy.y, down)
            })
            .collect()
    }
}

/// The destination of an RTL from `here` for RTL_TYPE `rtl_type`, by horizontal distance as
/// PX4 measures it: 0 and 3, the closest of home and the rally points; 1, the closest rally
/// point, home only if there is none; 2 (the mission path, which this vehicle does not fly
/// backwards) and anything else, home.
pub fn choose(
    rtl_type: i64,
    here: &Vector3<f64>,
    home: &Vector3<f64>,
    points: &[Vector3<f64>],
) -> (Destination, Vector3<f64>) {
    let dist = |p: &Vector3<f64>| (p - here).xy().norm();
    let closest_rally = points
        .iter()
        .enumerate()
        .min_by(|a, b| dist(a.1).total_cmp(&dist(b.1)));
    match (rtl_type, closest_rally) {
        (0 | 3, Some((i, p))) if dist(p) < dist(home) => (Destination::Rally(i), *p),
        (1, Some((i, p))) => (Destination::Rally(i), *p),
        _ => (Destination::Home, *home),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(frame: u8, north: f64, east: f64, z: f32) -> MissionItem {
        let g = TangentPlane::default().to_geodetic(&Vector3::new(north, east, 0.0));
        MissionItem {
            frame,
            command: NAV_RALLY_POINT,
            autocontinue: false,
            params: [0.0; 4],
            x: (g.lat_deg * 1e7).round() as i32,
            y: (g.lon_deg * 1e7).round() as i32,
            z,
        }
    }

    #[test]
    fn rtl_type_picks_home_or_the_closest_rally_point() {
        let home = Vector3::new(0.0, 0.0, 0.0);
        let r = [
            Vector3::new(100.0, 0.0, 0.0),
            Vector3::new(0.0, -40.0, -5.0),
        ];
        let near_first = Vector3::new(90.0, 0.0, -20.0);
        let near_home = Vector3::new(5.0, 5.0, -20.0);
        let near_second = Vector3::new(0.0, -30.0, -20.0);
        assert_eq!(choose(0, &near_first, &home, &r).0, Destination::Rally(0));
        assert_eq!(
            choose(0, &near_second, &home, &r),
            (Destination::Rally(1), r[1])
        );
        assert_eq!(choose(0, &near_home, &home, &r).0, Destination::Home);
        assert_eq!(choose(3, &near_home, &home, &r).0, Destination::Home);
        // 1: never home while there is a rally point
        assert_eq!(choose(1, &near_home, &home, &r).0, Destination::Rally(1));
        assert_eq!(choose(1, &near_home, &home, &[]).0, Destination::Home);
        // 2: rally points are not considered
        assert_eq!(choose(2, &near_first, &home, &r).0, Destination::Home);
        assert_eq!(choose(0, &near_first, &home, &[]).0, Destination::Home);
    }

    #[test]
    fn points_are_placed_by_their_frame_and_bad_ones_refused() {
        let plane = TangentPlane::default();
        let mut rally = RallyPoints::default();
        let home = Vector3::new(0.0, 0.0, -3.0);
        rally
            .upload(vec![point(3, 30.0, 40.0, 5.0), point(0, -10.0, 0.0, 500.0)])
            .unwrap();
        let p = rally.points(&plane, &home);
        assert!(
            (p[0] - Vector3::new(30.0, 40.0, -8.0)).norm() < 0.02,
            "{}",
            p[0]
        );
        assert!(
            (p[1] - Vector3::new(-10.0, 0.0, -12.0)).norm() < 0.02,
            "{}",
            p[1]
        );
        let refused = |it: MissionItem| rally.clone().upload(vec![it]).unwrap_err().result();
        let mut wp = point(3, 0.0, 0.0, 0.0);
        wp.command = 16;
        assert_eq!(refused(wp), 3);
        assert_eq!(refused(point(1, 0.0, 0.0, 0.0)), 2);
        assert_eq!(refused(point(3, 0.0, 0.0, f32::NAN)), 11);
        assert_eq!(refused(point(3, 0.0, 0.0, 1e6)), 11);
        let mut off = point(3, 0.0, 0.0, 0.0);
        off.y = i32::MIN;
        assert_eq!(refused(off), 10);
        assert_eq!(
            rally
                .clone()
                .upload(vec![point(3, 0.0, 0.0, 0.0); 9])
                .unwrap_err()
                .result(),
            4
        );
        assert_eq!(
            rally.items().len(),
            2,
            "a refused upload keeps the points there were"
        );
    }
}
