//! Loop 3, rotor speed (chapter eqs. 70–79): desired rotor speeds → motor torques.
//!
//! Per rotor: ε = Ω_d − Ω, σ = k_p ε + k_i∫ε, ψ₀ = k_i ε, u = Ω̇_cmd = (ψ₀ + v̂ + Kσ)/k_p + f·Ω̇_d
//! where Ω̇_d is fed forward (share f) only in the collective, roll and pitch modes: in the yaw
//! mode, with the motor reaction, it closes an algebraic yaw loop (a torque limit cycle at Nyquist
//! in hover). The observer runs on χ = −Ω with the acceleration the commanded torque explains, so
//! v̂ is the lost rotor acceleration; from it the loop learns each rotor's effectiveness η (a
//! torque loss shows as η < 1) by a least-squares fit of v̂ against the commanded torque passed
//! through the observer's own two lags, so that a torque that swings (gusts, catch-up) does not
//! bias η. Slew-priority desaturation: the rotors' acceleration is the binding limit, so the
//! differential between the four rotors (attitude) is kept before their common part.

use super::desaturation::fit_common_mode;
use super::integrator::ConditionalIntegrator;
use super::memo::{Memo, low_pass_gain};
use super::model::AirframeModel;
use super::poles::{LoopGains, PolePattern};
use super::smdo::{SmdoChannel, SmdoParams};
use crate::hal::ROTOR_COUNT;
use serde::{Deserialize, Serialize};

/// Tuning of the rotor-speed loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorTuning {
    /// Pole pattern (second order: double real pole).
    pub pattern: PolePattern,
    /// Pole scale, rad/s.
    pub omega: f64,
    /// Observer (ρ in rad/s²).
    pub observer: SmdoParams,
    /// Clamp of ∫ε, rad.
    pub integral_clamp: f64,
    /// Keep the rotors' acceleration differential before their common part.
    pub slew_priority: bool,
    /// Learn the rotor effectiveness η from the observer.
    pub learn_effectiveness: bool,
    /// Forgetting time constant of η's least-squares fit, s.
    pub effectiveness_time_constant: f64,
    /// Bounds of η.
    pub effectiveness_min: f64,
    /// Bounds of η.
    pub effectiveness_max: f64,
    /// η is updated only while the (lagged) commanded torque exceeds this, N·m.
    pub effectiveness_torque_min: f64,
    /// Lower a weak rotor's allocator speed bound to where η·τ_max balances its drag.
    pub effectiveness_speed_bound: bool,
    /// Share (0–1) of the desired speeds' rate Ω̇_d fed forward, in the collective, roll and
    /// pitch modes only: their spins cancel, so the rotors' acceleration adds no reaction yaw
    /// torque. The yaw mode stays without it (it would close an algebraic yaw loop through the
    /// motor reaction). 0 is the prototype's loop.
    #[serde(default)]
    pub speed_feed_forward: f64,
    /// Time constant of the low-pass on Ω̇_d (finite difference of the allocator's output), s.
    #[serde(default)]
    pub speed_feed_forward_tau: f64,
}

/// State of the four rotor loops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotorLoop {
    gains: LoopGains,
    observer: [SmdoChannel; ROTOR_COUNT],
    integral: [ConditionalIntegrator; ROTOR_COUNT],
    eta: [f64; ROTOR_COUNT],
    /// Commanded torque through the observer's boundary-layer lag, then its v̂ low-pass: the
    /// torque whose loss v̂ shows right now.
    lagged_torque: [[f64; 2]; ROTOR_COUNT],
    /// Running Σ τ·j_z·v̂ and Σ τ² of η's fit (exponentially forgotten).
    fit: [[f64; 2]; ROTOR_COUNT],
    last_torque: [f64; ROTOR_COUNT],
    slew_limited: bool,
    /// Desired speeds of the last tick (None before the first), for Ω̇_d.
    last_omega_d: Option<[f64; ROTOR_COUNT]>,
    /// Low-passed Ω̇_d with its yaw mode removed, rad/s².
    omega_d_rate: [f64; ROTOR_COUNT],
    /// Rotor spins (±1), whose pattern is the yaw mode.
    spin: [f64; ROTOR_COUNT],
    /// The feed-forward low-pass gain for the last dt and tuning.
    #[serde(skip)]
    feed_forward_gain: Memo,
    /// The fit's two low-pass gains (v̂'s lag, the forgetting) for the last dt and tuning.
    #[serde(skip)]
    fit_gains: [Memo; 2],
}

