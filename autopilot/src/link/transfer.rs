//! The mission protocol's transfers on one link, for each of its three lists (the mission,
//! the geofence, the rally points: MAV_MISSION_TYPE 0, 1, 2): uploads (MISSION_COUNT, then
//! the vehicle requests each item, retrying after 0.5 s, up to 5 times) and downloads (a
//! snapshot of the stored list per peer, answered item by item in the INT or legacy form
//! asked for). Every request, item and ack carries the list's type, as MAVSDK checks.

#![allow(deprecated)] // MISSION_REQUEST and MISSION_ITEM: still sent by pymavlink's mavwp

use super::endpoint::Endpoint;
use super::host::ReplyTo;
use super::inbound::{ReplyKind, from_int};
use crate::vehicle::{
    MAX_FENCE_ITEMS, MAX_MISSION_ITEMS, MAX_RALLY_POINTS, MissionItem, Severity, VehicleCommand,
};
use mav::MavMessage;
use mavlink::dialects::common as mav;
use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

const RETRY: Duration = Duration::from_millis(500);
const RETRIES: u8 = 5;

/// An upload in progress.
#[derive(Debug, Clone)]
struct Upload {
    reply: ReplyTo,
    /// MAV_MISSION_TYPE of the list.
    kind: u8,
    count: u16,
    items: Vec<MissionItem>,
    last: Instant,
    tries: u8,
}

/// The transfers of one link.
#[derive(Debug, Default)]
pub struct Transfers {
    upload: Option<Upload>,
    /// Per peer: the list type and its items.
    downloads: HashMap<SocketAddr, (u8, Vec<MissionItem>)>,
}

impl Transfers {
    /// Keeps `items` of list `kind` as what `peer` downloads.
    pub fn snapshot(&mut self, peer: SocketAddr, kind: u8, items: Vec<MissionItem>) {
        self.downloads.insert(peer, (kind, items));
    }

    /// The peer acknowledged the end of its download.
    pub fn download_done(&mut self, peer: SocketAddr) {
        self.downloads.remove(&peer);
    }
}

/// MAV_MISSION_RESULT from its number (the values this vehicle sends).
pub fn mission_result(r: u8) -> mav::MavMissionResult {
    use mav::MavMissionResult as R;
    match r {
        0 => R::MAV_MISSION_ACCEPTED,
        2 => R::MAV_MISSION_UNSUPPORTED_FRAME,
        3 => R::MAV_MISSION_UNSUPPORTED,
        4 => R::MAV_MISSION_NO_SPACE,
        5 => R::MAV_MISSION_INVALID,
        6 => R::MAV_MISSION_INVALID_PARAM1,
        7 => R::MAV_MISSION_INVALID_PARAM2,
        8 => R::MAV_MISSION_INVALID_PARAM3,
        9 => R::MAV_MISSION_INVALID_PARAM4,
        10 => R::MAV_MISSION_INVALID_PARAM5_X,
        11 => R::MAV_MISSION_INVALID_PARAM6_Y,
        12 => R::MAV_MISSION_INVALID_PARAM7,
        13 => R::MAV_MISSION_INVALID_SEQUENCE,
        14 => R::MAV_MISSION_DENIED,
        15 => R::MAV_MISSION_OPERATION_CANCELLED,
        _ => R::MAV_MISSION_ERROR,
    }
}

/// MAV_MISSION_TYPE from its number (the three lists and ALL; anything else reads as the
/// mission).
pub fn mission_type(t: u8) -> mav::MavMissionType {
    match t {
        1 => mav::MavMissionType::MAV_MISSION_TYPE_FENCE,
        2 => mav::MavMissionType::MAV_MISSION_TYPE_RALLY,
        255 => mav::MavMissionType::MAV_MISSION_TYPE_ALL,
        _ => mav::MavMissionType::MAV_MISSION_TYPE_MISSION,
    }
}

impl Endpoint {
    /// MISSION_ACK with `result` for `mission` to the peer of `to`.
    pub(super) async fn mission_ack(&mut self, to: &ReplyTo, mission: u8, result: u8) {
        let m = MavMessage::MISSION_ACK(mav::MISSION_ACK_DATA {
            target_system: to.system,
            target_component: to.component,
            mavtype: mission_result(result),
            mission_type: mission_type(mission),
            opaque_id: 0,
        });
        self.send_to(&m, to.peer).await;
    }

    async fn request_item(&mut self, to: ReplyTo, kind: u8, seq: u16) {
        let m = MavMessage::MISSION_REQUEST_INT(mav::MISSION_REQUEST_INT_DATA {
            seq,
            target_system: to.system,
            target_component: to.component,
            mission_type: mission_type(kind),
        });
        self.send_to(&m, to.peer).await;
    }

    pub(super) async fn mission_count(&mut self, count: u16, kind: u8, to: ReplyTo) {
        let (list, limit, clear) = match kind {
            0 => ("Mission", MAX_MISSION_ITEMS, VehicleCommand::ClearMission),
            1 => ("Geofence", MAX_FENCE_ITEMS, VehicleCommand::ClearFence),
            2 => ("Rally points", MAX_RALLY_POINTS, VehicleCommand::ClearRally),
            // MAV_MISSION_TYPE_ALL is for clearing only
            _ => return self.mission_ack(&to, kind, 3).await,
        };
        if count == 0 {
            return self.request(clear, to).await;
        }
        if count > limit {
            let why = format!("{list} rejected: count {count} exceeds {limit} items");
            self.text_to(Severity::Error, &why, to.peer).await;
            return self.mission_ack(&to, kind, 4).await; // MAV_MISSION_NO_SPACE
        }
        self.transfers.upload = Some(Upload {
            reply: to,
            kind,
            count,
            items: Vec::with_capacity(usize::from(count)),
            last: Instant::now(),
            tries: 0,
        });
        self.request_item(to, kind, 0).await;
    }

