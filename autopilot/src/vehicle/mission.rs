//! Mission storage: the items a ground station uploaded, kept as they came so a download
//! returns them unchanged, and read as flight targets when flown.

use super::geo::{Geodetic, TangentPlane};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// MAV_CMD_NAV_WAYPOINT.
pub const NAV_WAYPOINT: u16 = 16;
/// MAV_CMD_NAV_LOITER_UNLIM.
pub const NAV_LOITER_UNLIM: u16 = 17;
/// MAV_CMD_NAV_LOITER_TIME.
pub const NAV_LOITER_TIME: u16 = 19;
/// MAV_CMD_NAV_RETURN_TO_LAUNCH.
pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
/// MAV_CMD_NAV_LAND.
pub const NAV_LAND: u16 = 21;
/// MAV_CMD_NAV_TAKEOFF.
pub const NAV_TAKEOFF: u16 = 22;
/// MAV_CMD_DO_CHANGE_SPEED.
pub const DO_CHANGE_SPEED: u16 = 178;

/// Where an item's coordinates are measured from (MAV_FRAME, both numberings folded).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ItemFrame {
    /// Latitude, longitude, altitude AMSL (MAV_FRAME_GLOBAL 0 / GLOBAL_INT 5).
    Global,
    /// Latitude, longitude, altitude above home (3 / 6; terrain frames 10 / 11 read the same
    /// over the flat simulated ground).
    GlobalRelative,
    /// North, east, down in metres from the vehicle's local origin (MAV_FRAME_LOCAL_NED 1).
    LocalNed,
    /// No position: a DO command (MAV_FRAME_MISSION 2).
    Mission,
}

impl ItemFrame {
    /// The frame a MAV_FRAME number stands for, if the vehicle flies it.
    pub fn from_mav(frame: u8) -> Option<ItemFrame> {
        match frame {
            0 | 5 => Some(ItemFrame::Global),
            3 | 6 | 10 | 11 => Some(ItemFrame::GlobalRelative),
            1 => Some(ItemFrame::LocalNed),
            2 => Some(ItemFrame::Mission),
            _ => None,
        }
    }
}

/// One mission item as MISSION_ITEM_INT carries it (MISSION_ITEM's degrees are scaled by 1e7
/// on the way in and back on the way out).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissionItem {
    /// MAV_FRAME number as uploaded.
    pub frame: u8,
    /// MAV_CMD.
    pub command: u16,
    /// Continue to the next item when this one is reached.
    pub autocontinue: bool,
    /// param1..param4.
    pub params: [f32; 4],
    /// Latitude ·1e7 (global frames) or x ·1e4 m (local frame).
    pub x: i32,
    /// Longitude ·1e7 or y ·1e4 m.
    pub y: i32,
    /// Altitude, m, or z (local frame).
    pub z: f32,
}

/// Why an upload was refused, as MISSION_ACK reports it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MissionError {
    /// An item's command is not one this vehicle flies (MAV_MISSION_UNSUPPORTED).
    #[error("mission item {seq}: command {command} is not supported")]
    Unsupported {
        /// Item index.
        seq: u16,
        /// Its MAV_CMD.
        command: u16,
    },
    /// An item's frame is not one this vehicle flies (MAV_MISSION_UNSUPPORTED_FRAME).
    #[error("mission item {seq}: frame {frame} is not supported")]
    UnsupportedFrame {
        /// Item index.
        seq: u16,
        /// Its MAV_FRAME.
        frame: u8,
    },
    /// A coordinate or parameter is not a number (MAV_MISSION_INVALID).
    #[error("mission item {seq}: {what} is not a finite number")]
    Invalid {
        /// Item index.
        seq: u16,
        /// Which value.
        what: &'static str,
    },
    /// More items than the vehicle stores (MAV_MISSION_NO_SPACE).
    #[error("{count} items, at most {limit} fit")]
    TooMany {
        /// Items offered.
        count: usize,
        /// Most the store holds.
        limit: u16,
    },
    /// Items that are each valid but together describe nothing the vehicle can use: a fence
    /// polygon with too few vertices or crossing edges (MAV_MISSION_ERROR, as PX4 answers a
    /// polygon of fewer than three vertices), or vertices that disagree on their polygon's
    /// vertex count (MAV_MISSION_INVALID_PARAM1).
    #[error("{what}")]
    Geometry {
        /// What is wrong, naming the items.
        what: String,
        /// The MAV_MISSION_RESULT.
        result: u8,
    },
    /// A coordinate or parameter is a number the vehicle cannot fly: off the globe, beyond the
    /// reach, a speed that is not positive (MAV_MISSION_INVALID_PARAM1..7 by field).
    #[error("mission item {seq}: {what} is out of range")]
    OutOfRange {
        /// Item index.
        seq: u16,
        /// Which value.
        what: &'static str,
        /// The MAV_MISSION_RESULT naming the field.
        result: u8,
    },
}

