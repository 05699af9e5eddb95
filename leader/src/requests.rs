//! The commands the formation leader has asked of its vehicles, each resent until the
//! vehicle ACKs it (or refuses it, or too many tries went unanswered), and found again by
//! what it was for. No sockets, no clock: the leader sends what [`Requests::due`] hands back at the time
//! it gives.

use mavlink::dialects::common::{self as mav, MavCmd};

/// A command not ACKed is resent after this long, s.
const RESEND: f64 = 0.3;
/// ... this many times at most.
const MAX_TRIES: u32 = 20;
/// An answered request is forgotten after this long, s.
const KEEP: f64 = 30.0;

/// Why a command was sent, so its outcome is found again.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Purpose {
    /// DO_SET_MODE.
    Mode,
    /// Arming.
    Arm,
    /// NAV_TAKEOFF.
    Takeoff,
    /// A scenario's timeline (fault injection).
    Timeline,
}

#[derive(Debug, Clone)]
struct Pending {
    vehicle: usize,
    purpose: Purpose,
    command: MavCmd,
    params: [f32; 7],
    /// When it was last sent (leader time, s).
    sent: Option<f64>,
    tries: u32,
    result: Option<bool>,
}

/// Every request and its outcome.
#[derive(Debug, Clone, Default)]
pub(crate) struct Requests(Vec<Pending>);

impl Requests {
    /// Asks `command` of `vehicle`; an unanswered request of the same command to the same
    /// vehicle is superseded, and the outcome of an earlier one for `purpose` forgotten.
    pub fn ask(&mut self, vehicle: usize, purpose: Purpose, command: MavCmd, params: [f32; 7]) {
        self.0.retain(|p| {
            p.vehicle != vehicle
                || (p.command != command || p.result.is_some())
                    && (p.purpose != purpose || p.result.is_none())
        });
        self.0.push(Pending {
            vehicle,
            purpose,
            command,
            params,
            sent: None,
            tries: 0,
            result: None,
        });
    }

    /// The outcome of the latest `purpose` request to `vehicle`: `None` if never asked,
    /// `Some(None)` while unanswered.
    pub fn status(&self, vehicle: usize, purpose: Purpose) -> Option<Option<bool>> {
        self.0
            .iter()
            .rev()
            .find(|p| p.vehicle == vehicle && p.purpose == purpose)
            .map(|p| p.result)
    }

    /// Forgets every request of `purposes` to `vehicle` (a new launch starts afresh).
    pub fn forget(&mut self, vehicle: usize, purposes: &[Purpose]) {
        self.0
            .retain(|p| !(p.vehicle == vehicle && purposes.contains(&p.purpose)));
    }

    /// Whether every request of `purpose` is answered.
    pub fn settled(&self, purpose: Purpose) -> bool {
        self.0
            .iter()
            .filter(|p| p.purpose == purpose)
            .all(|p| p.result.is_some())
    }

    /// `vehicle`'s COMMAND_ACK: `true` if it refused a request (not just "later").
    pub fn acked(&mut self, vehicle: usize, a: &mav::COMMAND_ACK_DATA) -> bool {
        let ok = a.result == mav::MavResult::MAV_RESULT_ACCEPTED;
        let temporary = matches!(
            a.result,
            mav::MavResult::MAV_RESULT_TEMPORARILY_REJECTED
                | mav::MavResult::MAV_RESULT_IN_PROGRESS
        );
        let mut refused = false;
        for p in self
            .0
            .iter_mut()
            .filter(|p| p.vehicle == vehicle && p.command == a.command && p.result.is_none())
        {
            if ok {
                p.result = Some(true);
            } else if !temporary {
                p.result = Some(false);
                refused = true;
            }
        }
        refused
    }

    /// What to send at leader time `now` (first sends, and resends after [`RESEND`]); a
    /// request tried [`MAX_TRIES`] times counts as refused.
    pub fn due(&mut self, now: f64) -> Vec<(usize, MavCmd, [f32; 7])> {
        let mut out = Vec::new();
        for p in self.0.iter_mut() {
            if p.result.is_some() || p.sent.is_some_and(|s| now - s < RESEND) {
                continue;
            }
            if p.tries >= MAX_TRIES {
                p.result = Some(false);
                continue;
            }
            p.tries += 1;
            p.sent = Some(now);
            out.push((p.vehicle, p.command, p.params));
        }
        out
    }

    /// Forgets answered requests older than [`KEEP`] at leader time `now`.
    pub fn prune(&mut self, now: f64) {
        self.0
            .retain(|p| p.result.is_none() || p.sent.is_some_and(|s| now - s < KEEP));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ack(command: MavCmd, result: mav::MavResult) -> mav::COMMAND_ACK_DATA {
        mav::COMMAND_ACK_DATA {
            command,
            result,
            ..Default::default()
        }
    }

    #[test]
    fn a_request_is_sent_once_until_answered_and_a_newer_one_supersedes_it() {
        let mut r = Requests::default();
        r.ask(0, Purpose::Mode, MavCmd::MAV_CMD_DO_SET_MODE, [1.0; 7]);
        r.ask(
            1,
            Purpose::Arm,
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0; 7],
        );
        assert_eq!(r.due(1.0).len(), 2);
        assert!(r.due(1.2).is_empty(), "resent before RESEND");
        assert_eq!(r.status(0, Purpose::Mode), Some(None));
        r.ask(0, Purpose::Mode, MavCmd::MAV_CMD_DO_SET_MODE, [2.0; 7]);
        assert!(!r.acked(
            0,
            &ack(
                MavCmd::MAV_CMD_DO_SET_MODE,
                mav::MavResult::MAV_RESULT_ACCEPTED
            )
        ));
        assert_eq!(r.status(0, Purpose::Mode), Some(Some(true)));
        assert!(!r.settled(Purpose::Arm));
        assert!(!r.acked(
            1,
            &ack(
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                mav::MavResult::MAV_RESULT_TEMPORARILY_REJECTED
            )
        ));
        assert_eq!(r.status(1, Purpose::Arm), Some(None));
        assert!(r.acked(
            1,
            &ack(
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                mav::MavResult::MAV_RESULT_DENIED
            )
        ));
        assert_eq!(r.status(1, Purpose::Arm), Some(Some(false)));
        assert!(r.settled(Purpose::Arm));
        r.forget(1, &[Purpose::Arm]);
        assert_eq!(r.status(1, Purpose::Arm), None);
    }
}