impl RotorLoop {
    /// Loops at rest, observers started at s = 0 for the measured speeds `omega`.
    pub fn new(t: &RotorTuning, omega: &[f64; ROTOR_COUNT]) -> Self {
        RotorLoop {
            gains: t.pattern.gains(t.omega),
            observer: std::array::from_fn(|i| SmdoChannel::init(-omega[i])),
            integral: [ConditionalIntegrator::default(); ROTOR_COUNT],
            eta: [1.0; ROTOR_COUNT],
            lagged_torque: [[0.0; 2]; ROTOR_COUNT],
            fit: [[0.0; 2]; ROTOR_COUNT],
            last_torque: [0.0; ROTOR_COUNT],
            slew_limited: false,
            last_omega_d: None,
            omega_d_rate: [0.0; ROTOR_COUNT],
            spin: crate::hal::px4_quad_x(1.0, 0.0).map(|r| r.spin),
            feed_forward_gain: Memo::default(),
            fit_gains: [Memo::default(); 2],
        }
    }

    /// Updates the feed-forward rate: Ω̇_d by finite difference, its yaw mode (the spin
    /// pattern) removed, then low-passed.
    fn update_feed_forward(&mut self, t: &RotorTuning, omega_d: &[f64; ROTOR_COUNT], dt: f64) {
        let raw: [f64; ROTOR_COUNT] = match self.last_omega_d {
            Some(last) => std::array::from_fn(|i| (omega_d[i] - last[i]) / dt),
            None => [0.0; ROTOR_COUNT],
        };
        self.last_omega_d = Some(*omega_d);
        let yaw = (0..ROTOR_COUNT).map(|i| raw[i] * self.spin[i]).sum::<f64>() / ROTOR_COUNT as f64;
        let c = self
            .feed_forward_gain
            .get(dt, t.speed_feed_forward_tau, low_pass_gain);
        for ((rate, raw), spin) in self.omega_d_rate.iter_mut().zip(raw).zip(self.spin) {
            *rate += c * (raw - yaw * spin - *rate);
        }
    }

    /// Learned effectiveness η of each rotor (1 healthy, 0.5 after a 50 % torque loss).
    pub fn effectiveness(&self) -> [f64; ROTOR_COUNT] {
        self.eta
    }

    /// Observer s of each rotor.
    pub fn s(&self) -> [f64; ROTOR_COUNT] {
        std::array::from_fn(|i| self.observer[i].s())
    }

    /// Observer v̂ of each rotor (lost rotor acceleration, rad/s²).
    pub fn v_hat(&self) -> [f64; ROTOR_COUNT] {
        std::array::from_fn(|i| self.observer[i].v_hat())
    }

    /// Whether slew priority changed the command at the last tick.
    pub fn slew_limited(&self) -> bool {
        self.slew_limited
    }

    /// Upper speed bound per rotor for the allocator: where η·τ_max balances drag and friction.
    pub fn speed_bounds(&self, t: &RotorTuning, model: &AirframeModel) -> [f64; ROTOR_COUNT] {
        std::array::from_fn(|i| {
            if t.effectiveness_speed_bound {
                model.steady_speed(self.eta[i].min(1.0) * model.torque_max)
            } else {
                f64::INFINITY
            }
        })
    }

