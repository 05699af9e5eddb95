//! Incoming MAVLink as plain requests: what the vehicle must do, or what the link answers by
//! itself (rates, requested messages, pings, mission transfer steps). Pure: no socket, so
//! every mapping is unit-tested.
//!
//! MISSION_ITEM, MISSION_REQUEST, MISSION_SET_CURRENT, PING and REQUEST_DATA_STREAM are
//! deprecated upstream, but pymavlink's mavwp and many scripts still send them: they are
//! accepted.
#![allow(deprecated)]

use super::frames::command_header;
use super::mav_cmd::{LinkCommand, translate_command};
use super::outbound::AUTOPILOT_COMPONENT;
use super::setpoints::{SenderClock, attitude_setpoint, global_setpoint, local_setpoint};
use crate::vehicle::{
    Geodetic, MissionItem, ParamQuery, Sticks, TangentPlane, TargetPosition, Telemetry,
    VehicleCommand,
};
use mav::MavMessage;
use mavlink::dialects::common as mav;
use mavlink::{MavlinkReader, Message};
use nalgebra::Vector3;

/// Most frames read from one datagram: a datagram holds a handful at most, and the bound
/// guards against a decoder that would keep returning without consuming.
pub const MAX_FRAMES_PER_DATAGRAM: usize = 64;

/// What one frame of a datagram decoded to.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// A message of the dialect.
    Message(Box<MavMessage>),
    /// A COMMAND_* whose command id the dialect does not know, addressed to us: it must be
    /// answered UNSUPPORTED (never silence) with this command id.
    UnknownCommand(u16),
    /// A message the vehicle acts on whose fields do not parse (an enum value or flag the
    /// dialect does not define, such as an unknown coordinate_frame): worth a STATUSTEXT
    /// naming the field rather than silence.
    Malformed(String),
}

/// Ids of the messages the vehicle acts on (setpoints, sticks, target fixes, parameters, mission
/// transfer): a parse failure of one of these is reported, of anything else only skipped.
const ACTED_ON: [u32; 16] = [
    84, 86, 23, 20, 21, 39, 40, 41, 43, 44, 45, 47, 51, 69, 73, 144,
];

/// One frame of a datagram from a sender other than ourselves.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Sender's system id.
    pub system: u8,
    /// Sender's component id.
    pub component: u8,
    /// The content.
    pub decoded: Decoded,
}

/// Decodes every frame of one datagram for the vehicle with system id `own`, skipping bad
/// CRCs, truncated frames, garbage between frames, our own reflected telemetry and messages
/// that fail to parse. Pure and socket-free, so the whole receive path can be fuzzed.
pub fn decode_datagram(data: &[u8], own: u8) -> Vec<Frame> {
    decode_datagram_with(data, own, &mut |_| true)
}

/// [`decode_datagram`] keeping only the frames `accept` passes, given each whole MAVLink 2
/// frame as received (signature included; empty for MAVLink 1): the signature check runs
/// before anything is read from a frame.
pub fn decode_datagram_with(
    data: &[u8],
    own: u8,
    accept: &mut dyn FnMut(&[u8]) -> bool,
) -> Vec<Frame> {
    let mut out = Vec::new();
    let mut reader = MavlinkReader::new(data);
    for _ in 0..MAX_FRAMES_PER_DATAGRAM {
        let Ok(raw) = reader.read_any_raw_message::<MavMessage>() else {
            break;
        };
        let whole: &[u8] = match &raw {
            mavlink::MAVLinkMessageRaw::V2(r) => r.raw_bytes(),
            mavlink::MAVLinkMessageRaw::V1(_) => &[],
        };
        if !accept(whole) {
            continue;
        }
        let (sys, comp) = (raw.system_id(), raw.component_id());
        let Ok(sys) = u8::try_from(sys) else { continue };
        if sys == own && comp == AUTOPILOT_COMPONENT {
            continue; // our own telemetry reflected back
        }
        let decoded = match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
            Ok(msg) => Decoded::Message(Box::new(msg)),
            Err(e) => match command_header(raw.message_id(), raw.payload()) {
                Some((cmd, ts, tc))
                    if (ts == 0 || ts == own) && (tc == 0 || tc == AUTOPILOT_COMPONENT) =>
                {
                    Decoded::UnknownCommand(cmd)
                }
                Some(_) => continue,
                None if ACTED_ON.contains(&raw.message_id()) => {
                    Decoded::Malformed(format!("Message {} rejected: {e}", raw.message_id()))
                }
                None => continue,
            },
        };
        out.push(Frame {
            system: sys,
            component: comp,
            decoded,
        });
    }
    out
}

/// Whether `msg` is for the vehicle with system id `own`: untargeted, broadcast, or aimed at
/// its autopilot (MAVSDK sends every command to every remote, so the rest is dropped).
pub fn addressed_to(msg: &MavMessage, own: u8) -> bool {
    !msg.target_system_id().is_some_and(|t| t != 0 && t != own)
        && !msg
            .target_component_id()
            .is_some_and(|c| c != 0 && c != AUTOPILOT_COMPONENT)
}

