//! The sticks (MANUAL_CONTROL) and the stick modes, Position, Altitude, Stabilized, Manual
//! and Acro: entered only with a fresh stream, as PX4 does; on the ground, armed, a throttle
//! stick asking to climb takes off.

use crate::hal::TimeUs;
use crate::vehicle::command::{Response, Severity};
use crate::vehicle::guidance::Guide;
use crate::vehicle::manual::{AttitudeFlight, AttitudeMode, ManualFlight, StickMode, Sticks};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::power::Motors;
use crate::vehicle::state::Vehicle;
use nalgebra::Vector3;

/// On the ground, armed, in a stick mode: a throttle asking to climb faster than this takes
/// off, m/s.
const TAKEOFF_CLIMB: f64 = 0.3;

/// PX4's "throttle low" for arming in a manual-throttle mode: the stick in the bottom tenth
/// (-0.8 of -1..1, MANUAL_CONTROL z below 100).
const THROTTLE_LOW: f64 = -0.8;

/// The mode's name as PX4's messages give it.
pub(in crate::vehicle) fn mode_label(mode: FlightMode) -> &'static str {
    match mode {
        FlightMode::Position => "Position",
        FlightMode::Altitude => "Altitude",
        FlightMode::Stabilized => "Stabilized",
        FlightMode::Manual => "Manual",
        FlightMode::Acro => "Acro",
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
    pub(in crate::vehicle) fn enter_manual(&mut self, mode: FlightMode, now: TimeUs) -> Response {
        if self.stick_guide(mode).is_none() {
            return Response::Unsupported(format!("{} is not a stick mode", mode.name()));
        }
        if self.manual.fresh(now, self.settings.rc_loss).is_none() {
            return Response::TemporarilyRejected(format!(
                "Switching to {} is currently not possible: no manual control input",
                mode_label(mode)
            ));
        }
        self.mode = mode;
        self.offboard.reset();
        self.alarms.clear_failsafe();
        if self.flying()
            && let Some(g) = self.stick_guide(mode)
        {
            self.guide = g;
        }
        Response::Accepted
    }

    /// What stick mode `mode` flies from here, if it is one: a trajectory (Position,
    /// Altitude) or an attitude (Stabilized, Manual, Acro).
    fn stick_guide(&self, mode: FlightMode) -> Option<Guide> {
        let attitude = |m| Guide::Attitude(AttitudeFlight::new(m, self.yaw()));
        match mode {
            FlightMode::Position => Some(Guide::Manual(self.manual_flight(StickMode::Position))),
            FlightMode::Altitude => Some(Guide::Manual(self.manual_flight(StickMode::Altitude))),
            FlightMode::Stabilized | FlightMode::Manual => Some(attitude(AttitudeMode::Stabilized)),
            FlightMode::Acro => Some(attitude(AttitudeMode::Acro)),
            _ => None,
        }
    }

    /// The stick trajectory starting from what the vehicle flies now (no jump): its last
    /// setpoint, or where it is and how it moves after a stretch flown on attitude (which
    /// leaves no setpoint), so Position mode brakes from there instead of flying back.
    pub(in crate::vehicle) fn manual_flight(&self, kind: StickMode) -> ManualFlight {
        match (self.flying(), self.last_setpoint) {
            (true, Some(sp)) => ManualFlight::new(kind, sp.position, sp.velocity, sp.yaw),
            (true, None) => {
                ManualFlight::new(kind, self.frame.position, self.frame.velocity, self.yaw())
            }
            _ => ManualFlight::new(kind, self.frame.position, Vector3::zeros(), self.yaw()),
        }
    }

    /// The controller has taken over in a stick mode: the sticks fly from here.
    pub(in crate::vehicle) fn begin_manual_flight(&mut self) -> bool {
        let Some(g) = self.stick_guide(self.mode) else {
            return false;
        };
        self.guide = g;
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
        let climbs = if self.mode.manual_throttle() {
            // the collective itself: more than hover lifts off
            let a = AttitudeFlight::new(AttitudeMode::of(self.mode), self.yaw());
            a.thrust(&s, &self.settings.attitude_limits()) > self.settings.thr_hover
        } else {
            let limits = self
                .settings
                .manual_limits(self.cfg.model.gravity, self.origins.home().z);
            -limits.climb_rate(&s) > TAKEOFF_CLIMB
        };
        if climbs {
            self.guide = Guide::Ground;
            self.power.spin_up_if_armed(now);
        }
    }

    /// PX4's arming rule in a stick mode: sticks must be there, and the throttle at most a
    /// little above the centre where it is a climb rate (Position and Altitude), at the
    /// bottom where it is the thrust (Stabilized, Manual, Acro).
    pub(super) fn stick_arming_check(&self, now: TimeUs) -> Option<String> {
        if !self.mode.is_manual() {
            return None;
        }
        let Some(s) = self.manual.fresh(now, self.settings.rc_loss) else {
            return Some("Arming denied: no manual control input".into());
        };
        if self.mode.manual_throttle() {
            return (s.throttle >= THROTTLE_LOW).then(|| "Arming denied: high throttle".into());
        }
        // PX4: throttle above center is 0.2 above mid-stick (z above 600 of 1000)
        (s.throttle > 0.2).then(|| "Arming denied: throttle above center".into())
    }
}

#[cfg(test)]
#[path = "manual_tests.rs"]
mod tests;