    pub(super) async fn mission_item(
        &mut self,
        seq: u16,
        item: MissionItem,
        kind: u8,
        to: ReplyTo,
    ) {
        let Some(up) = self
            .transfers
            .upload
            .as_mut()
            .filter(|u| u.reply.peer == to.peer && u.kind == kind)
        else {
            return;
        };
        let next = up.items.len() as u16;
        if seq == next {
            up.items.push(item);
            up.last = Instant::now();
            up.tries = 0;
        }
        let next = up.items.len() as u16;
        if next < up.count {
            let reply = up.reply;
            self.request_item(reply, kind, next).await;
        } else if let Some(done) = self.transfers.upload.take() {
            let reply = ReplyTo {
                kind: ReplyKind::MissionAck(kind),
                ..done.reply
            };
            let command = match kind {
                1 => VehicleCommand::UploadFence(done.items),
                2 => VehicleCommand::UploadRally(done.items),
                _ => VehicleCommand::UploadMission(done.items),
            };
            self.request(command, reply).await;
        }
    }

    pub(super) async fn mission_request(&mut self, seq: u16, int: bool, kind: u8, to: ReplyTo) {
        // only the mission has a current item
        let current = if kind == 0 {
            self.tel().mission.current
        } else {
            u16::MAX
        };
        let Some(item) = self
            .transfers
            .downloads
            .get(&to.peer)
            .filter(|(k, _)| *k == kind)
            .and_then(|(_, items)| items.get(usize::from(seq)))
            .copied()
        else {
            return self.mission_ack(&to, kind, 13).await;
        };
        let frame = frame_of(item.frame);
        let command = command_of(item.command);
        let m = if int {
            MavMessage::MISSION_ITEM_INT(mav::MISSION_ITEM_INT_DATA {
                param1: item.params[0],
                param2: item.params[1],
                param3: item.params[2],
                param4: item.params[3],
                x: item.x,
                y: item.y,
                z: item.z,
                seq,
                command,
                target_system: to.system,
                target_component: to.component,
                frame,
                current: u8::from(seq == current),
                autocontinue: u8::from(item.autocontinue),
                mission_type: mission_type(kind),
            })
        } else {
            MavMessage::MISSION_ITEM(mav::MISSION_ITEM_DATA {
                param1: item.params[0],
                param2: item.params[1],
                param3: item.params[2],
                param4: item.params[3],
                x: from_int(item.x, item.frame),
                y: from_int(item.y, item.frame),
                z: item.z,
                seq,
                command,
                target_system: to.system,
                target_component: to.component,
                frame,
                current: u8::from(seq == current),
                autocontinue: u8::from(item.autocontinue),
                mission_type: mission_type(kind),
            })
        };
        self.send_to(&m, to.peer).await;
    }

    pub(super) async fn transfer_timeouts(&mut self) {
        let Some(up) = self.transfers.upload.as_mut() else {
            return;
        };
        if up.last.elapsed() < RETRY {
            return;
        }
        up.last = Instant::now();
        up.tries += 1;
        let (reply, kind) = (up.reply, up.kind);
        let (next, give_up) = (up.items.len() as u16, up.tries > RETRIES);
        if give_up {
            self.transfers.upload = None;
            self.mission_ack(&reply, kind, 15).await;
        } else {
            self.request_item(reply, kind, next).await;
        }
    }
}

/// MAV_FRAME of a stored item's frame number (items are checked at upload, so it is known).
fn frame_of(f: u8) -> mav::MavFrame {
    use mav::MavFrame as F;
    match f {
        0 => F::MAV_FRAME_GLOBAL,
        1 => F::MAV_FRAME_LOCAL_NED,
        2 => F::MAV_FRAME_MISSION,
        3 => F::MAV_FRAME_GLOBAL_RELATIVE_ALT,
        5 => F::MAV_FRAME_GLOBAL_INT,
        6 => F::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        10 => F::MAV_FRAME_GLOBAL_TERRAIN_ALT,
        11 => F::MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
        _ => F::MAV_FRAME_GLOBAL_RELATIVE_ALT,
    }
}

/// MAV_CMD of a stored item's command (items are checked at upload, so it is one of these).
fn command_of(c: u16) -> mav::MavCmd {
    use mav::MavCmd as C;
    match c {
        17 => C::MAV_CMD_NAV_LOITER_UNLIM,
        19 => C::MAV_CMD_NAV_LOITER_TIME,
        20 => C::MAV_CMD_NAV_RETURN_TO_LAUNCH,
        21 => C::MAV_CMD_NAV_LAND,
        22 => C::MAV_CMD_NAV_TAKEOFF,
        178 => C::MAV_CMD_DO_CHANGE_SPEED,
        5000 => C::MAV_CMD_NAV_FENCE_RETURN_POINT,
        5001 => C::MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
        5002 => C::MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        5003 => C::MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
        5004 => C::MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
        5100 => C::MAV_CMD_NAV_RALLY_POINT,
        _ => C::MAV_CMD_NAV_WAYPOINT,
    }
}