/// What the link does with a vehicle's response.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReplyKind {
    /// COMMAND_ACK for this command id.
    CommandAck(u16),
    /// PARAM_VALUE(s) or PARAM_ERROR.
    ParamRead,
    /// PARAM_ERROR on failure (success is echoed by the broadcast PARAM_VALUE).
    ParamSet,
    /// MISSION_ACK of this mission type.
    MissionAck(u8),
    /// MISSION_COUNT and a download snapshot of this mission type.
    MissionList(u8),
    /// MISSION_CURRENT with this item right away on success.
    MissionCurrent(u16),
    /// Nothing on success; STATUSTEXT (from the vehicle) on refusal.
    Silent,
}

/// One incoming message, translated.
#[derive(Debug, Clone, PartialEq)]
pub enum Inbound {
    /// Nothing to do (heartbeats, messages for another system, our own echoes).
    Ignore,
    /// For the vehicle, with how to answer.
    Vehicle(VehicleCommand, ReplyKind),
    /// Answered by the link itself.
    Link(LinkCommand),
    /// A mission upload starts: `count` items of `mission_type`.
    MissionCount {
        /// Items to come.
        count: u16,
        /// MAV_MISSION_TYPE.
        mission_type: u8,
    },
    /// One uploaded item.
    MissionItem {
        /// Sequence number.
        seq: u16,
        /// The item (INT form).
        item: MissionItem,
        /// MAV_MISSION_TYPE.
        mission_type: u8,
    },
    /// The downloader asks for item `seq` (`int`: as MISSION_ITEM_INT).
    MissionRequest {
        /// Sequence number.
        seq: u16,
        /// Answer with MISSION_ITEM_INT (else MISSION_ITEM).
        int: bool,
        /// MAV_MISSION_TYPE.
        mission_type: u8,
    },
    /// The downloader is done (or the uploader gave up).
    MissionAck,
    /// A message the vehicle cannot act on: say why (STATUSTEXT), at most once in a while.
    Notice(String),
}

fn name16(id: &[u8]) -> String {
    let name: Vec<u8> = id.iter().copied().take_while(|&b| b != 0).collect();
    String::from_utf8_lossy(&name).into_owned()
}

/// Degrees of a MISSION_ITEM coordinate to the INT form's integer (1e7 for global frames,
/// 1e4 m for the local one), saturating on nonsense.
fn to_int(v: f32, frame: u8) -> i32 {
    let scale = if frame == 1 { 1e4 } else { 1e7 };
    let x = f64::from(v) * scale;
    if x.is_finite() {
        x.round().clamp(i32::MIN as f64, i32::MAX as f64) as i32
    } else {
        0
    }
}

/// The INT form's integer back to MISSION_ITEM's float.
pub fn from_int(v: i32, frame: u8) -> f32 {
    let scale = if frame == 1 { 1e-4 } else { 1e-7 };
    (f64::from(v) * scale) as f32
}

/// A FOLLOW_TARGET's position and velocity. Its velocity is used whenever every component
/// is a number, as PX4 does (est_capabilities is not read: MAVSDK sets only its position bit
/// while sending the velocity it is given).
fn target_position(f: &mav::FOLLOW_TARGET_DATA) -> TargetPosition {
    let v = f.vel.map(f64::from);
    TargetPosition {
        at: Geodetic {
            lat_deg: f64::from(f.lat) * 1e-7,
            lon_deg: f64::from(f.lon) * 1e-7,
            alt_m: f64::from(f.alt),
        },
        velocity: v
            .iter()
            .all(|c| c.is_finite())
            .then(|| Vector3::new(v[0], v[1], v[2])),
    }
}

