//! PX4's geofence: the simple cylinder around home (GF_MAX_HOR_DIST wide as a radius,
//! GF_MAX_VER_DIST high above home, each disabled by 0 as in PX4) and the uploaded fence
//! (MAV_MISSION_TYPE_FENCE: inclusion and exclusion polygons and circles, see `store.rs`).
//! A point is inside the fence when it is inside the cylinder, inside every inclusion zone
//! and outside every exclusion zone, as PX4 checks it.
//!
//! Two halves: a target outside the fence is refused before it is flown (take-off height,
//! reposition, an offboard position setpoint, a mission item at mission start), with the
//! field and the limit or the zone named; and a vehicle that crosses it anyway (velocity
//! setpoints, wind, a fence shrunk in flight) triggers GF_ACTION once per breach.

mod polygon;
mod store;
mod zone;

pub use polygon::PolygonFault;
pub use store::{
    FENCE_CIRCLE_EXCLUSION, FENCE_CIRCLE_INCLUSION, FENCE_POLYGON_EXCLUSION,
    FENCE_POLYGON_INCLUSION, FENCE_RETURN_POINT, GeoFence, MAX_FENCE_ITEMS,
};
pub use zone::{Shape, Zone};

use super::command::Severity;
use super::mode::FlightMode;
use super::state::Vehicle;
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// GF_ACTION (PX4's numbers; PX4's default since v1.13 is 2, Hold).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FenceAction {
    /// 0: nothing.
    None,
    /// 1: a warning only.
    Warning,
    /// 2: Hold where the breach happened.
    Hold,
    /// 3: Return to launch.
    Return,
    /// 4: flight termination: the motors stop (the vehicle falls).
    Terminate,
    /// 5: Land where the breach happened.
    Land,
}

impl FenceAction {
    /// The action GF_ACTION = `v` selects.
    pub fn from_param(v: f64) -> Self {
        match v as i64 {
            0 => FenceAction::None,
            1 => FenceAction::Warning,
            3 => FenceAction::Return,
            4 => FenceAction::Terminate,
            5 => FenceAction::Land,
            _ => FenceAction::Hold,
        }
    }
}

impl Vehicle {
    /// Why world-NED `p` lies outside the fence (naming the parameter and its limit, or the
    /// zone), if it does.
    pub(super) fn outside_fence(&self, p: &Vector3<f64>) -> Option<String> {
        let s = &self.settings;
        let d = p - self.origins.home();
        let horizontal = d.xy().norm();
        let height = -d.z;
        let beyond = |what: &str, v: f64, limit: f64, name: &str| {
            format!("{v:.1} m {what}, beyond the geofence {name} {limit} m")
        };
        if s.fence_horizontal > 0.0 && horizontal > s.fence_horizontal {
            let (v, l) = (horizontal, s.fence_horizontal);
            return Some(beyond("from home", v, l, "GF_MAX_HOR_DIST"));
        }
        if s.fence_vertical > 0.0 && height > s.fence_vertical {
            let (v, l) = (height, s.fence_vertical);
            return Some(beyond("above home", v, l, "GF_MAX_VER_DIST"));
        }
        let xy = p.xy();
        self.fence.zones().iter().find_map(|z| z.refuses(&xy))
    }

    /// The first stored mission item whose target lies outside the fence, named.
    pub(super) fn mission_outside_fence(&self) -> Option<String> {
        self.mission
            .items()
            .iter()
            .enumerate()
            .find_map(|(i, item)| {
                let at = item.target(
                    &self.cfg.plane,
                    &self.origins.home(),
                    &self.origins.local(),
                    &self.here(),
                )?;
                self.outside_fence(&at)
                    .map(|why| format!("item {i} lies {why}"))
            })
    }

    /// Acts on a breach once per excursion (back inside re-arms the check).
    pub(super) fn check_fence(&mut self, now: TimeUs) {
        let outside = self.flying() && self.outside_fence(&self.frame.position).is_some();
        if !self.alarms.fence_breach(outside) {
            return;
        }
        let why = self.outside_fence(&self.frame.position).unwrap_or_default();
        let action = FenceAction::from_param(self.settings.fence_action);
        let what = match action {
            FenceAction::None | FenceAction::Warning => "no action (GF_ACTION)",
            FenceAction::Hold => "holding position",
            FenceAction::Return => "returning to launch",
            FenceAction::Terminate => "flight termination",
            FenceAction::Land => "landing",
        };
        if action != FenceAction::None {
            self.say(
                Severity::Critical,
                format!("Geofence breached: {why}: {what}"),
            );
        }
        let mode = match action {
            FenceAction::None | FenceAction::Warning => return,
            FenceAction::Terminate => {
                self.disarm("flight termination (geofence)");
                return;
            }
            FenceAction::Hold => {
                self.enter_hold(now, None);
                self.alarms.raise_failsafe();
                return;
            }
            FenceAction::Return => FlightMode::Rtl,
            FenceAction::Land => FlightMode::Land,
        };
        if self.mode != mode && self.mode != FlightMode::Land {
            // RTL and Land are never refused in flight: the answer is Accepted
            self.set_mode(mode, now);
        }
        self.alarms.raise_failsafe();
    }
}

#[cfg(test)]
#[path = "tests.rs"]
mod tests;
