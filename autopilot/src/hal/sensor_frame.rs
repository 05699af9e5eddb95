//! What flight code knows of the world at one step.

use super::{ROTOR_COUNT, SensorTimes, TimeUs};
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// One sample of every sensor the autopilot reads, taken at `time`.
///
/// Position and velocity stand for a fused GNSS/INS estimate in the shared world frame (NED,
/// metres from the geodetic origin); attitude for the AHRS output. The plant produces these
/// ideal or with seeded noise, bias and delay; the autopilot cannot tell which.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorFrame {
    /// When the sample was taken.
    pub time: TimeUs,
    /// Position in the world frame, NED, m.
    pub position: Vector3<f64>,
    /// Ground velocity (rate of change of `position`), NED, m/s.
    pub velocity: Vector3<f64>,
    /// Attitude: rotation from the body frame (FRD) to the world frame (NED).
    pub attitude: UnitQuaternion<f64>,
    /// Body angular rate (gyro), FRD, rad/s.
    pub gyro: Vector3<f64>,
    /// Specific force (accelerometer), FRD, m/s²: reads −g along body z when resting level.
    pub accel: Vector3<f64>,
    /// Rotor speed magnitudes, rad/s, PX4 quad-X order (ESC telemetry).
    pub rotor_speed: [f64; ROTOR_COUNT],
    /// The power module's reading of the flight pack, when the vehicle has one.
    pub power: Option<PowerReading>,
    /// When each sensor behind the frame last delivered (all `time` while they work).
    pub sampled: SensorTimes,
}

/// What a power module measures of the flight pack: the voltage at its terminals (sagging
/// under load) and the current drawn from it. The state of charge is not measured: the
/// autopilot estimates it from these, as PX4's battery estimator does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PowerReading {
    /// Terminal voltage, V.
    pub voltage: f64,
    /// Current drawn, A (positive discharging).
    pub current: f64,
}

impl SensorFrame {
    /// A vehicle at rest at `position`, level, rotors stopped: the state at power-on.
    pub fn at_rest(time: TimeUs, position: Vector3<f64>, gravity: f64) -> Self {
        SensorFrame {
            time,
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            gyro: Vector3::zeros(),
            accel: Vector3::new(0.0, 0.0, -gravity),
            rotor_speed: [0.0; ROTOR_COUNT],
            power: None,
            sampled: SensorTimes::all(time),
        }
    }
}
