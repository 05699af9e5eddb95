//! How the vehicle answers each command: checks first (every refusal says why), then the
//! change of mode or state. Applied at a step boundary, never mid-tick.
//!
//! [`Vehicle::command`] routes each [`VehicleCommand`] to the file of its family: arming,
//! the mode switches and take-off, navigation (reposition, speed, home), the mission, the
//! offboard setpoint stream, the sticks, parameters, and failure injection.

mod arming;
mod failure;
mod fence;
mod follow_target;
mod manual;
mod mission;
mod modes;
mod navigation;
mod offboard;
mod orbit;
mod params;
mod rally;

pub use offboard::{MAX_CLIMB, MAX_SPEED};

use super::command::{Response, Severity, VehicleCommand};
use super::mode::FlightMode;
use super::state::Vehicle;
use crate::hal::TimeUs;

/// Farthest a command may send the vehicle or move its home, m (the reposition limit).
const MAX_REACH: f64 = 10_000.0;

impl Vehicle {
    /// Applies `cmd` at `now` and answers it. Refusals also go out as STATUSTEXT.
    pub fn command(&mut self, cmd: VehicleCommand, now: TimeUs) -> Response {
        let r = self.apply(cmd, now);
        if let Some(reason) = r.reason() {
            let reason = reason.to_string();
            self.say(Severity::Error, reason);
        }
        r
    }

    fn apply(&mut self, cmd: VehicleCommand, now: TimeUs) -> Response {
        use VehicleCommand as C;
        match cmd {
            C::Arm { arm: true, force } => self.arm_by_command(force, now),
            C::Arm { arm: false, force } => self.disarm_by_command(force),
            C::Reboot => self.reboot(),
            C::Heartbeat(kind) => {
                self.heard(kind, now);
                Response::Accepted
            }
            C::SetMode(m) => self.set_mode(m, now),
            C::Takeoff { altitude } => self.takeoff(altitude, now),
            C::Land => self.set_mode(FlightMode::Land, now),
            C::ReturnToLaunch => self.set_mode(FlightMode::Rtl, now),
            C::Hold => self.set_mode(FlightMode::Hold, now),
            C::Reposition { target, speed, yaw } => self.reposition(target, speed, yaw, now),
            C::Orbit {
                radius,
                speed,
                yaw_behaviour,
                center,
                altitude,
            } => self.orbit(radius, speed, yaw_behaviour, center, altitude, now),
            C::FollowTargetFix(fix) => self.follow_target_fix(fix, now),
            C::ChangeSpeed(v) => self.change_speed(v),
            C::SetHome(at) => self.set_home(at),
            C::MissionStart { first } => self.start_mission(first, now),
            C::UploadMission(items) => self.upload_mission(items),
            C::ReadMission => Response::Mission(self.mission.items().to_vec()),
            C::ClearMission => self.clear_mission(now),
            C::SetMissionCurrent(seq) => self.set_mission_current(seq, now),
            C::UploadFence(items) => self.upload_fence(items),
            C::ReadFence => Response::Mission(self.fence.items().to_vec()),
            C::ClearFence => {
                self.fence.clear();
                Response::Accepted
            }
            C::UploadRally(items) => self.upload_rally(items),
            C::ReadRally => Response::Mission(self.rally.items().to_vec()),
            C::ClearRally => {
                self.rally.clear();
                Response::Accepted
            }
            C::Setpoint(sp) => self.offboard_setpoint(sp, now),
            C::ManualControl(s) => self.manual_control(s, now),
            C::AttitudeSetpoint(cmd) => self.offboard_attitude(cmd, now),
            C::ReadParams(q) => self.read_params(q),
            C::SetParam {
                name,
                mav_type,
                raw,
            } => self.set_param(&name, mav_type, raw),
            C::InjectFailure {
                unit,
                kind,
                instance,
            } => self.inject_failure(unit, kind, instance),
        }
    }
}

#[cfg(test)]
mod tests;
