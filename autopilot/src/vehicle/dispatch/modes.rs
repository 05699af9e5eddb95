//! Mode switches (MAV_CMD_DO_SET_MODE, and the commands that are one: land, RTL, hold) and
//! the take-off, each checking that the mode can be flown from here.

use crate::hal::TimeUs;
use crate::vehicle::command::{Altitude, Response};
use crate::vehicle::guidance::{AfterClimb, Guide, LandingFor};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::state::Vehicle;
use nalgebra::Vector3;

/// Highest take-off above home, m (the top of MIS_TAKEOFF_ALT's range).
const MAX_TAKEOFF_HEIGHT: f64 = 100.0;

impl Vehicle {
    /// MAV_CMD_NAV_TAKEOFF: to `altitude` (AMSL or above home), or MIS_TAKEOFF_ALT.
    pub(super) fn takeoff(&mut self, altitude: Option<Altitude>, now: TimeUs) -> Response {
        if !self.power.armed() {
            return Response::Denied("Takeoff denied: disarmed, arm first".into());
        }
        if self.flying() {
            return Response::Denied("Takeoff denied: already flying".into());
        }
        if let Some(refused) = self.needs_position(FlightMode::Takeoff) {
            return refused;
        }
        let z = match altitude {
            None => None,
            Some(Altitude::Amsl(a)) if a.is_finite() => Some(self.cfg.plane.origin().alt_m - a),
            Some(Altitude::AboveHome(h)) if h.is_finite() => Some(self.origins.home().z - h),
            Some(_) => return Response::Denied("Takeoff denied: altitude is not a number".into()),
        };
        if let Some(z) = z
            && self.origins.home().z - z > MAX_TAKEOFF_HEIGHT
        {
            return Response::Denied(format!(
                "Takeoff denied: altitude more than {MAX_TAKEOFF_HEIGHT} m above home"
            ));
        }
        if let Some(z) = z
            && z > self.frame.position.z - 0.5
        {
            return Response::Denied(
                "Takeoff denied: altitude is less than 0.5 m above the vehicle".into(),
            );
        }
        let top = self.origins.home().z - self.settings.takeoff_alt;
        let at = Vector3::new(
            self.frame.position.x,
            self.frame.position.y,
            z.unwrap_or(top),
        );
        if let Some(why) = self.outside_fence(&at) {
            return Response::Denied(format!("Takeoff denied: altitude {why}"));
        }
        self.mode = FlightMode::Takeoff;
        self.guide = Guide::Pending(z, AfterClimb::Hold);
        match self.power.start(now) {
            Ok(()) => Response::Accepted,
            Err(e) => Response::Denied(format!("Takeoff denied: {e}")),
        }
    }

    /// Switches mode, checking that it can be flown from here.
    pub(in crate::vehicle) fn set_mode(&mut self, mode: FlightMode, now: TimeUs) -> Response {
        if let Some(refused) = self.needs_position(mode) {
            return refused;
        }
        let flying = self.flying();
        match mode {
            FlightMode::Hold => {
                self.alarms.clear_failsafe();
                self.enter_hold(now, None);
            }
            FlightMode::Takeoff => {
                if flying {
                    return Response::Denied("Takeoff denied: already flying".into());
                }
                self.mode = FlightMode::Takeoff;
                if self.power.armed() {
                    self.guide = Guide::Pending(None, AfterClimb::Hold);
                    self.power.spin_up_if_armed(now);
                }
            }
            FlightMode::Land => {
                self.mode = FlightMode::Land;
                self.offboard.reset();
                if flying {
                    self.start_descent(now, LandingFor::Land);
                } else if self.power.armed() {
                    self.touchdown(now);
                } else {
                    self.mode = FlightMode::Hold;
                }
            }
            FlightMode::Rtl => {
                if !flying {
                    return Response::Denied("RTL denied: not flying".into());
                }
                self.mode = FlightMode::Rtl;
                self.offboard.reset();
                self.start_rtl(now);
            }
            FlightMode::Mission => {
                if self.mission.is_empty() {
                    return Response::Denied("Mission denied: no mission uploaded".into());
                }
                if self.mission.finished() {
                    self.mission.set_current(0);
                }
                if let Some(why) = self.mission_outside_fence() {
                    return Response::Denied(format!("Mission denied: {why}"));
                }
                self.mode = FlightMode::Mission;
                self.offboard.reset();
                if flying {
                    self.start_item(now);
                } else if self.power.armed() {
                    self.power.spin_up_if_armed(now);
                }
            }
            FlightMode::Position
            | FlightMode::Altitude
            | FlightMode::Stabilized
            | FlightMode::Manual
            | FlightMode::Acro => return self.enter_manual(mode, now),
            // PX4's orbit task on its defaults (1 m radius, 1 m/s, the vehicle on its circle)
            FlightMode::Orbit => return self.orbit(None, None, None, None, None, now),
            FlightMode::FollowTarget => return self.follow_target(now),
            FlightMode::Offboard => {
                if !self.offboard.fresh(now, self.settings.offboard_loss) {
                    return Response::Denied(
                        "Offboard denied: no setpoint received (send SET_POSITION_TARGET or SET_ATTITUDE_TARGET first)"
                            .into(),
                    );
                }
                self.mode = FlightMode::Offboard;
                self.alarms.clear_failsafe();
                if flying {
                    self.guide = Guide::Offboard;
                } else if self.power.armed() && self.offboard_wants_air() {
                    self.power.spin_up_if_armed(now);
                }
            }
        }
        Response::Accepted
    }
}
