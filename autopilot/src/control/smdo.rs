//! The reusable sliding-mode disturbance observer (SMDO) channel shared by all three loops.
//!
//! The chapter's block, for a sliding variable with dynamics σ̇ = ψ₀ + Δψ − u (ψ₀ known,
//! Δψ unknown but bounded), is: auxiliary s = σ + z, ż = u₁ − v, v = ρ·sign(s), v̂ its
//! first-order low-pass, and the control u = ψ₀ + u₁ with u₁ = v̂ + Kσ. In sliding mode the
//! equivalent value of v is Δψ, so v̂ estimates the disturbance and cancels it.
//!
//! This implementation keeps the same ṡ = Δψ − v but re-bases z on the *measured* part χ of σ:
//! s = χ + z with ż = −χ̇_known − v, where χ̇_known is computed from the control actually
//! realised (measured rotor speeds, the torque actually commanded after clipping). Because z
//! absorbs every known term, s no longer jumps when the command jumps, and neither the inner
//! loops' lag nor saturation enters Δψ: that is back-calculation anti-windup for free.
//! The switching term is the boundary-layer form v = ρ·sat(β s / ρ) (a linear observer of
//! bandwidth β inside the layer); `β = ∞` gives the bare ρ·sign(s), with sign(0) = 0.

use super::memo::{Memo, low_pass_gain};
use serde::{Deserialize, Serialize};

/// Sign with sign(0) = 0 (Rust's `f64::signum(0.0)` is +1, which would kick v̂ at start-up).
pub fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Parameters of one observer channel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmdoParams {
    /// Switching gain ρ, in the units of σ̇ (m/s² translation, rad/s² attitude and rotor). It
    /// bounds |v̂|, so it must exceed the largest disturbance the loop is meant to cancel.
    pub rho: f64,
    /// Boundary-layer slope β, s⁻¹: v = ρ·sat(βs/ρ). Infinite means the bare sign() switch.
    pub beta: f64,
    /// Time constant τ of the low-pass that turns the switching v into the estimate v̂, s.
    pub tau: f64,
}

/// State of one scalar SMDO channel.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmdoChannel {
    z: f64,
    v: f64,
    v_hat: f64,
    s: f64,
    /// The low-pass gain for the last (dt, τ): one `exp` per controller instead of per tick.
    #[serde(skip)]
    gain: Memo,
}

impl SmdoChannel {
    /// Starts the channel at s = 0 for the measured part `chi` (z₀ = −χ₀), so no initial kick.
    pub fn init(chi: f64) -> Self {
        SmdoChannel {
            z: -chi,
            v: 0.0,
            v_hat: 0.0,
            s: 0.0,
            gain: Memo::default(),
        }
    }

    /// The disturbance estimate v̂ (≈ Δψ, in the units of σ̇), used in u₁ = v̂ + Kσ.
    pub fn v_hat(&self) -> f64 {
        self.v_hat
    }

    /// The auxiliary sliding variable s at the last update (for figures and diagnostics).
    pub fn s(&self) -> f64 {
        self.s
    }

    /// The raw switching output v at the last update.
    pub fn v(&self) -> f64 {
        self.v
    }

    /// Observes the measured part `chi` of σ at the start of a tick: s = χ + z,
    /// v = ρ·sat(βs/ρ), and v̂ ← low-pass(v). The control law of this tick then uses v̂.
    pub fn observe(&mut self, p: &SmdoParams, chi: f64, dt: f64) {
        self.s = chi + self.z;
        self.v = switching(p, self.s);
        let a = self.gain.get(dt, p.tau, low_pass_gain);
        self.v_hat += a * (self.v - self.v_hat);
    }

    /// Closes the tick: z ← z + dt·(−χ̇_known − v), where `chi_dot_known` is the rate of χ that the
    /// control actually realised over the coming step and the model explain (back-calculation).
    pub fn advance(&mut self, chi_dot_known: f64, dt: f64) {
        self.z += dt * (-chi_dot_known - self.v);
    }
}

/// The switching term v(s): ρ·sat(βs/ρ), or ρ·sign(s) when β is infinite.
pub fn switching(p: &SmdoParams, s: f64) -> f64 {
    if p.beta.is_infinite() || p.rho <= 0.0 {
        p.rho * sign0(s)
    } else {
        (p.beta * s).clamp(-p.rho, p.rho)
    }
}

/// Three independent channels, one per axis of a vector loop (translation, attitude).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmdoVector {
    /// Channels for x, y, z.
    pub axes: [SmdoChannel; 3],
}

impl SmdoVector {
    /// Starts all three channels at s = 0.
    pub fn init(chi: &nalgebra::Vector3<f64>) -> Self {
        SmdoVector {
            axes: [
                SmdoChannel::init(chi.x),
                SmdoChannel::init(chi.y),
                SmdoChannel::init(chi.z),
            ],
        }
    }

    /// v̂ of each axis.
    pub fn v_hat(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::from_fn(|i, _| self.axes[i].v_hat())
    }

    /// s of each axis.
    pub fn s(&self) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::from_fn(|i, _| self.axes[i].s())
    }

    /// [`SmdoChannel::observe`] on each axis with its own parameters.
    pub fn observe(&mut self, params: [&SmdoParams; 3], chi: &nalgebra::Vector3<f64>, dt: f64) {
        for i in 0..3 {
            self.axes[i].observe(params[i], chi[i], dt);
        }
    }

    /// [`SmdoChannel::advance`] on each axis.
    pub fn advance(&mut self, chi_dot_known: &nalgebra::Vector3<f64>, dt: f64) {
        for i in 0..3 {
            self.axes[i].advance(chi_dot_known[i], dt);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_of_zero_is_zero() {
        assert_eq!(sign0(0.0), 0.0);
        assert_eq!(sign0(-0.0), 0.0);
        assert_eq!(sign0(2.0), 1.0);
        let p = SmdoParams {
            rho: 3.0,
            beta: f64::INFINITY,
            tau: 0.01,
        };
        assert_eq!(switching(&p, 0.0), 0.0);
        assert_eq!(switching(&p, -1e-9), -3.0);
    }

    /// A constant disturbance on an integrator plant χ̇ = known + d is recovered by v̂, whatever
    /// the known input does (it is back-calculated, so it never enters the estimate).
    #[test]
    fn estimates_a_constant_disturbance_of_an_integrator() {
        let p = SmdoParams {
            rho: 5.0,
            beta: 100.0,
            tau: 0.005,
        };
        let dt = 1e-3;
        let d = 1.7;
        let mut chi = 0.3;
        let mut ch = SmdoChannel::init(chi);
        for k in 0..2000 {
            let known = (k as f64 * 0.01).sin() * 4.0;
            ch.observe(&p, chi, dt);
            ch.advance(known, dt);
            chi += dt * (known + d);
        }
        // ṡ = Δψ − v with Δψ = d: v̂ → d
        assert!((ch.v_hat() - d).abs() < 1e-3, "v̂ = {}", ch.v_hat());
    }

    #[test]
    fn estimate_is_bounded_by_rho() {
        let p = SmdoParams {
            rho: 1.0,
            beta: 50.0,
            tau: 0.01,
        };
        let mut chi = 0.0;
        let mut ch = SmdoChannel::init(chi);
        for _ in 0..5000 {
            ch.observe(&p, chi, 1e-3);
            ch.advance(0.0, 1e-3);
            chi += 1e-3 * 10.0;
            assert!(ch.v_hat().abs() <= 1.0 + 1e-12);
        }
    }
}