impl MissionError {
    /// The MAV_MISSION_RESULT a MISSION_ACK reports this refusal with.
    pub fn result(&self) -> u8 {
        match self {
            MissionError::Unsupported { .. } => 3,
            MissionError::UnsupportedFrame { .. } => 2,
            MissionError::Invalid { .. } => 5,
            MissionError::OutOfRange { result, .. } | MissionError::Geometry { result, .. } => {
                *result
            }
            MissionError::TooMany { .. } => 4,
        }
    }
}

/// Most items a mission may hold: PX4's order of magnitude, and a bound on what one upload
/// makes the link allocate (a MISSION_COUNT of 65,535 would otherwise be taken at its word).
pub const MAX_MISSION_ITEMS: u16 = 1000;

/// Farthest a local-frame item may lie from the local origin, and the highest altitude of
/// any item, m: the same reach as a reposition, so a mission cannot fly where a command can't.
const MAX_ITEM_REACH: f64 = 10_000.0;

impl MissionItem {
    /// Whether this item moves the vehicle somewhere (its position matters).
    pub fn is_nav(&self) -> bool {
        matches!(
            self.command,
            NAV_WAYPOINT | NAV_LOITER_UNLIM | NAV_LOITER_TIME | NAV_LAND | NAV_TAKEOFF
        )
    }

    /// Checks that the vehicle can fly item `seq`.
    pub fn check(&self, seq: u16) -> Result<(), MissionError> {
        let supported =
            self.is_nav() || matches!(self.command, NAV_RETURN_TO_LAUNCH | DO_CHANGE_SPEED);
        if !supported {
            return Err(MissionError::Unsupported {
                seq,
                command: self.command,
            });
        }
        if ItemFrame::from_mav(self.frame).is_none() {
            return Err(MissionError::UnsupportedFrame {
                seq,
                frame: self.frame,
            });
        }
        if self.is_nav() && !self.z.is_finite() {
            return Err(MissionError::Invalid { seq, what: "z" });
        }
        let out = |what, result| Err(MissionError::OutOfRange { seq, what, result });
        if self.is_nav() {
            let local = self.frame == 1;
            let (x, y) = (f64::from(self.x), f64::from(self.y));
            if local && (x * 1e-4).hypot(y * 1e-4) > MAX_ITEM_REACH {
                return out("x, y (local position)", 9);
            }
            if !local {
                self.check_lat_lon(seq)?;
            }
            if f64::from(self.z).abs() > MAX_ITEM_REACH {
                return out("z (altitude)", 11);
            }
            // param1 is the hold time; NaN means "default"
            let hold = self.params[0];
            if !hold.is_nan() && !(0.0..=3600.0).contains(&hold) {
                return out("param1 (hold time)", 6);
            }
        }
        if self.command == DO_CHANGE_SPEED {
            let speed = self.params[1];
            // −1 is MAVLink's "no change"; a speed above MPC_XY_VEL_MAX is stored and flown at
            // the limit, as PX4 does (the vehicle warns when it stores and when it flies it)
            if !(speed == -1.0 || speed > 0.0 && speed.is_finite()) {
                return out("param2 (speed)", 7);
            }
        }
        Ok(())
    }

