//! The mission protocol's transfers on one link: uploads (MISSION_COUNT, then the vehicle
//! requests each item, retrying after 0.5 s, up to 5 times) and downloads (a snapshot of the
//! stored mission per peer, answered item by item in the INT or legacy form asked for).

#![allow(deprecated)] // MISSION_REQUEST and MISSION_ITEM: still sent by pymavlink's mavwp

use super::endpoint::Endpoint;
use super::host::ReplyTo;
use super::inbound::{ReplyKind, from_int};
use crate::vehicle::{MAX_MISSION_ITEMS, MissionItem, Severity, VehicleCommand};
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
    count: u16,
    items: Vec<MissionItem>,
    last: Instant,
    tries: u8,
}

/// The transfers of one link.
#[derive(Debug, Default)]
pub struct Transfers {
    upload: Option<Upload>,
    downloads: HashMap<SocketAddr, Vec<MissionItem>>,
}

impl Transfers {
    /// Keeps `items` as what `peer` downloads.
    pub fn snapshot(&mut self, peer: SocketAddr, items: Vec<MissionItem>) {
        self.downloads.insert(peer, items);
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
        5 => R::MAV_MISSION_INVALID,
        13 => R::MAV_MISSION_INVALID_SEQUENCE,
        14 => R::MAV_MISSION_DENIED,
        15 => R::MAV_MISSION_OPERATION_CANCELLED,
        _ => R::MAV_MISSION_ERROR,
    }
}

fn mission_type(t: u8) -> mav::MavMissionType {
    match t {
        1 => mav::MavMissionType::MAV_MISSION_TYPE_FENCE,
        2 => mav::MavMissionType::MAV_MISSION_TYPE_RALLY,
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

    async fn request_item(&mut self, to: ReplyTo, seq: u16) {
        let m = MavMessage::MISSION_REQUEST_INT(mav::MISSION_REQUEST_INT_DATA {
            seq,
            target_system: to.system,
            target_component: to.component,
            mission_type: mav::MavMissionType::MAV_MISSION_TYPE_MISSION,
        });
        self.send_to(&m, to.peer).await;
    }

    pub(super) async fn mission_count(&mut self, count: u16, kind: u8, to: ReplyTo) {
        if kind != 0 {
            // no geofence or rally storage: an empty one is fine, anything else is not
            let result = if count == 0 { 0 } else { 3 };
            return self.mission_ack(&to, kind, result).await;
        }
        if count == 0 {
            return self.request(VehicleCommand::ClearMission, to).await;
        }
        if count > MAX_MISSION_ITEMS {
            let why = format!("Mission rejected: count {count} exceeds {MAX_MISSION_ITEMS} items");
            self.text_to(Severity::Error, &why, to.peer).await;
            return self.mission_ack(&to, kind, 4).await; // MAV_MISSION_NO_SPACE
        }
        self.transfers.upload = Some(Upload {
            reply: to,
            count,
            items: Vec::with_capacity(usize::from(count)),
            last: Instant::now(),
            tries: 0,
        });
        self.request_item(to, 0).await;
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
            .filter(|u| u.reply.peer == to.peer)
        else {
            return;
        };
        if kind != 0 {
            return;
        }
        let next = up.items.len() as u16;
        if seq == next {
            up.items.push(item);
            up.last = Instant::now();
            up.tries = 0;
        }
        let next = up.items.len() as u16;
        if next < up.count {
            let reply = up.reply;
            self.request_item(reply, next).await;
        } else if let Some(done) = self.transfers.upload.take() {
            let reply = ReplyTo {
                kind: ReplyKind::MissionAck(0),
                ..done.reply
            };
            self.request(VehicleCommand::UploadMission(done.items), reply)
                .await;
        }
    }

    pub(super) async fn mission_request(&mut self, seq: u16, int: bool, kind: u8, to: ReplyTo) {
        let current = self.tel().mission.current;
        let Some(item) = self
            .transfers
            .downloads
            .get(&to.peer)
            .and_then(|items| items.get(usize::from(seq)))
            .copied()
            .filter(|_| kind == 0)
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
                mission_type: mav::MavMissionType::MAV_MISSION_TYPE_MISSION,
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
                mission_type: mav::MavMissionType::MAV_MISSION_TYPE_MISSION,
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
        let (reply, next, give_up) = (up.reply, up.items.len() as u16, up.tries > RETRIES);
        if give_up {
            self.transfers.upload = None;
            self.mission_ack(&reply, 0, 15).await;
        } else {
            self.request_item(reply, next).await;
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
        _ => C::MAV_CMD_NAV_WAYPOINT,
    }
}
