//! The geofence upload: decoded and checked whole, then each zone checked against home and,
//! in flight, the vehicle, as PX4 loads a fence.

use crate::vehicle::command::{Response, Severity};
use crate::vehicle::geofence::FenceAction;
use crate::vehicle::mission::MissionItem;
use crate::vehicle::state::Vehicle;

impl Vehicle {
    /// MAV_MISSION_TYPE_FENCE uploaded: stored, or refused with the MAV_MISSION_RESULT and
    /// the items named. PX4 keeps a zone that leaves out home (or, flying with a GF_ACTION,
    /// the vehicle itself) but does not enforce it, and says so: the vehicle would otherwise
    /// be in breach the moment the fence arrived.
    pub(super) fn upload_fence(&mut self, items: Vec<MissionItem>) -> Response {
        if let Err(e) = self.fence.upload(items, &self.cfg.plane) {
            return Response::MissionRejected {
                result: e.result(),
                reason: format!("Geofence rejected: {e}"),
            };
        }
        let home = self.origins.home().xy();
        let here = self.frame.position.xy();
        let acting = FenceAction::from_param(self.settings.fence_action) != FenceAction::None;
        let check_here = self.flying() && acting;
        let mut ignored = Vec::new();
        for z in self.fence.zones_mut() {
            let missing = if !z.allows(&home) {
                "Home position"
            } else if check_here && !z.allows(&here) {
                "current vehicle position"
            } else {
                continue;
            };
            z.enforced = false;
            ignored.push(format!(
                "Geofence invalid, {} doesn't contain {missing}: not enforced",
                z.name()
            ));
        }
        for why in ignored {
            self.say(Severity::Critical, why);
        }
        let (n, zones) = (self.fence.items().len(), self.fence.zones().len());
        self.say(
            Severity::Info,
            format!("Geofence of {n} items stored ({zones} areas)"),
        );
        if let Some(why) = self.mission_outside_fence() {
            self.say(
                Severity::Warning,
                format!("Mission {why}: it will not start"),
            );
        }
        Response::Accepted
    }
}
