//! Command shaping primitives: ArduPilot's square-root controller and a jerk-limited axis.
//!
//! The rotors' slew rate is the binding limit of this airframe (about +1,300 / −890 rad/s² of rotor
//! acceleration, so about 200 rad/s³ of angular jerk), so every reference a loop tracks is made
//! rate-, acceleration- and jerk-limited before it reaches the loop.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// ArduPilot's square-root controller: `k·e` for |e| ≤ L/k², `sign(e)·√(2L(|e| − L/(2k²)))`
/// beyond. It is the fastest approach to e = 0 whose output changes at most at rate L, so a
/// reference built from it decelerates in time instead of overshooting.
pub fn sqrt_controller(e: f64, k: f64, limit: f64) -> f64 {
    if limit <= 0.0 || !limit.is_finite() {
        return k * e;
    }
    if k <= 0.0 {
        return super::smdo::sign0(e) * (2.0 * limit * e.abs()).sqrt();
    }
    let linear = limit / (k * k);
    if e.abs() <= linear {
        k * e
    } else {
        super::smdo::sign0(e) * (2.0 * limit * (e.abs() - linear / 2.0)).sqrt()
    }
}

/// [`sqrt_controller`] applied to the norm of a vector, keeping its direction.
pub fn sqrt_controller_vec(e: &Vector3<f64>, k: f64, limit: f64) -> Vector3<f64> {
    let n = e.norm();
    if n <= 0.0 {
        return Vector3::zeros();
    }
    e * (sqrt_controller(n, k, limit) / n)
}

/// Limits of a jerk-limited axis and the gains of its two square-root stages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JerkLimits {
    /// Gain of the position stage (position error → velocity), s⁻¹.
    pub k: f64,
    /// Gain of the velocity stage (velocity error → acceleration), s⁻¹.
    pub k_v: f64,
    /// Speed limit, units/s.
    pub speed: f64,
    /// Acceleration limit, units/s².
    pub accel: f64,
    /// Jerk limit, units/s³.
    pub jerk: f64,
}

/// One axis of a third-order reference: position, velocity and acceleration, driven towards a
/// target through two square-root stages with speed, acceleration and jerk limits (the stages of
/// [`crate::control::attitude_reference`], per axis).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JerkLimitedAxis {
    /// Position of the reference.
    pub pos: f64,
    /// Velocity of the reference.
    pub vel: f64,
    /// Acceleration of the reference.
    pub acc: f64,
    /// Jerk applied at the last step.
    pub jerk: f64,
}

impl JerkLimitedAxis {
    /// An axis at rest at `pos`.
    pub fn at(pos: f64) -> Self {
        JerkLimitedAxis {
            pos,
            ..Default::default()
        }
    }

    /// Moves the reference by `dt` towards `error` away from its position (target − pos, given
    /// by the caller so that angles can be wrapped), with a velocity feed-forward `vel_ff` that
    /// the limits do not apply to.
    pub fn step(&mut self, l: &JerkLimits, error: f64, vel_ff: f64, dt: f64) {
        let v_cmd = vel_ff + sqrt_controller(error, l.k, l.accel / 2.0).clamp(-l.speed, l.speed);
        let a_cmd = sqrt_controller(v_cmd - self.vel, l.k_v, l.jerk / 2.0).clamp(-l.accel, l.accel);
        let da = (a_cmd - self.acc).clamp(-l.jerk * dt, l.jerk * dt);
        self.jerk = da / dt;
        let a0 = self.acc;
        self.acc += da;
        let v0 = self.vel;
        self.vel += 0.5 * (a0 + self.acc) * dt;
        self.pos += 0.5 * (v0 + self.vel) * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_controller_is_linear_near_zero_and_continuous() {
        assert_eq!(sqrt_controller(0.0, 3.0, 1.0), 0.0);
        assert!((sqrt_controller(0.01, 3.0, 1.0) - 0.03).abs() < 1e-12);
        let edge = 1.0 / 9.0;
        let a = sqrt_controller(edge - 1e-9, 3.0, 1.0);
        let b = sqrt_controller(edge + 1e-9, 3.0, 1.0);
        assert!((a - b).abs() < 1e-6);
        assert!(sqrt_controller(-5.0, 3.0, 1.0) < 0.0);
    }

    #[test]
    fn jerk_limited_axis_reaches_a_step_within_its_limits() {
        let l = JerkLimits {
            k: 3.0,
            k_v: 5.0,
            speed: 0.5,
            accel: 0.9,
            jerk: 15.0,
        };
        let mut a = JerkLimitedAxis::at(0.0);
        let dt = 1e-3;
        let mut peak = 0.0_f64;
        for _ in 0..6000 {
            a.step(&l, 1.0 - a.pos, 0.0, dt);
            assert!(a.vel.abs() <= l.speed + 1e-9 && a.acc.abs() <= l.accel + 1e-9);
            assert!(a.jerk.abs() <= l.jerk + 1e-9);
            peak = peak.max(a.pos);
        }
        assert!((a.pos - 1.0).abs() < 1e-4, "pos {}", a.pos);
        assert!(peak < 1.02, "overshoot {peak}");
    }
}
