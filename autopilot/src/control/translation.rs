//! Loop 1, translation (chapter eqs. 47–57): position error → desired specific thrust γ.
//!
//! Per world axis: ε = p_r − p, σ = ε̇ + k_p ε + k_i∫ε, ψ₀ = p̈_r − g ẑ + k_p ε̇ + k_i ε and
//! γ = ψ₀ + v̂ + Kσ (NED: γ points up, so its z is negative). The observer runs on χ = −ṗ with
//! the realised specific thrust (from measured rotor speeds and attitude), so v̂ estimates the
//! unmodelled acceleration (wind, drag, mass error) with the sign of Δψ: v̂ ≈ −(p̈ − gẑ − f).

use super::geometry::DOWN;
use super::integrator::{ConditionalIntegrator, IntegratorLimits};
use super::memo::Memo;
use super::poles::{LoopGains, PolePattern};
use super::position_reference::PositionReference;
use super::smdo::{SmdoParams, SmdoVector};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Tuning of the translation loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslationTuning {
    /// Pole pattern of each axis (the chapter's triangle).
    pub pattern: PolePattern,
    /// Pole scale of the horizontal axes, rad/s.
    pub omega_xy: f64,
    /// Pole scale of the vertical axis, rad/s.
    pub omega_z: f64,
    /// Observer of the horizontal axes (ρ in m/s²).
    pub observer_xy: SmdoParams,
    /// Observer of the vertical axis (ρ in m/s²).
    pub observer_z: SmdoParams,
    /// Zone (m) and clamp (m·s) of ∫ε.
    pub integral: IntegratorLimits,
    /// Largest tilt of γ from the vertical, rad.
    pub tilt_max: f64,
    /// Smallest upward component of γ, m/s² (keeps the thrust axis defined and the vehicle upright).
    pub up_min: f64,
    /// Largest |γ|, m/s² (about the rotors' thrust authority per unit mass).
    pub specific_thrust_max: f64,
    /// Floor of the collective specific thrust actually commanded, m/s².
    pub thrust_floor: f64,
}

/// What the translation loop asks of the attitude loop and the allocator.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslationOutput {
    /// Desired specific thrust γ after the limits, world NED, m/s².
    pub gamma: Vector3<f64>,
    /// Per axis: γ was changed by a limit.
    pub limited: [bool; 3],
}

/// State of the translation loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TranslationLoop {
    gains: [LoopGains; 3],
    observer: SmdoVector,
    integral: [ConditionalIntegrator; 3],
    /// tan(tilt_max) of the tilt cone, computed once.
    #[serde(skip)]
    tan_tilt: Memo,
}

impl TranslationLoop {
    /// A loop at rest with the observer started at s = 0 for the measured velocity.
    pub fn new(t: &TranslationTuning, velocity: &Vector3<f64>) -> Self {
        let gxy = t.pattern.gains(t.omega_xy);
        let gz = t.pattern.gains(t.omega_z);
        TranslationLoop {
            gains: [gxy, gxy, gz],
            observer: SmdoVector::init(&-velocity),
            integral: [ConditionalIntegrator::default(); 3],
            tan_tilt: Memo::default(),
        }
    }

    fn params(t: &TranslationTuning) -> [&SmdoParams; 3] {
        [&t.observer_xy, &t.observer_xy, &t.observer_z]
    }

    /// The observer state (s and v̂ per axis).
    pub fn observer(&self) -> &SmdoVector {
        &self.observer
    }

    /// Computes γ for the reference `r` at measured position `p` and ground velocity `v`.
    pub fn command(
        &mut self,
        t: &TranslationTuning,
        r: &PositionReference,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        gravity: f64,
        dt: f64,
    ) -> TranslationOutput {
        self.observer.observe(Self::params(t), &-v, dt);
        let e = r.position - p;
        let ed = r.velocity - v;
        let v_hat = self.observer.v_hat();
        let mut gamma = Vector3::zeros();
        for i in 0..3 {
            let g = &self.gains[i];
            let sigma = ed[i] + g.k_p * e[i] + g.k_i * self.integral[i].value;
            let psi0 = r.acceleration[i] - gravity * DOWN[i] + g.k_p * ed[i] + g.k_i * e[i];
            gamma[i] = psi0 + v_hat[i] + g.k * sigma;
        }
        let tan_tilt = self.tan_tilt.get(t.tilt_max, 0.0, |a, _| a.tan());
        let (gamma, limited) = limit(t, tan_tilt, gamma);
        for i in 0..3 {
            self.integral[i].step(&t.integral, e[i], limited[i], dt);
        }
        TranslationOutput { gamma, limited }
    }

