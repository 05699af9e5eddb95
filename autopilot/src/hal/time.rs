//! Simulation and flight time as an integer count of microseconds.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Sub};

/// A point in time (or a duration) in whole microseconds since boot.
///
/// Time is an integer so that 1 kHz stepping never accumulates rounding error and the
/// same run always lands on the same instants (determinism is a contract of the project).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
)]
pub struct TimeUs(pub u64);

impl TimeUs {
    /// Time zero: boot, or the start of a scenario.
    pub const ZERO: TimeUs = TimeUs(0);

    /// A time from whole milliseconds.
    pub const fn from_millis(ms: u64) -> Self {
        TimeUs(ms * 1_000)
    }

    /// A time from seconds, rounded to the nearest microsecond (negative values give zero).
    pub fn from_secs_f64(s: f64) -> Self {
        TimeUs((s * 1e6).round().max(0.0) as u64)
    }

    /// This time in seconds.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 * 1e-6
    }

    /// This time in whole milliseconds (MAVLink's `time_boot_ms`), truncated.
    pub fn as_millis(self) -> u64 {
        self.0 / 1_000
    }
}

impl Add for TimeUs {
    type Output = TimeUs;
    fn add(self, rhs: TimeUs) -> TimeUs {
        TimeUs(self.0 + rhs.0)
    }
}

impl Sub for TimeUs {
    type Output = TimeUs;
    /// Saturating: a time before another gives a zero duration, never an overflow panic.
    fn sub(self, rhs: TimeUs) -> TimeUs {
        TimeUs(self.0.saturating_sub(rhs.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_round_trip_at_microsecond_resolution() {
        let t = TimeUs::from_secs_f64(4.000_001);
        assert_eq!(t, TimeUs(4_000_001));
        assert!((t.as_secs_f64() - 4.000_001).abs() < 1e-12);
        assert_eq!(TimeUs::from_millis(1500).as_millis(), 1500);
        assert_eq!(TimeUs(5) - TimeUs(7), TimeUs::ZERO);
    }
}
