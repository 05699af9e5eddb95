//! The mission: upload, start, the current item, clear.

use crate::hal::TimeUs;
use crate::vehicle::command::{Response, Severity};
use crate::vehicle::mission::{DO_CHANGE_SPEED, MissionItem};
use crate::vehicle::mode::FlightMode;
use crate::vehicle::state::Vehicle;

impl Vehicle {
    /// MAV_CMD_MISSION_START: Mission mode, from item `first` if given.
    pub(super) fn start_mission(&mut self, first: Option<u16>, now: TimeUs) -> Response {
        if let Some(s) = first
            && !self.mission.set_current(s)
        {
            return Response::Denied(format!("Mission start denied: no item {s}"));
        }
        self.set_mode(FlightMode::Mission, now)
    }

    /// A whole mission uploaded (MISSION_COUNT and its items): stored, or refused with the
    /// MAV_MISSION_RESULT PX4 gives.
    pub(super) fn upload_mission(&mut self, items: Vec<MissionItem>) -> Response {
        match self.mission.upload(items) {
            Ok(()) => {
                self.warn_mission_speeds();
                self.say(
                    Severity::Info,
                    format!("Mission of {} items stored", self.mission.len()),
                );
                // PX4's feasibility check: stored, but it will not start (see start_mission)
                if let Some(why) = self.mission_outside_fence() {
                    self.say(
                        Severity::Warning,
                        format!("Mission {why}: it will not start"),
                    );
                }
                Response::Accepted
            }
            Err(e) => Response::MissionRejected {
                result: e.result(),
                reason: format!("Mission rejected: {e}"),
            },
        }
    }

    /// MISSION_CLEAR_ALL: a vehicle flying the mission holds where it is.
    pub(super) fn clear_mission(&mut self, now: TimeUs) -> Response {
        if self.mode == FlightMode::Mission && self.flying() {
            self.enter_hold(now, None);
        }
        self.mission.clear();
        Response::Accepted
    }

    /// MISSION_SET_CURRENT: a vehicle flying the mission goes there at once.
    pub(super) fn set_mission_current(&mut self, seq: u16, now: TimeUs) -> Response {
        if self.mission.set_current(seq) {
            if self.mode == FlightMode::Mission && self.flying() {
                self.start_item(now);
            }
            Response::Accepted
        } else {
            Response::Denied(format!("Set current denied: no mission item {seq}"))
        }
    }

    /// Says which DO_CHANGE_SPEED items of a mission just stored ask for more than
    /// MPC_XY_VEL_MAX: they are flown at the limit (PX4 stores and caps them, never refuses).
    fn warn_mission_speeds(&mut self) {
        let max = self.settings.xy_vel_max;
        let fast: Vec<(usize, f32)> = self
            .mission
            .items()
            .iter()
            .enumerate()
            .filter(|(_, i)| i.command == DO_CHANGE_SPEED && f64::from(i.params[1]) > max)
            .map(|(k, i)| (k, i.params[1]))
            .collect();
        for (seq, v) in fast {
            self.say(
                Severity::Warning,
                format!(
                    "Mission item {seq}: speed {v} m/s above MPC_XY_VEL_MAX, will fly {max} m/s"
                ),
            );
        }
    }
}