/// Translates `msg`, from a sender whose stamps run on `clock`, for a vehicle whose latest
/// state is `t` (local-frame setpoints and relative altitudes need it).
pub fn translate(
    msg: &MavMessage,
    clock: SenderClock,
    t: &Telemetry,
    plane: &TangentPlane,
) -> Inbound {
    use MavMessage as M;
    match msg {
        M::COMMAND_LONG(c) => translate_command(&c.into(), t, plane),
        M::COMMAND_INT(c) => translate_command(&c.into(), t, plane),
        M::SET_POSITION_TARGET_LOCAL_NED(s) => match local_setpoint(s, t, clock) {
            Ok(sp) => Inbound::Vehicle(VehicleCommand::Setpoint(sp), ReplyKind::Silent),
            Err(why) => Inbound::Notice(why),
        },
        M::SET_POSITION_TARGET_GLOBAL_INT(s) => match global_setpoint(s, t, plane, clock) {
            Ok(sp) => Inbound::Vehicle(VehicleCommand::Setpoint(sp), ReplyKind::Silent),
            Err(why) => Inbound::Notice(why),
        },
        // PX4 takes sticks addressed to it or to everyone
        M::MANUAL_CONTROL(m) if m.target != 0 && m.target != t.system_id => Inbound::Ignore,
        M::MANUAL_CONTROL(m) => match Sticks::from_mavlink(m.x, m.y, m.z, m.r) {
            Ok(s) => Inbound::Vehicle(VehicleCommand::ManualControl(s), ReplyKind::Silent),
            Err(why) => Inbound::Notice(why),
        },
        M::SET_ATTITUDE_TARGET(s) => match attitude_setpoint(s) {
            Ok(cmd) => Inbound::Vehicle(VehicleCommand::AttitudeSetpoint(cmd), ReplyKind::Silent),
            Err(why) => Inbound::Notice(why),
        },
        M::FOLLOW_TARGET(f) => Inbound::Vehicle(
            VehicleCommand::FollowTargetFix(target_position(f)),
            ReplyKind::Silent,
        ),
        M::PARAM_REQUEST_READ(p) => {
            let q = if p.param_index >= 0 {
                ParamQuery::Index(p.param_index as u16)
            } else {
                ParamQuery::Name(name16(&p.param_id[..]))
            };
            Inbound::Vehicle(VehicleCommand::ReadParams(q), ReplyKind::ParamRead)
        }
        M::PARAM_REQUEST_LIST(_) => Inbound::Vehicle(
            VehicleCommand::ReadParams(ParamQuery::All),
            ReplyKind::ParamRead,
        ),
        M::PARAM_SET(p) => Inbound::Vehicle(
            VehicleCommand::SetParam {
                name: name16(&p.param_id[..]),
                mav_type: p.param_type as u8,
                raw: p.param_value,
            },
            ReplyKind::ParamSet,
        ),
        M::MISSION_COUNT(m) => Inbound::MissionCount {
            count: m.count,
            mission_type: m.mission_type as u8,
        },
        M::MISSION_ITEM_INT(m) => Inbound::MissionItem {
            seq: m.seq,
            item: MissionItem {
                frame: m.frame as u8,
                command: m.command as u32 as u16,
                autocontinue: m.autocontinue != 0,
                params: [m.param1, m.param2, m.param3, m.param4],
                x: m.x,
                y: m.y,
                z: m.z,
            },
            mission_type: m.mission_type as u8,
        },
        M::MISSION_ITEM(m) => {
            let frame = m.frame as u8;
            Inbound::MissionItem {
                seq: m.seq,
                item: MissionItem {
                    frame,
                    command: m.command as u32 as u16,
                    autocontinue: m.autocontinue != 0,
                    params: [m.param1, m.param2, m.param3, m.param4],
                    x: to_int(m.x, frame),
                    y: to_int(m.y, frame),
                    z: m.z,
                },
                mission_type: m.mission_type as u8,
            }
        }
        M::MISSION_REQUEST_INT(m) => Inbound::MissionRequest {
            seq: m.seq,
            int: true,
            mission_type: m.mission_type as u8,
        },
        M::MISSION_REQUEST(m) => Inbound::MissionRequest {
            seq: m.seq,
            int: false,
            mission_type: m.mission_type as u8,
        },
        M::MISSION_REQUEST_LIST(m) => {
            let kind = m.mission_type as u8;
            let read = match kind {
                0 => VehicleCommand::ReadMission,
                1 => VehicleCommand::ReadFence,
                2 => VehicleCommand::ReadRally,
                // MAV_MISSION_TYPE_ALL lists nothing
                _ => return Inbound::Link(LinkCommand::EmptyList { mission_type: kind }),
            };
            Inbound::Vehicle(read, ReplyKind::MissionList(kind))
        }
        M::MISSION_ACK(_) => Inbound::MissionAck,
        M::MISSION_CLEAR_ALL(m) => {
            let kind = m.mission_type as u8;
            let clear = match kind {
                0 => VehicleCommand::ClearMission,
                1 => VehicleCommand::ClearFence,
                2 => VehicleCommand::ClearRally,
                _ => return Inbound::Link(LinkCommand::MissionAck { mission_type: kind }),
            };
            Inbound::Vehicle(clear, ReplyKind::MissionAck(kind))
        }
        M::MISSION_SET_CURRENT(m) => Inbound::Vehicle(
            VehicleCommand::SetMissionCurrent(m.seq),
            ReplyKind::MissionCurrent(m.seq),
        ),
        M::PING(p) if p.target_system == 0 => Inbound::Link(LinkCommand::Ping {
            time_usec: p.time_usec,
            seq: p.seq,
        }),
        M::TIMESYNC(s) if s.tc1 == 0 => Inbound::Link(LinkCommand::Timesync { ts1: s.ts1 }),
        M::REQUEST_DATA_STREAM(r) => Inbound::Link(LinkCommand::DataStream {
            stream: r.req_stream_id as u8,
            hz: r.req_message_rate,
            start: r.start_stop != 0,
        }),
        _ => Inbound::Ignore,
    }
}

#[cfg(test)]
#[path = "inbound_tests.rs"]
mod tests;
