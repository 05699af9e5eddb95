//! The body-rate reference: commanded body rates shaped within the airframe's angular
//! acceleration and jerk limits, and the attitude they integrate to.
//!
//! A rate step asked of the attitude loop directly would be an infinite angular
//! acceleration, which the rotors' slew cannot give (see [`super::shaping`]); each axis
//! therefore ramps to its commanded rate as the attitude reference's rate stage does.
//! Integrating the shaped rates into an attitude and tracking that (with the rates fed
//! forward) keeps a held rate from drifting with the loop's error, and a leash to the
//! measured attitude keeps a saturated vehicle from winding the reference up.

use super::attitude_reference::{AttitudeReference, AttitudeReferenceTuning};
use super::geometry::{thrust_axis, yaw_of};
use super::shaping::{JerkLimitedAxis, JerkLimits};
use nalgebra::{UnitQuaternion, Vector3};

/// The integrated reference runs at most this far from the measured attitude, rad.
const LEASH: f64 = 0.2;

/// State of the body-rate reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateReference {
    /// The attitude the shaped rates integrate to (FRD in NED).
    attitude: UnitQuaternion<f64>,
    /// Per body axis: `vel` the shaped rate, `acc` its angular acceleration.
    axes: [JerkLimitedAxis; 3],
}

impl RateReference {
    /// A reference at the measured attitude `q`, turning at the measured rates `gyro`.
    pub fn at(q: &UnitQuaternion<f64>, gyro: &Vector3<f64>) -> Self {
        let mut axes = [JerkLimitedAxis::default(); 3];
        for (a, w) in axes.iter_mut().zip(gyro.iter()) {
            a.vel = *w;
        }
        RateReference { attitude: *q, axes }
    }

    /// Moves the reference by `dt` towards body rates `cmd` (rad/s), roll and pitch within
    /// the attitude reference's limits `tilt`, yaw within the yaw reference's `yaw`; `q` is
    /// the measured attitude the leash holds the reference to.
    pub fn step(
        &mut self,
        tilt: &AttitudeReferenceTuning,
        yaw: &JerkLimits,
        cmd: &Vector3<f64>,
        q: &UnitQuaternion<f64>,
        dt: f64,
    ) {
        let tilt_limits = JerkLimits {
            k: 0.0,
            k_v: tilt.k_w,
            speed: tilt.rate_max,
            accel: tilt.accel_max,
            jerk: tilt.jerk_max,
        };
        let w0 = self.rates();
        for (i, axis) in self.axes.iter_mut().enumerate() {
            let l = if i < 2 { &tilt_limits } else { yaw };
            // the rate is the axis's velocity: no position error, the command fed forward
            axis.step(l, 0.0, cmd[i].clamp(-l.speed, l.speed), dt);
        }
        let turn = 0.5 * (w0 + self.rates()) * dt;
        self.attitude *= UnitQuaternion::from_scaled_axis(turn);
        let off = q.angle_to(&self.attitude);
        if off > LEASH {
            self.attitude = q.slerp(&self.attitude, LEASH / off);
        }
    }

    /// The attitude the shaped rates integrate to.
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }

    /// The shaped body rates, rad/s.
    pub fn rates(&self) -> Vector3<f64> {
        Vector3::new(self.axes[0].vel, self.axes[1].vel, self.axes[2].vel)
    }

    /// The reference as the attitude loop takes it: the thrust direction with its world
    /// rate and angular acceleration (the roll and pitch parts, which are ⟂ the thrust
    /// axis), and the heading with the yaw rate and its acceleration.
    pub fn as_references(&self) -> (AttitudeReference, JerkLimitedAxis) {
        let q = self.attitude;
        let [r, p, y] = self.axes;
        let tilt = AttitudeReference {
            direction: thrust_axis(&q),
            rate: q * Vector3::new(r.vel, p.vel, 0.0),
            accel: q * Vector3::new(r.acc, p.acc, 0.0),
        };
        let heading = JerkLimitedAxis {
            pos: yaw_of(&q),
            vel: y.vel,
            acc: y.acc,
            jerk: y.jerk,
        };
        (tilt, heading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default tuning's limits: roll and pitch, then yaw.
    fn limits() -> (AttitudeReferenceTuning, JerkLimits) {
        let t = crate::control::Tuning::default();
        (t.attitude_reference, t.yaw_reference)
    }

    /// Steps `r` towards `cmd` for `n` ticks of 1 ms with the measured attitude keeping up
    /// (an ideal attitude loop), checking each tick's rate change against the limits.
    fn run(r: &mut RateReference, cmd: Vector3<f64>, n: usize) {
        let (t, y) = limits();
        let dt = 1e-3;
        let mut prev = r.rates();
        for _ in 0..n {
            let q = r.attitude;
            r.step(&t, &y, &cmd, &q, dt);
            let w = r.rates();
            assert!((w.x - prev.x).abs() <= t.accel_max * dt + 1e-12);
            assert!((w.z - prev.z).abs() <= y.accel * dt + 1e-12);
            prev = w;
        }
    }

    #[test]
    fn a_rate_step_ramps_within_the_limits_and_integrates_to_its_angle() {
        let mut r = RateReference::at(&UnitQuaternion::identity(), &Vector3::zeros());
        let cmd = Vector3::new(0.5, 0.0, 0.3);
        run(&mut r, cmd, 5000);
        assert!((r.rates() - cmd).norm() < 1e-4, "{}", r.rates());
        // a roll rate alone: 2 s at the rate less what the ramp up lost, about 0.97 rad
        let mut r = RateReference::at(&UnitQuaternion::identity(), &Vector3::zeros());
        run(&mut r, Vector3::new(0.5, 0.0, 0.0), 2000);
        let (roll, pitch, yaw) = r.attitude.euler_angles();
        assert!(roll > 0.9 && roll < 1.0, "roll {roll}");
        assert!(pitch.abs() < 1e-12 && yaw.abs() < 1e-12);
    }

    #[test]
    fn a_vehicle_that_cannot_follow_holds_the_reference_on_its_leash() {
        let (t, y) = limits();
        let held = UnitQuaternion::identity();
        let mut r = RateReference::at(&held, &Vector3::zeros());
        for _ in 0..3000 {
            r.step(&t, &y, &Vector3::new(2.0, 0.0, 0.0), &held, 1e-3);
        }
        assert!(held.angle_to(&r.attitude) <= LEASH + 1e-9);
    }
}
