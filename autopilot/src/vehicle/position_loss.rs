//! What the vehicle does about a sensor that went silent ([`super::sensor_watch`]), as PX4's
//! failsafe framework does with a position loss.
//!
//! Every mode but Altitude, Stabilized, Manual and Acro needs the horizontal position (PX4's
//! mode requirements), so once it is lost in the air:
//! - Position falls back to Altitude (COM_POSCTL_NAVL 0, PX4's default) or descends (1);
//! - every other mode descends: PX4's Land needs a position too, so its failsafe falls
//!   through to Descend, a landing on the altitude alone, level, with no horizontal
//!   feedback (reported as AUTO.LAND, as PX4 reports Descend). Touchdown and the landing
//!   disarm follow as in any landing;
//! - switching to a mode that needs a position is refused meanwhile.
//!
//! With the position back, a descent the failsafe started turns into Hold where the vehicle
//! is (PX4 returns to the mode the user wanted once the failsafe's condition clears; every
//! mode it can come from holds first). The other sensors are reported: the barometer's
//! altitude falls to GNSS; without gyro or accelerometer the vehicle is most likely lost, and
//! nothing here pretends otherwise.

use super::command::{Response, Severity};
use super::mode::FlightMode;
use super::sensor_watch::Sensor;
use super::state::Vehicle;
use crate::control::ControlTarget;
use crate::hal::{SensorFrame, TimeUs};

/// PX4's name of a mode in "Switching to mode '…' is currently not possible".
fn px4_label(mode: FlightMode) -> &'static str {
    match mode {
        FlightMode::Hold => "Hold",
        FlightMode::Takeoff => "Takeoff",
        FlightMode::Land => "Land",
        FlightMode::Rtl => "Return",
        FlightMode::Mission => "Mission",
        FlightMode::Offboard => "Offboard",
        FlightMode::Orbit => "Orbit",
        FlightMode::Position => "Position",
        FlightMode::Altitude => "Altitude",
        FlightMode::FollowTarget => "Follow Me",
        FlightMode::Stabilized => "Stabilized",
        FlightMode::Manual => "Manual",
        FlightMode::Acro => "Acro",
    }
}

/// Whether `mode` can be flown without a horizontal position (Land as Descend; the stick
/// modes that do not hold a position).
fn runs_without_position(mode: FlightMode) -> bool {
    matches!(
        mode,
        FlightMode::Land
            | FlightMode::Altitude
            | FlightMode::Stabilized
            | FlightMode::Manual
            | FlightMode::Acro
    )
}

impl Vehicle {
    /// Checks every sensor's data for silence and acts on what changed.
    pub(super) fn check_sensors(&mut self, now: TimeUs) {
        let delay = self.settings.pos_fs_delay;
        let sampled = self.frame.sampled;
        for (sensor, lost) in self.sensors.check(&sampled, now, delay) {
            if lost {
                self.say(Severity::Critical, sensor.lost_text());
            } else {
                self.say(Severity::Info, sensor.regained_text());
            }
            if sensor == Sensor::Gnss {
                if lost {
                    self.position_lost(now);
                } else {
                    self.position_regained(now);
                }
            }
        }
    }

    /// The refusal of a switch to `mode` while the position is lost, if it needs one.
    pub(super) fn needs_position(&self, mode: FlightMode) -> Option<Response> {
        if self.sensors.position_valid() || runs_without_position(mode) {
            return None;
        }
        Some(Response::TemporarilyRejected(format!(
            "Switching to mode '{}' is currently not possible: no valid local position estimate",
            px4_label(mode)
        )))
    }

    fn position_lost(&mut self, now: TimeUs) {
        if !self.flying() {
            return;
        }
        let (mode, action) = match self.mode {
            m if m != FlightMode::Land && runs_without_position(m) => return,
            FlightMode::Position if !self.settings.posctl_navl_land => {
                (FlightMode::Altitude, "Altitude")
            }
            _ => (FlightMode::Land, "Descend"),
        };
        self.say(
            Severity::Critical,
            format!("Failsafe activated: Autopilot disengaged, switching to {action}"),
        );
        if mode == FlightMode::Altitude
            && matches!(self.enter_manual(mode, now), Response::Accepted)
        {
            self.alarms.raise_failsafe();
            return;
        }
        if self.mode != FlightMode::Land {
            // Land is never refused in flight: the answer is Accepted
            self.set_mode(FlightMode::Land, now);
        }
        self.alarms.raise_failsafe();
        self.blind_descent = true;
    }

    fn position_regained(&mut self, now: TimeUs) {
        if std::mem::take(&mut self.blind_descent)
            && self.flying()
            && self.mode == FlightMode::Land
            && self.alarms.failsafe()
        {
            self.say(Severity::Info, "Failsafe cleared: holding position");
            self.enter_hold(now, None);
            self.alarms.clear_failsafe();
        }
    }

    /// The frame the controller closes its loops on: without a position, the horizontal
    /// position and velocity are taken to be what the setpoint asks (PX4's setpoint without
    /// horizontal components), so only its feed-forward acceleration tilts the vehicle: zero
    /// in a descent (level, the velocity integrator held), the sticks' in Altitude.
    pub(super) fn control_frame(&self, target: &ControlTarget) -> SensorFrame {
        let mut f = self.frame;
        if let (false, ControlTarget::Trajectory(sp)) = (self.sensors.position_valid(), target) {
            f.position.x = sp.position.x;
            f.position.y = sp.position.y;
            f.velocity.x = sp.velocity.x;
            f.velocity.y = sp.velocity.y;
        }
        f
    }
}

#[cfg(test)]
#[path = "position_loss_tests.rs"]
mod tests;