    /// Checks that a global item's latitude and longitude are on the globe.
    fn check_lat_lon(&self, seq: u16) -> Result<(), MissionError> {
        let out = |what, result| Err(MissionError::OutOfRange { seq, what, result });
        if f64::from(self.x).abs() > 90e7 {
            return out("x (latitude)", 9);
        }
        if f64::from(self.y).abs() > 180e7 {
            return out("y (longitude)", 10);
        }
        Ok(())
    }

    /// Checks a geofence vertex, circle centre or rally point, which PX4 reads only in the
    /// global frames (0, 3, 5, 6): a frame, a latitude and a longitude it can place.
    pub fn check_global(&self, seq: u16) -> Result<(), MissionError> {
        if !matches!(self.frame, 0 | 3 | 5 | 6) {
            return Err(MissionError::UnsupportedFrame {
                seq,
                frame: self.frame,
            });
        }
        self.check_lat_lon(seq)
    }

    /// The horizontal world point (north, east, m) of a global item's latitude and longitude.
    pub fn horizontal(&self, plane: &TangentPlane) -> nalgebra::Vector2<f64> {
        let p = plane.to_ned(&Geodetic {
            lat_deg: f64::from(self.x) * 1e-7,
            lon_deg: f64::from(self.y) * 1e-7,
            alt_m: plane.origin().alt_m,
        });
        p.xy()
    }

    /// The world point (NED, m) the item flies to, given the geodetic plane, the vehicle's
    /// home (for relative altitudes) and local origin (for local items). A latitude and
    /// longitude of zero (as MAVSDK sends for "here") means the vehicle's `current` point.
    pub fn target(
        &self,
        plane: &TangentPlane,
        home: &Vector3<f64>,
        local_origin: &Vector3<f64>,
        current: &Vector3<f64>,
    ) -> Option<Vector3<f64>> {
        let frame = ItemFrame::from_mav(self.frame)?;
        let z = f64::from(self.z);
        let here = self.x == 0 && self.y == 0;
        let horizontal = |alt_amsl: f64| {
            if here {
                Vector3::new(current.x, current.y, plane.origin().alt_m - alt_amsl)
            } else {
                plane.to_ned(&Geodetic {
                    lat_deg: f64::from(self.x) * 1e-7,
                    lon_deg: f64::from(self.y) * 1e-7,
                    alt_m: alt_amsl,
                })
            }
        };
        match frame {
            ItemFrame::Global => Some(horizontal(z)),
            ItemFrame::GlobalRelative => Some(horizontal(plane.origin().alt_m - home.z + z)),
            ItemFrame::LocalNed => Some(
                local_origin + Vector3::new(f64::from(self.x) * 1e-4, f64::from(self.y) * 1e-4, z),
            ),
            ItemFrame::Mission => None,
        }
    }
}

/// The stored mission and where in it the vehicle is.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mission {
    items: Vec<MissionItem>,
    current: u16,
    finished: bool,
}

impl Mission {
    /// Replaces the mission with `items` if every item can be flown.
    pub fn upload(&mut self, items: Vec<MissionItem>) -> Result<(), MissionError> {
        if items.len() > usize::from(MAX_MISSION_ITEMS) {
            return Err(MissionError::TooMany {
                count: items.len(),
                limit: MAX_MISSION_ITEMS,
            });
        }
        for (seq, it) in items.iter().enumerate() {
            it.check(seq as u16)?;
        }
        self.items = items;
        self.current = 0;
        self.finished = false;
        Ok(())
    }

    /// Removes every item.
    pub fn clear(&mut self) {
        *self = Mission::default();
    }

    /// The items, as uploaded.
    pub fn items(&self) -> &[MissionItem] {
        &self.items
    }

    /// Number of items.
    pub fn len(&self) -> u16 {
        self.items.len() as u16
    }

    /// Whether there are no items.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The item the vehicle flies (or will fly) next.
    pub fn current(&self) -> u16 {
        self.current
    }

    /// Moves the current item to `seq`; false if there is no such item.
    pub fn set_current(&mut self, seq: u16) -> bool {
        if usize::from(seq) < self.items.len() {
            self.current = seq;
            self.finished = false;
            true
        } else {
            false
        }
    }