    /// Closes the tick with the realised specific thrust `f_real` (world, from measured rotor
    /// speeds and attitude): χ̇_known = −(g ẑ + f_real).
    pub fn advance(&mut self, f_real: &Vector3<f64>, gravity: f64, dt: f64) {
        self.observer.advance(&-(DOWN * gravity + f_real), dt);
    }
}

/// The limits of γ, in order: upward component in [up_min, specific_thrust_max]; horizontal
/// part within the tilt cone (`tan_tilt` = tan(tilt_max)) and inside the
/// |γ| ≤ specific_thrust_max sphere.
fn limit(t: &TranslationTuning, tan_tilt: f64, gamma: Vector3<f64>) -> (Vector3<f64>, [bool; 3]) {
    let up_raw = -gamma.z;
    let up = up_raw.clamp(t.up_min, t.specific_thrust_max);
    let h = Vector3::new(gamma.x, gamma.y, 0.0);
    let h_max = (tan_tilt * up).min((t.specific_thrust_max.powi(2) - up * up).max(0.0).sqrt());
    let hn = h.norm();
    let (h, h_lim) = if hn > h_max {
        (h * (h_max / hn), true)
    } else {
        (h, false)
    };
    (Vector3::new(h.x, h.y, -up), [h_lim, h_lim, up != up_raw])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tuning() -> TranslationTuning {
        let obs = SmdoParams {
            rho: 6.57,
            beta: 94.4,
            tau: 0.0085,
        };
        TranslationTuning {
            pattern: PolePattern::TriangleLeft,
            omega_xy: 0.814,
            omega_z: 1.092,
            observer_xy: obs,
            observer_z: obs,
            integral: IntegratorLimits {
                zone: 0.41,
                clamp: 0.33,
            },
            tilt_max: 24.5_f64.to_radians(),
            up_min: 0.3 * 9.81,
            specific_thrust_max: 20.0,
            thrust_floor: 0.1 * 9.81,
        }
    }

    #[test]
    fn hover_asks_for_one_g_up_and_limits_hold() {
        let t = tuning();
        let mut l = TranslationLoop::new(&t, &Vector3::zeros());
        let r = PositionReference::default();
        let out = l.command(&t, &r, &Vector3::zeros(), &Vector3::zeros(), 9.81, 1e-3);
        assert!((out.gamma - Vector3::new(0.0, 0.0, -9.81)).norm() < 1e-12);
        // a huge horizontal error is held inside the tilt cone
        let far = PositionReference {
            position: Vector3::new(100.0, 0.0, 0.0),
            ..r
        };
        let out = l.command(&t, &far, &Vector3::zeros(), &Vector3::zeros(), 9.81, 1e-3);
        let tilt = (out.gamma.xy().norm()).atan2(-out.gamma.z);
        assert!(tilt <= t.tilt_max + 1e-12 && out.limited[0]);
    }

    /// With the attitude ideal (f = γ), the loop rejects a constant push of 1 m/s² through v̂.
    #[test]
    fn observer_cancels_a_constant_push() {
        let t = tuning();
        let dt = 1e-3;
        let (mut p, mut v) = (Vector3::zeros(), Vector3::zeros());
        let mut l = TranslationLoop::new(&t, &v);
        let push = Vector3::new(1.0, -0.5, 0.3);
        let r = PositionReference::default();
        for _ in 0..20_000 {
            let out = l.command(&t, &r, &p, &v, 9.81, dt);
            let f = out.gamma;
            l.advance(&f, 9.81, dt);
            let acc = DOWN * 9.81 + f + push;
            v += acc * dt;
            p += v * dt;
        }
        assert!(p.norm() < 1e-3, "p = {p}");
        assert!(
            (l.observer().v_hat() + push).norm() < 1e-3,
            "v̂ = {}",
            l.observer().v_hat()
        );
    }
}
