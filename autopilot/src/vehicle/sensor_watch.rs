//! Which sensors deliver, judged from the data alone: each sensor's newest sample time
//! ([`SensorTimes`]) against a timeout on the step clock. Nothing tells the vehicle that a
//! sensor failed; a real autopilot only sees samples stop coming, and so does this one.
//!
//! GNSS is late after COM_POS_FS_DELAY (PX4's position-loss delay, 1 s): the horizontal
//! position is then lost and the position failsafe acts (`position_loss.rs`). The others
//! after a fixed silence, a few of their sample intervals: the barometer after 0.5 s (the
//! altitude then comes from GNSS alone), the magnetometer after 1 s, the gyro and the
//! accelerometer after 0.1 s (the rate loop has nothing left to close on).

use crate::hal::{SensorTimes, TimeUs};

/// A sensor the vehicle watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sensor {
    /// The GNSS receiver behind the horizontal position and velocity.
    Gnss,
    /// The barometer.
    Baro,
    /// The magnetometer.
    Mag,
    /// The gyroscope.
    Gyro,
    /// The accelerometer.
    Accel,
}

impl Sensor {
    const ALL: [Sensor; 5] = [
        Sensor::Gnss,
        Sensor::Baro,
        Sensor::Mag,
        Sensor::Gyro,
        Sensor::Accel,
    ];

    fn sampled(self, t: &SensorTimes) -> TimeUs {
        match self {
            Sensor::Gnss => t.gnss,
            Sensor::Baro => t.baro,
            Sensor::Mag => t.mag,
            Sensor::Gyro => t.gyro,
            Sensor::Accel => t.accel,
        }
    }

    fn timeout(self, pos_fs_delay: f64) -> f64 {
        match self {
            Sensor::Gnss => pos_fs_delay,
            Sensor::Baro => 0.5,
            Sensor::Mag => 1.0,
            Sensor::Gyro | Sensor::Accel => 0.1,
        }
    }

    /// What PX4's health checks say when this sensor's data stop.
    pub fn lost_text(self) -> &'static str {
        match self {
            Sensor::Gnss => "No valid local position estimate",
            Sensor::Baro => "No valid data from Baro 0",
            Sensor::Mag => "No valid data from Compass 0",
            Sensor::Gyro => "No valid data from Gyro 0",
            Sensor::Accel => "No valid data from Accel 0",
        }
    }

    /// What is said when its data come back.
    pub fn regained_text(self) -> &'static str {
        match self {
            Sensor::Gnss => "Local position estimate valid again",
            Sensor::Baro => "Baro 0 data valid again",
            Sensor::Mag => "Compass 0 data valid again",
            Sensor::Gyro => "Gyro 0 data valid again",
            Sensor::Accel => "Accel 0 data valid again",
        }
    }
}

/// Which sensors deliver, as SYS_STATUS reports their health (MAVSDK's `health()`: GNSS is
/// `is_global_position_ok` and `is_local_position_ok`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorHealth {
    /// GNSS (MAV_SYS_STATUS_SENSOR_GPS).
    pub gnss: bool,
    /// Barometer (MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE).
    pub baro: bool,
    /// Magnetometer (MAV_SYS_STATUS_SENSOR_3D_MAG).
    pub mag: bool,
    /// Gyroscope (MAV_SYS_STATUS_SENSOR_3D_GYRO).
    pub gyro: bool,
    /// Accelerometer (MAV_SYS_STATUS_SENSOR_3D_ACCEL).
    pub accel: bool,
}

impl SensorHealth {
    /// Every sensor delivering.
    pub const ALL_OK: SensorHealth = SensorHealth {
        gnss: true,
        baro: true,
        mag: true,
        gyro: true,
        accel: true,
    };
}

/// The sensors found silent at the last check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) struct SensorWatch {
    lost: [bool; 5],
}

