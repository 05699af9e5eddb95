//! MAVLink 2 frames out, and the two messages built by hand: COMMAND_ACK, because it must
//! answer command ids the generated `MavCmd` enum does not know (UNSUPPORTED, never silence),
//! and the header fields of a COMMAND_* frame that failed to decode for the same reason.

use crate::vehicle::Response;
use mavlink::dialects::common::MavMessage;
use mavlink::{MAVLinkV2MessageRaw, MavHeader};

/// COMMAND_ACK's message id and CRC extra byte.
const COMMAND_ACK_ID: u32 = 77;
const COMMAND_ACK_CRC_EXTRA: u8 = 143;

/// The MAV_RESULT a COMMAND_ACK gives for the vehicle's answer `r`: PX4's codes,
/// TEMPORARILY_REJECTED (1) for "not now", DENIED (2) for "not like this", UNSUPPORTED (3),
/// FAILED (4), ACCEPTED (0) otherwise.
pub fn ack_result(r: &Response) -> u8 {
    match r {
        Response::TemporarilyRejected(_) => 1,
        Response::Denied(_) | Response::ParamError { .. } | Response::MissionRejected { .. } => 2,
        Response::Unsupported(_) => 3,
        Response::Failed(_) => 4,
        _ => 0,
    }
}

/// `msg` as a MAVLink 2 frame from `system`/`component` with sequence `seq`.
pub fn encode(system: u8, component: u8, seq: u8, msg: &MavMessage) -> Vec<u8> {
    let mut raw = MAVLinkV2MessageRaw::new();
    raw.serialize_message(
        MavHeader {
            system_id: system.into(),
            component_id: component,
            sequence: seq,
        },
        msg,
    );
    raw.raw_bytes().to_vec()
}

/// A MAVLink 2 frame of message `id` with `payload` (trailing zeros trimmed as MAVLink 2 does).
pub fn raw_v2(
    system: u8,
    component: u8,
    seq: u8,
    id: u32,
    crc_extra: u8,
    payload: &[u8],
) -> Vec<u8> {
    // at most 255 bytes (the length is one byte), at least one kept when all are zero
    let keep = payload.iter().rposition(|&b| b != 0).map_or(1, |i| i + 1);
    let body: Vec<u8> = payload.iter().copied().take(keep.min(255)).collect();
    let mut f = Vec::with_capacity(12 + body.len());
    f.extend_from_slice(&[0xFD, body.len() as u8, 0, 0, seq, system, component]);
    let [a, b, c, _] = id.to_le_bytes();
    f.extend_from_slice(&[a, b, c]);
    f.extend_from_slice(&body);
    let crc = mavlink::calculate_crc(f.get(1..).unwrap_or_default(), crc_extra);
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

/// COMMAND_ACK of command `command` with MAV_RESULT `result`, to `target`.
pub fn command_ack(system: u8, seq: u8, command: u16, result: u8, target: (u8, u8)) -> Vec<u8> {
    let mut p = [0u8; 10];
    p[0..2].copy_from_slice(&command.to_le_bytes());
    p[2] = result;
    p[8] = target.0;
    p[9] = target.1;
    raw_v2(system, 1, seq, COMMAND_ACK_ID, COMMAND_ACK_CRC_EXTRA, &p)
}

/// Command id and target (system, component) of a COMMAND_LONG (76) or COMMAND_INT (75)
/// payload, read without decoding the rest (the command may be unknown to the dialect).
pub fn command_header(message_id: u32, payload: &[u8]) -> Option<(u16, u8, u8)> {
    if message_id != 75 && message_id != 76 {
        return None;
    }
    let mut p = [0u8; 35];
    for (d, s) in p.iter_mut().zip(payload) {
        *d = *s;
    }
    Some((u16::from_le_bytes([p[28], p[29]]), p[30], p[31]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::MavlinkReader;

    #[test]
    fn a_hand_built_ack_decodes_with_the_crate() {
        let f = command_ack(3, 9, 400, 4, (255, 190));
        let mut r = MavlinkReader::new(&f[..]);
        let (h, m) = r.read_any_message::<MavMessage>().unwrap();
        assert_eq!((h.system_id, h.component_id, h.sequence), (3, 1, 9));
        let MavMessage::COMMAND_ACK(a) = m else {
            panic!("{m:?}")
        };
        assert_eq!(a.command as u32, 400);
        assert_eq!(a.result as u8, 4);
        assert_eq!((a.target_system, a.target_component), (255, 190));
        // an ACK of a command id the dialect does not know still frames correctly
        let f = command_ack(3, 0, 31_999, 3, (255, 0));
        let mut r = MavlinkReader::new(&f[..]);
        assert!(r.read_any_raw_message::<MavMessage>().is_ok());
    }
}
