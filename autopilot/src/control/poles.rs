//! Gains from pole placement: a pattern and a scale ω give the loop's closed-loop poles.
//!
//! With the disturbance cancelled and σ̇ = −Kσ, a third-order loop (σ = ε̇ + k_p ε + k_i∫ε, k_v = 1)
//! has the characteristic polynomial (s + K)(s² + k_p s + k_i) on x = ∫ε, and a second-order one
//! (σ = k_p ε + k_i∫ε, the rotor loop) has (s + K)(k_p s + k_i). So three poles fix (K, k_p, k_i):
//! K is the real pole, the other two form the quadratic. Pick a 2 % settling time t_s and set
//! ω = [`PolePattern::settling_factor`] / t_s.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Closed-loop pole patterns, normalised to a scale ω (rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PolePattern {
    /// Equilateral triangle pointing left: −ω ± jω/2 and −(1 + √3/2)ω. 0.1 % overshoot; the
    /// chapter's "triangular pattern" for translation as this project reconstructs it (the
    /// chapter's own pattern cannot be recovered exactly: the Butterworth poles below form an
    /// equilateral triangle too).
    TriangleLeft,
    /// Triangle pointing right: −ω and −(1 + √3/2)ω ± jω/2. No overshoot.
    TriangleRight,
    /// Third-order Butterworth: −ω and −ω/2 ± j(√3/2)ω. 8 % overshoot; the chapter's attitude pattern.
    Butterworth3,
    /// Triple real pole at −ω. No overshoot, slowest of the third-order patterns.
    Binomial3,
    /// Second order, double real pole at −ω: the rotor-speed loop (its poles can only be real).
    DoubleReal,
}

/// Gains of one loop: σ̇ = −Kσ, and σ = [ε̇ +] k_p ε + k_i ∫ε.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopGains {
    /// Reaching gain K of σ̇ = −Kσ, s⁻¹.
    pub k: f64,
    /// Weight of ε in σ (s⁻¹ for third-order loops, 1 for the second-order rotor loop).
    pub k_p: f64,
    /// Weight of ∫ε in σ (s⁻² for third-order loops, s⁻¹ for the rotor loop).
    pub k_i: f64,
}

const HALF_SQRT3: f64 = 0.866_025_403_784_438_6;

impl PolePattern {
    /// Order of the closed loop the pattern is for (3, or 2 for [`PolePattern::DoubleReal`]).
    pub fn order(self) -> usize {
        match self {
            PolePattern::DoubleReal => 2,
            _ => 3,
        }
    }

    /// The requested closed-loop poles at scale `omega`; the first one is the reaching pole −K.
    pub fn poles(self, omega: f64) -> Vec<Complex<f64>> {
        let c = |re: f64, im: f64| Complex::new(re * omega, im * omega);
        match self {
            PolePattern::TriangleLeft => {
                vec![c(-(1.0 + HALF_SQRT3), 0.0), c(-1.0, 0.5), c(-1.0, -0.5)]
            }
            PolePattern::TriangleRight => {
                vec![
                    c(-1.0, 0.0),
                    c(-(1.0 + HALF_SQRT3), 0.5),
                    c(-(1.0 + HALF_SQRT3), -0.5),
                ]
            }
            PolePattern::Butterworth3 => {
                vec![c(-1.0, 0.0), c(-0.5, HALF_SQRT3), c(-0.5, -HALF_SQRT3)]
            }
            PolePattern::Binomial3 => vec![c(-1.0, 0.0); 3],
            PolePattern::DoubleReal => vec![c(-1.0, 0.0); 2],
        }
    }

    /// Gains that place the loop's poles at [`PolePattern::poles`]`(omega)`.
    pub fn gains(self, omega: f64) -> LoopGains {
        let p = self.poles(omega);
        let k = -p[0].re;
        if self.order() == 2 {
            // (s + K)(s + k_i/k_p) with k_p = 1
            return LoopGains {
                k,
                k_p: 1.0,
                k_i: -p[1].re,
            };
        }
        // s² + k_p s + k_i = (s − p1)(s − p2)
        let sum = p[1] + p[2];
        let prod = p[1] * p[2];
        LoopGains {
            k,
            k_p: -sum.re,
            k_i: prod.re,
        }
    }

