//! What the autopilot is told of the plant: ideal, or with seeded noise, bias and delay.

use super::SimVehicle;
use super::seeding::{RandomUse, seeded_rng};
use super::sensor_failures::SensorFailures;
use autopilot::hal::{ROTOR_COUNT, SensorFrame, SensorTimes, TimeUs};
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Imperfections of one three-axis sensor channel.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VectorChannel {
    /// Standard deviation of the white Gaussian noise on each axis, per sample.
    pub sigma: f64,
    /// Constant bias added on each axis (sensor frame).
    pub bias: [f64; 3],
    /// Delay in samples (steps): the reading is the truth of that many steps before.
    pub delay_steps: usize,
}

/// Imperfections of the rotor-speed channel (ESC telemetry), the same for every rotor.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RotorChannel {
    /// Standard deviation of the white Gaussian noise, rad/s.
    pub sigma: f64,
    /// Constant bias, rad/s.
    pub bias: f64,
    /// Delay in samples (steps).
    pub delay_steps: usize,
}

/// How each sensor departs from the truth. The attitude (the AHRS output) is always ideal.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// Position (the EKF's fused GNSS/INS estimate), NED, m.
    pub position: VectorChannel,
    /// Ground velocity (the EKF's), NED, m/s.
    pub velocity: VectorChannel,
    /// Body rate (gyro), FRD, rad/s.
    pub gyro: VectorChannel,
    /// Specific force (accelerometer), FRD, m/s².
    pub accel: VectorChannel,
    /// Rotor speeds (ESC telemetry), rad/s.
    pub rotor_speed: RotorChannel,
}

impl SensorModel {
    /// Perfect sensors: the frame is the plant's state (the chapter's "ideal case").
    pub fn ideal() -> Self {
        SensorModel::default()
    }

    /// Noise levels of a GNSS-aided EKF and a MEMS IMU sampled at 1 kHz, no bias or delay:
    /// - position σ 0.02 m, velocity σ 0.02 m/s: the sample-to-sample jitter of an EKF
    ///   output fusing RTK-class GNSS with the IMU (its slow absolute error is a bias, not
    ///   white noise, and is shared by a whole formation flying off one base station);
    /// - gyro σ 0.005 rad/s: PX4's Gazebo IMU noise density 1.87e-4 rad/s/√Hz over the
    ///   500 Hz Nyquist band of a 1 kHz sample (0.0042 rad/s), rounded up;
    /// - accelerometer σ 0.05 m/s²: the same model's 1.86e-3 m/s²/√Hz over 500 Hz
    ///   (0.042 m/s²), rounded up;
    /// - rotor speed σ 2 rad/s (≈ 19 rpm): ESC eRPM telemetry quantisation and jitter.
    ///
    /// Biases are zero because a flight controller calibrates the IMU at boot and its EKF
    /// tracks the residual; set them to test that robustness explicitly.
    pub fn typical() -> Self {
        let white = |sigma| VectorChannel {
            sigma,
            ..VectorChannel::default()
        };
        SensorModel {
            position: white(0.02),
            velocity: white(0.02),
            gyro: white(0.005),
            accel: white(0.05),
            rotor_speed: RotorChannel {
                sigma: 2.0,
                ..RotorChannel::default()
            },
        }
    }

    fn max_delay(&self) -> usize {
        [
            self.position.delay_steps,
            self.velocity.delay_steps,
            self.gyro.delay_steps,
            self.accel.delay_steps,
            self.rotor_speed.delay_steps,
        ]
        .into_iter()
        .max()
        .unwrap_or(0)
    }
}

/// The sensors of one vehicle: a [`SensorModel`] with its own random stream and history.
#[derive(Debug, Clone)]
pub struct Sensors {
    model: SensorModel,
    rng: ChaCha8Rng,
    history: VecDeque<SensorFrame>,
    failures: SensorFailures,
}

impl Sensors {
    /// Sensors of vehicle `vehicle_index` in a run seeded `seed` (a stream of their own, so
    /// the noise never shifts the turbulence).
    pub fn new(model: SensorModel, seed: u64, vehicle_index: usize) -> Self {
        Sensors {
            model,
            rng: seeded_rng(seed, vehicle_index, RandomUse::Sensors),
            history: VecDeque::with_capacity(model.max_delay() + 1),
            failures: SensorFailures::default(),
        }
    }

    /// The model in force.
    pub fn model(&self) -> &SensorModel {
        &self.model
    }

    /// The sensor failures in force (MAV_CMD_INJECT_FAILURE), to change them while running.
    pub fn failures_mut(&mut self) -> &mut SensorFailures {
        &mut self.failures
    }

    /// The exact frame for `vehicle` as it is now, stamped `time`.
    pub fn truth(time: TimeUs, vehicle: &SimVehicle) -> SensorFrame {
        let s = vehicle.state();
        SensorFrame {
            time,
            position: s.position,
            velocity: s.ground_velocity(),
            attitude: s.attitude,
            gyro: s.body_rate,
            accel: vehicle.specific_force(),
            rotor_speed: s.rotor_speed,
            power: None,
            sampled: SensorTimes::all(time),
        }
    }

    /// Reads every sensor of `vehicle` at `time`. Call once per step: delays count calls.
    /// Before a channel has `delay_steps` of history it reads the oldest sample it has.
    pub fn sample(&mut self, time: TimeUs, vehicle: &SimVehicle) -> SensorFrame {
        let truth = Self::truth(time, vehicle);
        let keep = self.model.max_delay() + 1;
        while self.history.len() >= keep {
            self.history.pop_front();
        }
        self.history.push_back(truth);
        let m = self.model;
        let past = |delay: usize| {
            let n = self.history.len();
            self.history[n - 1 - delay.min(n - 1)]
        };
        let mut frame = truth;
        frame.position = past(m.position.delay_steps).position;
        frame.velocity = past(m.velocity.delay_steps).velocity;
        frame.gyro = past(m.gyro.delay_steps).gyro;
        frame.accel = past(m.accel.delay_steps).accel;
        frame.rotor_speed = past(m.rotor_speed.delay_steps).rotor_speed;

        frame.position = self.corrupt(frame.position, &m.position);
        frame.velocity = self.corrupt(frame.velocity, &m.velocity);
        frame.gyro = self.corrupt(frame.gyro, &m.gyro);
        frame.accel = self.corrupt(frame.accel, &m.accel);
        for w in frame.rotor_speed.iter_mut().take(ROTOR_COUNT) {
            *w += m.rotor_speed.bias;
            if m.rotor_speed.sigma > 0.0 {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *w += m.rotor_speed.sigma * n;
            }
        }
        self.failures.apply(&mut frame);
        frame
    }

    fn corrupt(&mut self, v: Vector3<f64>, c: &VectorChannel) -> Vector3<f64> {
        let mut out = v + Vector3::from(c.bias);
        if c.sigma > 0.0 {
            for x in out.iter_mut() {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                *x += c.sigma * n;
            }
        }
        out
    }
}