impl SensorWatch {
    /// Checks every sensor's newest sample in `sampled` against its timeout at `now`;
    /// returns the sensors whose state changed, each with whether it is now lost.
    pub(super) fn check(
        &mut self,
        sampled: &SensorTimes,
        now: TimeUs,
        pos_fs_delay: f64,
    ) -> Vec<(Sensor, bool)> {
        let mut changed = Vec::new();
        for (i, s) in Sensor::ALL.into_iter().enumerate() {
            let age = (now - s.sampled(sampled)).as_secs_f64();
            let lost = age > s.timeout(pos_fs_delay);
            if lost != self.lost[i] {
                self.lost[i] = lost;
                changed.push((s, lost));
            }
        }
        changed
    }

    /// Whether `sensor` was silent at the last check.
    pub(super) fn lost(&self, sensor: Sensor) -> bool {
        self.lost[Sensor::ALL.iter().position(|s| *s == sensor).unwrap_or(0)]
    }

    /// Whether the horizontal position is valid (GNSS delivers).
    pub(super) fn position_valid(&self) -> bool {
        !self.lost(Sensor::Gnss)
    }

    /// The health SYS_STATUS reports.
    pub(super) fn health(&self) -> SensorHealth {
        SensorHealth {
            gnss: !self.lost(Sensor::Gnss),
            baro: !self.lost(Sensor::Baro),
            mag: !self.lost(Sensor::Mag),
            gyro: !self.lost(Sensor::Gyro),
            accel: !self.lost(Sensor::Accel),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(t: u64) -> TimeUs {
        TimeUs::from_millis(t)
    }

    #[test]
    fn gnss_is_lost_only_after_com_pos_fs_delay_without_a_fix_and_back_with_the_next() {
        let mut w = SensorWatch::default();
        let mut t = SensorTimes::all(ms(0));
        assert!(w.check(&t, ms(0), 1.0).is_empty());
        // the fix stops at 0 while the rest keeps coming
        for now in (1..=1000).map(ms) {
            t = SensorTimes {
                gnss: ms(0),
                ..SensorTimes::all(now)
            };
            assert!(w.check(&t, now, 1.0).is_empty(), "{now:?}");
        }
        assert!(w.position_valid());
        t.baro = ms(1001);
        t.mag = ms(1001);
        t.gyro = ms(1001);
        t.accel = ms(1001);
        assert_eq!(w.check(&t, ms(1001), 1.0), vec![(Sensor::Gnss, true)]);
        assert!(!w.position_valid() && !w.health().gnss && w.health().baro);
        // a longer COM_POS_FS_DELAY would have waited
        assert!(SensorWatch::default().check(&t, ms(1001), 2.0).is_empty());
        let back = SensorTimes::all(ms(1500));
        assert_eq!(w.check(&back, ms(1500), 1.0), vec![(Sensor::Gnss, false)]);
        assert_eq!(w.health(), SensorHealth::ALL_OK);
    }

    #[test]
    fn each_sensor_has_its_own_silence() {
        let mut w = SensorWatch::default();
        let stopped = SensorTimes::all(ms(0));
        assert!(w.check(&stopped, ms(100), 1.0).is_empty());
        let mut at_101 = w.check(&stopped, ms(101), 1.0);
        at_101.sort_by_key(|(s, _)| *s as u8);
        assert_eq!(at_101, vec![(Sensor::Gyro, true), (Sensor::Accel, true)]);
        assert_eq!(w.check(&stopped, ms(501), 1.0), vec![(Sensor::Baro, true)]);
        let late = w.check(&stopped, ms(1001), 1.0);
        assert_eq!(late, vec![(Sensor::Gnss, true), (Sensor::Mag, true)]);
        let h = w.health();
        assert!(!(h.gnss || h.baro || h.mag || h.gyro || h.accel));
        // a sample stamped after the check's time (clock skew) is simply fresh
        let mut fresh = SensorWatch::default();
        assert!(fresh.check(&SensorTimes::all(ms(9)), ms(5), 1.0).is_empty());
    }
}