    /// 2 % settling time of the unit-step response times ω (t_s = factor / ω).
    pub fn settling_factor(self) -> f64 {
        match self {
            PolePattern::TriangleLeft => 4.94,
            PolePattern::TriangleRight => 5.23,
            PolePattern::Butterworth3 => 6.64,
            PolePattern::Binomial3 => 7.52,
            PolePattern::DoubleReal => 5.83,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix3};

    /// Closed-loop matrix of the third-order loop law itself, state (∫ε, ε, ε̇): the plant is a
    /// double integrator ε̈ = ψ_ff − u, the control u = ψ₀ + Kσ with ψ₀ = ψ_ff + k_p ε̇ + k_i ε.
    fn third_order_loop(g: &LoopGains) -> Matrix3<f64> {
        // ε̈ = −k_p ε̇ − k_i ε − K(ε̇ + k_p ε + k_i ∫ε)
        Matrix3::new(
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            1.0, //
            -g.k * g.k_i,
            -(g.k_i + g.k * g.k_p),
            -(g.k_p + g.k),
        )
    }

    /// Rotor loop, state (∫ε, ε): ε̇ = −u, u = k_i ε/k_p... with σ = k_p ε + k_i ∫ε, σ̇ = −Kσ.
    fn second_order_loop(g: &LoopGains) -> Matrix2<f64> {
        // k_p ε̇ + k_i ε = −K(k_p ε + k_i ∫ε)
        Matrix2::new(
            0.0,
            1.0,
            -g.k * g.k_i / g.k_p,
            -(g.k_i + g.k * g.k_p) / g.k_p,
        )
    }

    fn assert_same_roots(mut got: Vec<Complex<f64>>, mut want: Vec<Complex<f64>>) {
        let key = |c: &Complex<f64>| {
            (c.re * 1e6).round() as i64 * 1_000_000 + (c.im * 1e6).round() as i64
        };
        got.sort_by_key(key);
        want.sort_by_key(key);
        for (g, w) in got.iter().zip(&want) {
            // repeated roots are ill-conditioned numerically: 1e-4 relative is the honest bound
            assert!(
                (g - w).norm() < 1e-4 * w.norm().max(1.0),
                "got {got:?}, want {want:?}"
            );
        }
    }

    #[test]
    fn closed_loop_roots_equal_the_requested_poles() {
        for pattern in [
            PolePattern::TriangleLeft,
            PolePattern::TriangleRight,
            PolePattern::Butterworth3,
            PolePattern::Binomial3,
        ] {
            for omega in [0.814, 2.19, 26.6] {
                let g = pattern.gains(omega);
                let roots = third_order_loop(&g).complex_eigenvalues();
                assert_same_roots(roots.iter().copied().collect(), pattern.poles(omega));
            }
        }
        for omega in [13.6, 85.0] {
            let g = PolePattern::DoubleReal.gains(omega);
            let roots = second_order_loop(&g).complex_eigenvalues();
            assert_same_roots(
                roots.iter().copied().collect(),
                PolePattern::DoubleReal.poles(omega),
            );
        }
    }

    #[test]
    fn gains_match_the_notes_table() {
        let g = PolePattern::TriangleLeft.gains(1.0);
        assert!(
            (g.k - 1.866).abs() < 1e-3
                && (g.k_p - 2.0).abs() < 1e-12
                && (g.k_i - 1.25).abs() < 1e-12
        );
        let g = PolePattern::Butterworth3.gains(2.0);
        assert!(
            (g.k - 2.0).abs() < 1e-12 && (g.k_p - 2.0).abs() < 1e-12 && (g.k_i - 4.0).abs() < 1e-12
        );
        let g = PolePattern::DoubleReal.gains(13.6);
        assert_eq!((g.k, g.k_p, g.k_i), (13.6, 1.0, 13.6));
    }
}
