//! Sensor failures as PX4's SITL injects them (MAV_CMD_INJECT_FAILURE, FAILURE_TYPE_OFF): a
//! sensor switched off stops delivering. The frame the autopilot reads shows nothing else: no
//! flag says "failed", only channels that stop changing and a sample time that stops.

use autopilot::hal::SensorFrame;

/// A sensor the simulation can fail (MAVLink FAILURE_UNIT_SENSOR_*).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorUnit {
    /// FAILURE_UNIT_SENSOR_GYRO (0).
    Gyro,
    /// FAILURE_UNIT_SENSOR_ACCEL (1).
    Accel,
    /// FAILURE_UNIT_SENSOR_MAG (2).
    Mag,
    /// FAILURE_UNIT_SENSOR_BARO (3).
    Baro,
    /// FAILURE_UNIT_SENSOR_GPS (4).
    Gnss,
}

impl SensorUnit {
    /// Every unit, in FAILURE_UNIT order.
    pub const ALL: [SensorUnit; 5] = [
        SensorUnit::Gyro,
        SensorUnit::Accel,
        SensorUnit::Mag,
        SensorUnit::Baro,
        SensorUnit::Gnss,
    ];

    /// The unit of MAVLink FAILURE_UNIT `unit`, if it is a simulated sensor.
    pub fn from_mavlink(unit: u16) -> Option<Self> {
        Self::ALL.get(usize::from(unit)).copied()
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// The sensors switched off on one vehicle, and the last frame delivered (what an absent
/// channel holds).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SensorFailures {
    off: [bool; 5],
    last: Option<SensorFrame>,
}

impl SensorFailures {
    /// Switches `unit` off (FAILURE_TYPE_OFF) from the next sample on, or back on
    /// (FAILURE_TYPE_OK).
    pub fn set_off(&mut self, unit: SensorUnit, off: bool) {
        self.off[unit.index()] = off;
    }

    /// Whether `unit` is off.
    pub fn is_off(&self, unit: SensorUnit) -> bool {
        self.off[unit.index()]
    }

    /// Whether every sensor works (the frame passes through untouched).
    pub fn none(&self) -> bool {
        !self.off.contains(&true)
    }

    /// Applies the failures to `frame`, a fresh sample: a unit that is off keeps its last
    /// sample time, and its channels the values they last delivered. GNSS off holds the
    /// horizontal position and velocity (the vertical channel stays with the barometer);
    /// barometer off leaves the altitude to GNSS and magnetometer off the heading to the
    /// gyro, so only their sample times show it.
    pub fn apply(&mut self, frame: &mut SensorFrame) {
        if let Some(last) = self.last {
            let off = |u: SensorUnit| self.off[u.index()];
            if off(SensorUnit::Gnss) {
                frame.position.x = last.position.x;
                frame.position.y = last.position.y;
                frame.velocity.x = last.velocity.x;
                frame.velocity.y = last.velocity.y;
                frame.sampled.gnss = last.sampled.gnss;
            }
            if off(SensorUnit::Baro) {
                frame.sampled.baro = last.sampled.baro;
            }
            if off(SensorUnit::Mag) {
                frame.sampled.mag = last.sampled.mag;
            }
            if off(SensorUnit::Gyro) {
                frame.gyro = last.gyro;
                frame.sampled.gyro = last.sampled.gyro;
            }
            if off(SensorUnit::Accel) {
                frame.accel = last.accel;
                frame.sampled.accel = last.sampled.accel;
            }
        }
        self.last = Some(*frame);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::hal::TimeUs;
    use nalgebra::Vector3;

    fn frame(ms: u64, x: f64) -> SensorFrame {
        let mut f = SensorFrame::at_rest(TimeUs::from_millis(ms), Vector3::new(x, x, -x), 9.81);
        f.velocity = Vector3::new(x, -x, 0.5 * x);
        f.gyro = Vector3::repeat(x);
        f.accel = Vector3::new(0.0, 0.0, -9.81 - x);
        f
    }

    #[test]
    fn gnss_off_holds_the_horizontal_channel_and_its_time_while_the_vertical_goes_on() {
        let mut s = SensorFailures::default();
        let mut a = frame(10, 1.0);
        s.apply(&mut a);
        s.set_off(SensorUnit::Gnss, true);
        let mut b = frame(20, 2.0);
        s.apply(&mut b);
        let mut c = frame(30, 3.0);
        s.apply(&mut c);
        assert_eq!((c.position.x, c.position.y), (1.0, 1.0));
        assert_eq!((c.velocity.x, c.velocity.y), (1.0, -1.0));
        assert_eq!((c.position.z, c.velocity.z), (-3.0, 1.5));
        assert_eq!(c.sampled.gnss, TimeUs::from_millis(10));
        assert_eq!(c.sampled.baro, TimeUs::from_millis(30));
        assert_eq!(c.gyro, Vector3::repeat(3.0));
        // FAILURE_TYPE_OK: the next sample is live again
        s.set_off(SensorUnit::Gnss, false);
        let mut d = frame(40, 4.0);
        s.apply(&mut d);
        assert_eq!(d, frame(40, 4.0));
    }

    #[test]
    fn imu_off_holds_its_last_values_and_times() {
        let mut s = SensorFailures::default();
        let mut a = frame(10, 1.0);
        s.apply(&mut a);
        s.set_off(SensorUnit::Gyro, true);
        s.set_off(SensorUnit::Accel, true);
        let mut b = frame(20, 2.0);
        s.apply(&mut b);
        assert!(s.is_off(SensorUnit::Gyro) && !s.is_off(SensorUnit::Gnss));
        assert_eq!(b.gyro, Vector3::repeat(1.0));
        assert_eq!(b.sampled.gyro, TimeUs::from_millis(10));
        assert_eq!(b.accel, frame(10, 1.0).accel);
        assert_eq!(b.sampled.accel, TimeUs::from_millis(10));
        assert_eq!(b.position, frame(20, 2.0).position);
    }

    #[test]
    fn baro_and_mag_off_show_only_in_their_times_and_units_map_from_mavlink() {
        let mut s = SensorFailures::default();
        assert!(s.none());
        let mut a = frame(10, 1.0);
        s.apply(&mut a);
        s.set_off(SensorUnit::Baro, true);
        s.set_off(SensorUnit::Mag, true);
        let mut b = frame(20, 2.0);
        s.apply(&mut b);
        let mut want = frame(20, 2.0);
        want.sampled.baro = TimeUs::from_millis(10);
        want.sampled.mag = TimeUs::from_millis(10);
        assert_eq!(b, want);
        assert_eq!(SensorUnit::from_mavlink(4), Some(SensorUnit::Gnss));
        assert_eq!(SensorUnit::from_mavlink(3), Some(SensorUnit::Baro));
        assert_eq!(SensorUnit::from_mavlink(5), None);
    }
}
