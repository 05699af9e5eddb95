//! The jerk-limited thrust-direction reference with rate feed-forward.
//!
//! The translation loop asks for a thrust direction γ̂ that can jump (gusts, steps); the rotors
//! can change the airframe's angular acceleration only at about 200 rad/s³. The attitude loop
//! therefore tracks a reference direction n_r on the unit sphere that moves towards γ̂ with
//! rate, acceleration and jerk limits, plus a rate feed-forward from the smooth part of γ so
//! that a smooth path is followed without lag. This is what stopped the prototype tumbling.

use super::geometry::{clamp_norm, perpendicular, rotate_by, rotation_between};
use super::shaping::sqrt_controller_vec;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Tuning of the thrust-direction reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeReferenceTuning {
    /// Gain of the angle stage (angle error → rate), s⁻¹.
    pub k_r: f64,
    /// Gain of the rate stage (rate error → angular acceleration), s⁻¹.
    pub k_w: f64,
    /// Rate limit W, rad/s.
    pub rate_max: f64,
    /// Angular-acceleration limit A, rad/s².
    pub accel_max: f64,
    /// Angular-jerk limit J, rad/s³ (the rotors' slew allows about 200).
    pub jerk_max: f64,
    /// Feed the rate of the feed-forward thrust direction forward (without it the prototype
    /// lagged 9 cm RMS behind the smooth sinusoid with no wind).
    pub rate_feed_forward: bool,
    /// Share (0–1) of the translation observer's rate dv̂/dt counted in the feed-forward part
    /// of γ. The observer cancels a gust through v̂ within milliseconds, but without this the
    /// thrust direction follows that part of γ only through the reference's k_r lag; a
    /// velocity-offset gust w then leaves an error of about that lag × w.
    #[serde(default)]
    pub disturbance_feed_forward: f64,
    /// Time constant of the low-pass on dv̂/dt (v̂ carries the velocity noise times β), s.
    #[serde(default)]
    pub disturbance_feed_forward_tau: f64,
}

/// State of the reference: direction n_r, its angular velocity w_r and acceleration a_r, all in
/// the world frame, w_r and a_r kept perpendicular to n_r.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeReference {
    /// Reference thrust direction (unit, world NED, pointing "up" through the rotor discs).
    pub direction: Vector3<f64>,
    /// Angular velocity of the reference, world frame, rad/s.
    pub rate: Vector3<f64>,
    /// Angular acceleration of the reference, world frame, rad/s².
    pub accel: Vector3<f64>,
}

impl AttitudeReference {
    /// A reference at rest along `direction` (normally the measured thrust axis).
    pub fn at(direction: Vector3<f64>) -> Self {
        AttitudeReference {
            direction: direction.normalize(),
            rate: Vector3::zeros(),
            accel: Vector3::zeros(),
        }
    }

    /// Moves the reference by `dt` towards the desired direction `target` (unit), with the
    /// feed-forward angular velocity `rate_ff` (world, ⟂ target).
    pub fn step(
        &mut self,
        t: &AttitudeReferenceTuning,
        target: &Vector3<f64>,
        rate_ff: &Vector3<f64>,
        dt: f64,
    ) {
        let n = self.direction;
        let e = rotation_between(&n, target);
        let ff = if t.rate_feed_forward {
            perpendicular(rate_ff, &n)
        } else {
            Vector3::zeros()
        };
        let w_cmd = clamp_norm(
            &(ff + sqrt_controller_vec(&e, t.k_r, t.accel_max / 2.0)),
            t.rate_max,
        );
        let w_cmd = perpendicular(&w_cmd, &n);
        let a_cmd = clamp_norm(
            &sqrt_controller_vec(&(w_cmd - self.rate), t.k_w, t.jerk_max / 2.0),
            t.accel_max,
        );
        let da = clamp_norm(&(a_cmd - self.accel), t.jerk_max * dt);
        let a0 = self.accel;
        self.accel += da;
        let w0 = self.rate;
        self.rate += 0.5 * (a0 + self.accel) * dt;
        let n_new = rotate_by(&n, &(0.5 * (w0 + self.rate) * dt)).normalize();
        self.direction = n_new;
        self.rate = perpendicular(&self.rate, &n_new);
        self.accel = perpendicular(&self.accel, &n_new);
    }
}

/// Angular velocity of the thrust direction implied by the feed-forward specific thrust:
/// w_ff = γ̂ × dγ̂/dt with dγ̂/dt = (I − γ̂γ̂ᵀ)·γ̇_ff/|γ|.
pub fn rate_feed_forward(gamma: &Vector3<f64>, gamma_ff_dot: &Vector3<f64>) -> Vector3<f64> {
    let g = gamma.norm();
    if g < 1e-6 {
        return Vector3::zeros();
    }
    let gh = gamma / g;
    let dgh = perpendicular(gamma_ff_dot, &gh) / g;
    gh.cross(&dgh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tuning() -> AttitudeReferenceTuning {
        AttitudeReferenceTuning {
            k_r: 7.12,
            k_w: 13.7,
            rate_max: 3.62,
            accel_max: 8.48,
            jerk_max: 354.0,
            rate_feed_forward: true,
            disturbance_feed_forward: 0.0,
            disturbance_feed_forward_tau: 0.0,
        }
    }

    #[test]
    fn converges_to_a_tilted_target_within_limits() {
        let t = tuning();
        let up = Vector3::new(0.0, 0.0, -1.0);
        let target = Vector3::new(0.4, 0.0, -1.0).normalize();
        let mut r = AttitudeReference::at(up);
        let dt = 1e-3;
        for _ in 0..3000 {
            r.step(&t, &target, &Vector3::zeros(), dt);
            assert!(r.rate.norm() <= t.rate_max + 1e-6);
            assert!(r.accel.norm() <= t.accel_max + 1e-6);
        }
        assert!(rotation_between(&r.direction, &target).norm() < 1e-4);
    }

    #[test]
    fn follows_a_rotating_target_with_its_feed_forward() {
        let t = tuning();
        let dt = 1e-3;
        let omega = 0.5;
        let tilt = 0.3_f64;
        let dir = |tt: f64| {
            Vector3::new(
                tilt.sin() * (omega * tt).cos(),
                tilt.sin() * (omega * tt).sin(),
                -tilt.cos(),
            )
        };
        let mut r = AttitudeReference::at(dir(0.0));
        let mut worst = 0.0_f64;
        for k in 0..4000 {
            let tt = k as f64 * dt;
            let n = dir(tt);
            let ndot = (dir(tt + 1e-6) - dir(tt - 1e-6)) / 2e-6;
            let ff = n.cross(&ndot);
            r.step(&t, &dir(tt + dt), &ff, dt);
            if tt > 1.0 {
                worst = worst.max(rotation_between(&r.direction, &dir(tt + dt)).norm());
            }
        }
        assert!(worst < 2e-3, "lag {worst} rad");
    }
}
