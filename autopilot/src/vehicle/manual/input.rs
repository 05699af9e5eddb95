//! The MANUAL_CONTROL stream on the vehicle's own clock: the latest sticks, whether they are
//! fresh (COM_RC_LOSS_T), and whether their loss may fail safe in this flight.

use super::Sticks;
use crate::hal::TimeUs;

/// The latest sticks and what their silence has done.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ManualInput {
    last: Option<(Sticks, TimeUs)>,
    /// The stream's silence has been reported (until it is back).
    lost: bool,
    /// No fresh sticks when the vehicle armed: as in PX4, their absence is then no failsafe
    /// (a vehicle flown without a joystick never loses one), until they arrive.
    lost_at_arming: bool,
}

impl ManualInput {
    /// Sticks `s` arrived at `now`; true if the stream was lost and is back.
    pub fn receive(&mut self, s: Sticks, now: TimeUs) -> bool {
        self.last = Some((s, now));
        self.lost_at_arming = false;
        std::mem::take(&mut self.lost)
    }

    /// The sticks if the last sample is at most `timeout` s old.
    pub fn fresh(&self, now: TimeUs, timeout: f64) -> Option<Sticks> {
        self.last
            .filter(|(_, t)| (now - *t).as_secs_f64() <= timeout)
            .map(|(s, _)| s)
    }

    /// The sticks to fly: the fresh ones, else centred (PX4 zeroes timed-out sticks).
    pub fn flown(&self, now: TimeUs, timeout: f64) -> Sticks {
        self.fresh(now, timeout).unwrap_or(Sticks::CENTRED)
    }

    /// The vehicle arms at `now`: remember whether sticks were there.
    pub fn arming(&mut self, now: TimeUs, timeout: f64) {
        self.lost_at_arming = self.fresh(now, timeout).is_none();
    }

    /// Whether the stream has just gone silent for longer than `timeout` (once per loss),
    /// and counts as a loss in this flight.
    pub fn newly_lost(&mut self, now: TimeUs, timeout: f64) -> bool {
        if self.lost || self.lost_at_arming || self.last.is_none() {
            return false;
        }
        if self.fresh(now, timeout).is_some() {
            return false;
        }
        self.lost = true;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: f64) -> TimeUs {
        TimeUs::from_secs_f64(s)
    }

    #[test]
    fn silence_longer_than_the_timeout_is_one_loss_and_new_sticks_end_it() {
        let mut m = ManualInput::default();
        assert!(!m.newly_lost(at(5.0), 0.5), "never heard: no loss");
        m.receive(Sticks::CENTRED, at(1.0));
        assert!(m.fresh(at(1.5), 0.5).is_some());
        assert!(!m.newly_lost(at(1.5), 0.5));
        assert!(m.newly_lost(at(1.51), 0.5));
        assert!(!m.newly_lost(at(2.0), 0.5), "reported once");
        let s = Sticks {
            pitch: 0.5,
            ..Sticks::CENTRED
        };
        assert_eq!(m.flown(at(2.0), 0.5), Sticks::CENTRED);
        assert!(m.receive(s, at(2.0)), "regained");
        assert_eq!(m.flown(at(2.1), 0.5), s);
    }

    #[test]
    fn no_sticks_at_arming_is_no_loss_until_they_come() {
        let mut m = ManualInput::default();
        m.arming(at(0.0), 0.5);
        m.receive(Sticks::CENTRED, at(1.0));
        m.arming(at(10.0), 0.5);
        assert!(!m.newly_lost(at(20.0), 0.5));
        m.receive(Sticks::CENTRED, at(21.0));
        assert!(m.newly_lost(at(21.6), 0.5));
    }
}
