//! Loop 2, attitude (chapter eqs. 58–69 with the atan2 axis-angle error, plus a yaw channel the
//! chapter lacks) and the inverse dynamics that turn the desired angular acceleration into torque.
//!
//! Body frame, per axis: e = tilt error from the measured thrust axis to the reference direction
//! (its z is replaced by the yaw error), σ = (ω_ref − ω) + k_p e + k_i∫e,
//! ψ₀ = ω̇_ref + k_p(ω_ref − ω) + k_i e, α_d = ψ₀ + v̂ + Kσ. The reference rates come from the
//! jerk-limited references, not zero as in the chapter, because the reference moves. The observer
//! runs on χ = −ω with the angular acceleration the measured rotor speeds explain.

use super::attitude_reference::AttitudeReference;
use super::geometry::{rotation_between, thrust_axis, wrap_pi, yaw_of};
use super::integrator::{ConditionalIntegrator, IntegratorLimits};
use super::model::AirframeModel;
use super::poles::{LoopGains, PolePattern};
use super::shaping::JerkLimitedAxis;
use super::smdo::{SmdoParams, SmdoVector};
use crate::hal::ROTOR_COUNT;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Tuning of the attitude loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeTuning {
    /// Pole pattern (the chapter's Butterworth-3).
    pub pattern: PolePattern,
    /// Pole scale of roll and pitch, rad/s.
    pub omega_tilt: f64,
    /// Pole scale of yaw, rad/s (keep it several times slower: yaw authority is 28× weaker).
    pub omega_yaw: f64,
    /// Observer of roll and pitch (ρ in rad/s²).
    pub observer_tilt: SmdoParams,
    /// Observer of yaw (ρ in rad/s²).
    pub observer_yaw: SmdoParams,
    /// Clamp of the roll/pitch desired angular acceleration (norm), rad/s².
    pub alpha_max: f64,
    /// Zone (rad) and clamp (rad·s) of ∫e.
    pub integral: IntegratorLimits,
}

/// Moment of the rotors' thrust and drag at measured speeds `omega`, body FRD, N·m.
pub fn rotor_torque(model: &AirframeModel, omega: &[f64; ROTOR_COUNT]) -> Vector3<f64> {
    let mut tau = Vector3::zeros();
    for (g, w) in model.rotors().iter().zip(omega) {
        let f = model.thrust_coefficient * w * w;
        tau += g.position.cross(&Vector3::new(0.0, 0.0, -f));
        tau.z -= g.spin * model.drag_torque_coefficient * w * w;
    }
    tau
}

/// Angular momentum of the spinning rotors along body z, N·m·s.
pub fn rotor_momentum(model: &AirframeModel, omega: &[f64; ROTOR_COUNT]) -> Vector3<f64> {
    let h: f64 = model
        .rotors()
        .iter()
        .zip(omega)
        .map(|(g, w)| g.spin * w)
        .sum();
    Vector3::new(0.0, 0.0, model.rotor_inertia * h)
}

/// What the attitude loop produced this tick.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeOutput {
    /// Desired angular acceleration, body, rad/s².
    pub alpha: Vector3<f64>,
    /// Desired torque after inverse dynamics, body, N·m.
    pub torque: Vector3<f64>,
    /// Attitude error (tilt x, y and yaw z), body, rad.
    pub error: Vector3<f64>,
}

/// State of the attitude loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AttitudeLoop {
    gains: [LoopGains; 3],
    inertia_inv: Matrix3<f64>,
    observer: SmdoVector,
    integral: [ConditionalIntegrator; 3],
}

impl AttitudeLoop {
    /// A loop at rest with the observer started at s = 0 for the measured rate `gyro`.
    pub fn new(t: &AttitudeTuning, model: &AirframeModel, gyro: &Vector3<f64>) -> Self {
        let gt = t.pattern.gains(t.omega_tilt);
        let gy = t.pattern.gains(t.omega_yaw);
        AttitudeLoop {
            gains: [gt, gt, gy],
            inertia_inv: model
                .inertia
                .try_inverse()
                .unwrap_or_else(Matrix3::identity),
            observer: SmdoVector::init(&-gyro),
            integral: [ConditionalIntegrator::default(); 3],
        }
    }