    /// Motor torques that drive the measured speeds `omega` to `omega_d`.
    pub fn command(
        &mut self,
        t: &RotorTuning,
        model: &AirframeModel,
        omega_d: &[f64; ROTOR_COUNT],
        omega: &[f64; ROTOR_COUNT],
        dt: f64,
    ) -> [f64; ROTOR_COUNT] {
        let g = self.gains;
        let jz = model.rotor_inertia;
        let mut u = [0.0; ROTOR_COUNT];
        let mut eps = [0.0; ROTOR_COUNT];
        let mut drag = [0.0; ROTOR_COUNT];
        if t.speed_feed_forward > 0.0 {
            self.update_feed_forward(t, omega_d, dt);
        }
        for i in 0..ROTOR_COUNT {
            self.observer[i].observe(&t.observer, -omega[i], dt);
            self.learn(t, i, jz, dt);
            eps[i] = omega_d[i] - omega[i];
            let sigma = g.k_p * eps[i] + g.k_i * self.integral[i].value;
            u[i] = (g.k_i * eps[i] + self.observer[i].v_hat() + g.k * sigma) / g.k_p
                + t.speed_feed_forward * self.omega_d_rate[i];
            drag[i] = model.steady_torque(omega[i]);
        }
        let eta = if t.learn_effectiveness {
            self.eta
        } else {
            [1.0; ROTOR_COUNT]
        };
        // residual loss the learned η does not explain, as an acceleration (lag-consistent)
        let resid: [f64; ROTOR_COUNT] = std::array::from_fn(|i| {
            self.observer[i].v_hat() - (1.0 - eta[i]) * self.lagged_torque[i][1] / jz
        });
        // desired actual accelerations and what the torque limits allow
        let a: [f64; ROTOR_COUNT] = std::array::from_fn(|i| u[i] - self.observer[i].v_hat());
        let lo: [f64; ROTOR_COUNT] =
            std::array::from_fn(|i| (eta[i] * model.torque_min - drag[i]) / jz - resid[i]);
        let hi: [f64; ROTOR_COUNT] =
            std::array::from_fn(|i| (eta[i] * model.torque_max - drag[i]) / jz - resid[i]);
        let a_fit = if t.slew_priority {
            let mean = a.iter().sum::<f64>() / ROTOR_COUNT as f64;
            let diff = std::array::from_fn(|i| a[i] - mean);
            fit_common_mode(mean, &diff, &lo, &hi).values
        } else {
            a
        };
        let changed = (0..ROTOR_COUNT).any(|i| (a_fit[i] - a[i]).abs() > 1e-9 * (1.0 + a[i].abs()));
        self.slew_limited = t.slew_priority && changed;
        let mut torque = [0.0; ROTOR_COUNT];
        for i in 0..ROTOR_COUNT {
            let raw = (jz * (a_fit[i] + resid[i]) + drag[i]) / eta[i];
            torque[i] = raw.clamp(model.torque_min, model.torque_max);
            let clipped_up = raw >= model.torque_max && eps[i] > 0.0;
            let clipped_down = raw <= model.torque_min && eps[i] < 0.0;
            let lim = crate::control::integrator::IntegratorLimits {
                zone: f64::INFINITY,
                clamp: t.integral_clamp,
            };
            self.integral[i].step(
                &lim,
                eps[i],
                clipped_up || clipped_down || self.slew_limited,
                dt,
            );
            // back-calculation: the torque actually commanded, after every limit
            self.observer[i].advance(-(torque[i] - drag[i]) / jz, dt);
        }
        self.last_torque = torque;
        torque
    }

