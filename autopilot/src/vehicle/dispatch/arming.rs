//! Arming, disarming and reboot, with PX4's refusals.

use crate::hal::TimeUs;
use crate::vehicle::command::{Response, Severity};
use crate::vehicle::guidance::{AfterClimb, Guide};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::state::Vehicle;

impl Vehicle {
    /// MAV_CMD_COMPONENT_ARM_DISARM with param1 = 1. A mode that takes off by itself
    /// (Takeoff, a stored Mission, Offboard with a climbing setpoint) starts its spool-up.
    pub(super) fn arm_by_command(&mut self, force: bool, now: TimeUs) -> Response {
        if self.power.armed() {
            return Response::Accepted;
        }
        if !self.origins.known() {
            return Response::TemporarilyRejected("Arming denied: no position estimate yet".into());
        }
        if !force
            && matches!(
                self.mode,
                FlightMode::Land | FlightMode::Rtl | FlightMode::Orbit | FlightMode::FollowTarget
            )
        {
            return Response::Denied(format!(
                "Arming denied: not in a mode to arm in ({}), switch to Hold",
                self.mode.name()
            ));
        }
        if !force
            && self.mode == FlightMode::Offboard
            && !self.offboard.fresh(now, self.settings.offboard_loss)
        {
            return Response::Denied(
                "Arming denied: offboard mode without a setpoint stream".into(),
            );
        }
        if !force && let Some(why) = self.stick_arming_check(now) {
            return Response::Denied(why);
        }
        self.arm(now);
        let takes_off = match self.mode {
            FlightMode::Takeoff => {
                self.guide = Guide::Pending(None, AfterClimb::Hold);
                true
            }
            FlightMode::Mission => !self.mission.is_empty(),
            FlightMode::Offboard => self.offboard_wants_air(),
            _ => false,
        };
        if takes_off {
            self.power.spin_up_if_armed(now);
        }
        Response::Accepted
    }

    /// MAV_CMD_COMPONENT_ARM_DISARM with param1 = 0: refused in the air unless forced
    /// (param2 = 21196, PX4's magic number).
    pub(super) fn disarm_by_command(&mut self, force: bool) -> Response {
        if !self.power.armed() {
            Response::Accepted
        } else if self.flying() && !force {
            Response::Denied("Disarm denied: in the air (land first, or force with 21196)".into())
        } else {
            self.disarm(if force { "forced" } else { "by command" });
            Response::Accepted
        }
    }

    /// MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN: on the ground only; MAV_SYS_ID takes effect.
    pub(super) fn reboot(&mut self) -> Response {
        if self.power.armed() {
            return Response::Denied("Reboot denied: disarm first".into());
        }
        self.system_id = self.settings.system_id;
        self.mode = FlightMode::Hold;
        self.speed_override = None;
        self.alarms.clear_failsafe();
        self.alarms.clear_crash();
        self.offboard.reset();
        self.say(Severity::Info, "Rebooted");
        Response::Accepted
    }
}
