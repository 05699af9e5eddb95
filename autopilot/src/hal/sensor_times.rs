//! When each sensor behind a frame last delivered: a failed sensor is absent from the data
//! only as a sample time that stops moving, which is all a real autopilot sees of it.

use super::TimeUs;
use serde::{Deserialize, Serialize};

/// The time of the newest sample each sensor contributed to a [`super::SensorFrame`].
///
/// A healthy sensor's time is the frame's own. A sensor that stops delivering leaves its
/// channels at their last values (the estimate dead-reckons on them) and its time where it
/// was; the autopilot times that silence against its own timeouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SensorTimes {
    /// GNSS receiver: the horizontal position and velocity of the estimate.
    pub gnss: TimeUs,
    /// Barometer: without it the estimate's altitude comes from GNSS alone.
    pub baro: TimeUs,
    /// Magnetometer: the heading reference of the attitude estimate.
    pub mag: TimeUs,
    /// Gyroscope: `SensorFrame::gyro`.
    pub gyro: TimeUs,
    /// Accelerometer: `SensorFrame::accel`.
    pub accel: TimeUs,
}

impl SensorTimes {
    /// Every sensor sampled at `time`.
    pub fn all(time: TimeUs) -> Self {
        SensorTimes {
            gnss: time,
            baro: time,
            mag: time,
            gyro: time,
            accel: time,
        }
    }
}