    /// η = 1 − Σ τ_l·j_z·v̂ / Σ τ_l², a least-squares fit with forgetting, where τ_l is the
    /// commanded torque through the same two lags as v̂ (the boundary layer's 1/β, then the
    /// low-pass τ): with a constant η the loss the observer shows is exactly (1 − η)·τ_l/j_z,
    /// so the fit is unbiased even while the torque swings, and large torques weigh most.
    fn learn(&mut self, t: &RotorTuning, i: usize, jz: f64, dt: f64) {
        let lag = &mut self.lagged_torque[i];
        let b = (t.observer.beta * dt).min(1.0);
        lag[0] += b * (self.last_torque[i] - lag[0]);
        let c = self.fit_gains[0].get(dt, t.observer.tau, low_pass_gain);
        lag[1] += c * (lag[0] - lag[1]);
        let tau_l = lag[1];
        if !t.learn_effectiveness || tau_l <= t.effectiveness_torque_min {
            return;
        }
        let a = self.fit_gains[1].get(dt, t.effectiveness_time_constant, |dt, tc| {
            1.0 - (-dt / tc.max(dt)).exp()
        });
        let f = &mut self.fit[i];
        f[0] += a * (tau_l * jz * self.observer[i].v_hat() - f[0]);
        f[1] += a * (tau_l * tau_l - f[1]);
        // until the fit has seen enough torque, keep the prior η = 1
        let seen = t.effectiveness_torque_min * t.effectiveness_torque_min;
        if f[1] > seen {
            self.eta[i] = (1.0 - f[0] / f[1]).clamp(t.effectiveness_min, t.effectiveness_max);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The prototype's rotor loop, the reference these tests were written against.
    pub(crate) fn tuning() -> RotorTuning {
        crate::control::Tuning::prototype().rotor
    }

    /// Four rotors following a ramp of `pattern` × 100 rad/s² from hover for 0.2 s: the
    /// worst lag |Ω_d − Ω| at the end, rad/s.
    fn ramp_lag(feed_forward: f64, pattern: [f64; 4]) -> f64 {
        let m = AirframeModel::x4();
        let mut t = tuning();
        t.speed_feed_forward = feed_forward;
        t.speed_feed_forward_tau = 0.005;
        let dt = 1e-3;
        let w_h = m.hover_speed();
        let mut w = [w_h; 4];
        let mut l = RotorLoop::new(&t, &w);
        let mut wd = [w_h; 4];
        for _ in 0..200 {
            for i in 0..4 {
                wd[i] += pattern[i] * 100.0 * dt;
            }
            let tau = l.command(&t, &m, &wd, &w, dt);
            for i in 0..4 {
                w[i] += dt * (tau[i] - m.steady_torque(w[i])) / m.rotor_inertia;
            }
        }
        (0..4).map(|i| (wd[i] - w[i]).abs()).fold(0.0, f64::max)
    }

    /// Ω̇_d fed forward removes most of the lag of a collective or roll ramp, and none of the
    /// yaw mode's (whose rotor acceleration would kick the airframe in yaw).
    #[test]
    fn speed_feed_forward_follows_ramps_except_in_yaw() {
        let collective = [1.0; 4];
        let roll = [-1.0, 1.0, 1.0, -1.0];
        let yaw = crate::hal::px4_quad_x(1.0, 0.0).map(|r| r.spin);
        for pattern in [collective, roll] {
            let (without, with) = (ramp_lag(0.0, pattern), ramp_lag(1.0, pattern));
            assert!(with < 0.25 * without, "lag {with} vs {without} rad/s");
        }
        assert!((ramp_lag(1.0, yaw) - ramp_lag(0.0, yaw)).abs() < 1e-9);
    }

    /// A lone rotor (j_z Ω̇ = η τ − k_Q Ω² − c_v Ω) holds its speed through a 50 % torque loss,
    /// doubles its torque, and learns η = 0.5.
    #[test]
    fn a_rotor_learns_a_torque_loss_and_doubles_its_torque() {
        let m = AirframeModel::x4();
        let t = tuning();
        let dt = 1e-3;
        let w_h = m.hover_speed();
        let mut w = [w_h; 4];
        let mut l = RotorLoop::new(&t, &w);
        let mut before = 0.0;
        let mut tau = [0.0; 4];
        for k in 0..6000 {
            let loss = if k >= 2000 { 0.5 } else { 1.0 };
            tau = l.command(&t, &m, &[w_h; 4], &w, dt);
            if k == 1999 {
                before = tau[0];
            }
            for i in 0..4 {
                let eta = if i == 0 { loss } else { 1.0 };
                w[i] += dt * (eta * tau[i] - m.steady_torque(w[i])) / m.rotor_inertia;
            }
        }
        assert!((w[0] - w_h).abs() < 0.5, "speed {}", w[0]);
        assert!(
            (tau[0] / before - 2.0).abs() < 0.02,
            "torque ratio {}",
            tau[0] / before
        );
        assert!(
            (l.effectiveness()[0] - 0.5).abs() < 0.02,
            "η {:?}",
            l.effectiveness()
        );
        assert!((l.effectiveness()[1] - 1.0).abs() < 1e-3);
    }
}