    /// Marks the current item done and moves on; true when that was the last one.
    pub fn advance(&mut self) -> bool {
        if usize::from(self.current) + 1 < self.items.len() {
            self.current += 1;
            false
        } else {
            self.finished = true;
            true
        }
    }

    /// Whether the last item has been reached.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// The current item.
    pub fn current_item(&self) -> Option<&MissionItem> {
        self.items.get(usize::from(self.current))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(x: i32, y: i32, z: f32) -> MissionItem {
        MissionItem {
            frame: 3,
            command: NAV_WAYPOINT,
            autocontinue: true,
            params: [0.0; 4],
            x,
            y,
            z,
        }
    }

    #[test]
    fn uploads_are_checked_and_targets_follow_the_frame() {
        let mut m = Mission::default();
        let mut bad = wp(0, 0, 5.0);
        bad.command = 2000;
        assert!(matches!(
            m.upload(vec![wp(0, 0, 5.0), bad]),
            Err(MissionError::Unsupported { seq: 1, .. })
        ));
        let plane = TangentPlane::default();
        let o = plane.origin();
        let item = wp(
            (o.lat_deg * 1e7).round() as i32,
            (o.lon_deg * 1e7).round() as i32,
            5.0,
        );
        m.upload(vec![item, wp(0, 0, 3.0)]).unwrap();
        let home = Vector3::new(0.0, 0.0, 0.0);
        let t = item.target(&plane, &home, &home, &home).unwrap();
        assert!(t.xy().norm() < 0.02 && (t.z + 5.0).abs() < 1e-9, "{t}");
        let here = wp(0, 0, 3.0).target(&plane, &home, &home, &Vector3::new(1.0, 2.0, -7.0));
        assert_eq!(here, Some(Vector3::new(1.0, 2.0, -3.0)));
        assert!(!m.advance());
        assert!(m.advance() && m.finished());
    }

    #[test]
    fn items_beyond_the_globe_the_reach_or_the_limits_are_refused_by_field() {
        let o = TangentPlane::default().origin();
        let (lat, lon) = ((o.lat_deg * 1e7) as i32, (o.lon_deg * 1e7) as i32);
        let check = |it: MissionItem| match it.check(0) {
            Err(MissionError::OutOfRange { what, result, .. }) => (what, result),
            other => panic!("{it:?}: {other:?}"),
        };
        assert_eq!(check(wp(i32::MAX, lon, 5.0)).1, 9);
        assert_eq!(check(wp(lat, -1_900_000_000, 5.0)).1, 10);
        assert_eq!(check(wp(lat, lon, 1e9)), ("z (altitude)", 11));
        let mut local = wp(1_000_000_000, 0, -5.0);
        local.frame = 1;
        assert!(check(local).0.contains("local"));
        let mut hold = wp(lat, lon, 5.0);
        hold.params[0] = f32::INFINITY;
        assert!(check(hold).0.contains("hold"));
        let mut speed = wp(0, 0, 0.0);
        speed.command = DO_CHANGE_SPEED;
        for s in [f32::NAN, f32::INFINITY, 0.0, -3.0] {
            speed.params[1] = s;
            assert!(check(speed).0.contains("speed"), "{s}");
        }
        for s in [-1.0, 2.0, 5.0, 25.0] {
            speed.params[1] = s;
            assert!(speed.check(0).is_ok(), "{s}");
        }
        let mut fine = wp(lat, lon, 5.0);
        fine.params[0] = f32::NAN;
        assert!(fine.check(0).is_ok());
    }

    #[test]
    fn a_mission_longer_than_the_store_is_refused_whole() {
        let mut m = Mission::default();
        let n = usize::from(MAX_MISSION_ITEMS);
        assert!(matches!(
            m.upload(vec![wp(0, 0, 5.0); n + 1]),
            Err(MissionError::TooMany { .. })
        ));
        assert!(m.is_empty());
        assert!(m.upload(vec![wp(0, 0, 5.0); n]).is_ok());
    }
}
