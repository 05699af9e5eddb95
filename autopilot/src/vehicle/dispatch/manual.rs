//! The sticks (MANUAL_CONTROL) and the stick modes, Position and Altitude: entered only with
//! a fresh stream, as PX4 does; on the ground, armed, a throttle stick asking to climb takes
//! off.

use crate::hal::TimeUs;
use crate::vehicle::command::{Response, Severity};
use crate::vehicle::guidance::Guide;
use crate::vehicle::manual::{ManualFlight, StickMode, Sticks};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::power::Motors;
use crate::vehicle::state::Vehicle;
use nalgebra::Vector3;

/// On the ground, armed, in a stick mode: a throttle asking to climb faster than this takes
/// off, m/s.
const TAKEOFF_CLIMB: f64 = 0.3;

/// The stick mode a flight mode flies, if it is one.
fn stick_mode(mode: FlightMode) -> Option<StickMode> {
    match mode {
        FlightMode::Position => Some(StickMode::Position),
        FlightMode::Altitude => Some(StickMode::Altitude),
        _ => None,
    }
}

/// The mode's name as PX4's messages give it.
pub(in crate::vehicle) fn mode_label(mode: FlightMode) -> &'static str {
    match mode {
        FlightMode::Position => "Position",
        FlightMode::Altitude => "Altitude",
        _ => mode.name(),
    }
}

impl Vehicle {
    /// MANUAL_CONTROL: the sticks are kept for the stick modes; a stream that was lost and
    /// is back says so.
    pub(super) fn manual_control(&mut self, s: Sticks, now: TimeUs) -> Response {
        if !s.valid() {
            return Response::Denied("MANUAL_CONTROL rejected: sticks outside -1..1".into());
        }
        if self.manual.receive(s, now) {
            self.say(Severity::Info, "Manual control regained");
        }
        Response::Accepted
    }

    /// Switches to a stick mode, which needs sticks (PX4 rejects it for now without them).
    pub(super) fn enter_manual(&mut self, mode: FlightMode, now: TimeUs) -> Response {
        let Some(kind) = stick_mode(mode) else {
            return Response::Unsupported(format!("{} is not a stick mode", mode.name()));
        };
        if self.manual.fresh(now, self.settings.rc_loss).is_none() {
            return Response::TemporarilyRejected(format!(
                "Switching to {} is currently not possible: no manual control input",
                mode_label(mode)
            ));
        }
        self.mode = mode;
        self.offboard.reset();
        self.alarms.clear_failsafe();
        if self.flying() {
            self.guide = Guide::Manual(self.manual_flight(kind));
        }
        Response::Accepted
    }

    /// The stick trajectory starting from what the vehicle flies now (no jump).
    pub(in crate::vehicle) fn manual_flight(&self, kind: StickMode) -> ManualFlight {
        match (self.flying(), self.last_setpoint) {
            (true, Some(sp)) => ManualFlight::new(kind, sp.position, sp.velocity, sp.yaw),
            _ => ManualFlight::new(kind, self.frame.position, Vector3::zeros(), self.yaw()),
        }
    }

    /// The controller has taken over in a stick mode: the sticks fly from here.
    pub(in crate::vehicle) fn begin_manual_flight(&mut self) -> bool {
        let Some(kind) = stick_mode(self.mode) else {
            return false;
        };
        self.guide = Guide::Manual(self.manual_flight(kind));
        true
    }

    /// Armed on the ground in a stick mode: a throttle stick asking to climb takes off.
    pub(in crate::vehicle) fn stick_takeoff(&mut self, now: TimeUs) {
        if !(self.mode.is_manual() && self.power.armed() && self.power.motors() == Motors::Idle) {
            return;
        }
        let Some(s) = self.manual.fresh(now, self.settings.rc_loss) else {
            return;
        };
        let limits = self
            .settings
            .manual_limits(self.cfg.model.gravity, self.origins.home().z);
        if -limits.climb_rate(&s) > TAKEOFF_CLIMB {
            self.guide = Guide::Ground;
            self.power.spin_up_if_armed(now);
        }
    }

    /// PX4's arming rule in a stick mode: sticks must be there, and the throttle at most a
    /// little above the centre (Position and Altitude climb with it).
    pub(super) fn stick_arming_check(&self, now: TimeUs) -> Option<String> {
        if !self.mode.is_manual() {
            return None;
        }
        let Some(s) = self.manual.fresh(now, self.settings.rc_loss) else {
            return Some("Arming denied: no manual control input".into());
        };
        // PX4: throttle above center is 0.2 above mid-stick (z above 600 of 1000)
        (s.throttle > 0.2).then(|| "Arming denied: throttle above center".into())
    }
}

#[cfg(test)]
#[path = "manual_tests.rs"]
mod tests;