    fn params(t: &AttitudeTuning) -> [&SmdoParams; 3] {
        [&t.observer_tilt, &t.observer_tilt, &t.observer_yaw]
    }

    /// The observer state (s and v̂ per body axis).
    pub fn observer(&self) -> &SmdoVector {
        &self.observer
    }

    /// Desired angular acceleration and torque to follow the tilt reference `r` and the yaw
    /// reference `yaw`, at measured attitude `q`, rate `gyro` and rotor speeds `omega`.
    #[allow(clippy::too_many_arguments)]
    pub fn command(
        &mut self,
        t: &AttitudeTuning,
        model: &AirframeModel,
        r: &AttitudeReference,
        yaw: &JerkLimitedAxis,
        q: &UnitQuaternion<f64>,
        gyro: &Vector3<f64>,
        omega: &[f64; ROTOR_COUNT],
        dt: f64,
    ) -> AttitudeOutput {
        self.observer.observe(Self::params(t), &-gyro, dt);
        let rt = q.inverse();
        let mut e = rt * rotation_between(&thrust_axis(q), &r.direction);
        e.z = wrap_pi(yaw.pos - yaw_of(q));
        let mut w_ref = rt * r.rate;
        w_ref.z = yaw.vel;
        let mut a_ref = rt * r.accel;
        a_ref.z = yaw.acc;
        let ed = w_ref - gyro;
        let v_hat = self.observer.v_hat();
        let mut alpha = Vector3::zeros();
        for i in 0..3 {
            let g = &self.gains[i];
            let sigma = ed[i] + g.k_p * e[i] + g.k_i * self.integral[i].value;
            let psi0 = a_ref[i] + g.k_p * ed[i] + g.k_i * e[i];
            alpha[i] = psi0 + v_hat[i] + g.k * sigma;
        }
        let axy = alpha.xy().norm();
        let clamped = axy > t.alpha_max;
        if clamped {
            let s = t.alpha_max / axy;
            alpha.x *= s;
            alpha.y *= s;
        }
        for i in 0..3 {
            self.integral[i].step(&t.integral, e[i], clamped && i < 2, dt);
        }
        let h = model.inertia * gyro + rotor_momentum(model, omega);
        let torque = model.inertia * alpha + gyro.cross(&h);
        AttitudeOutput {
            alpha,
            torque,
            error: e,
        }
    }

    /// Closes the tick with the angular acceleration the measured rotor speeds explain:
    /// α_real = I⁻¹(τ(Ω) − ω × (Iω + h_rot)), χ̇_known = −α_real.
    pub fn advance(
        &mut self,
        model: &AirframeModel,
        gyro: &Vector3<f64>,
        omega: &[f64; ROTOR_COUNT],
        dt: f64,
    ) {
        let h = model.inertia * gyro + rotor_momentum(model, omega);
        let alpha_real = self.inertia_inv * (rotor_torque(model, omega) - gyro.cross(&h));
        self.observer.advance(&-alpha_real, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_rotor_speeds_give_no_torque_and_no_momentum() {
        let m = AirframeModel::x4();
        let w = [m.hover_speed(); 4];
        assert!(rotor_torque(&m, &w).norm() < 1e-12);
        assert!(rotor_momentum(&m, &w).norm() < 1e-15);
        // rotors 1 and 2 (CCW from above, spin −1) yaw the airframe to the right (+z FRD)
        let mut w2 = w;
        w2[0] += 50.0;
        w2[1] += 50.0;
        let tau = rotor_torque(&m, &w2);
        assert!(tau.z > 0.0, "{tau}");
        // more thrust on front-right (rotor 1) alone rolls left (−x) and pitches up (+y)
        let mut w3 = w;
        w3[0] += 50.0;
        let tau = rotor_torque(&m, &w3);
        assert!(tau.x < 0.0 && tau.y > 0.0, "{tau}");
    }
}
