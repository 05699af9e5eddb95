//! The rally-point upload.

use crate::vehicle::command::{Response, Severity};
use crate::vehicle::mission::MissionItem;
use crate::vehicle::state::Vehicle;

impl Vehicle {
    /// MAV_MISSION_TYPE_RALLY uploaded: stored, or refused with the MAV_MISSION_RESULT and
    /// the item named. RTL reads them when it starts (RTL_TYPE).
    pub(super) fn upload_rally(&mut self, items: Vec<MissionItem>) -> Response {
        match self.rally.upload(items) {
            Ok(()) => {
                let n = self.rally.items().len();
                self.say(Severity::Info, format!("{n} rally points stored"));
                Response::Accepted
            }
            Err(e) => Response::MissionRejected {
                result: e.result(),
                reason: format!("Rally points rejected: {e}"),
            },
        }
    }
}
