//! X allocation with PX4-like desaturation: collective thrust and body torque → rotor speeds.
//!
//! Wrench rows [T; τ_x; τ_y; τ_z] = M·F with F the rotor thrusts (b·Ω²), τ = Σ r_i × (−F_i ẑ) and
//! the steady drag reaction τ_z = −κ Σ spin_i F_i, κ = k_Q/b. Desaturation gives roll and pitch
//! priority, then thrust, then yaw (the weakest axis). Yaw is the difference between the two
//! diagonal pairs of rotors (same spin) and thrust their sum, so the pairs can be fitted into
//! their bounds independently: when one rotor is weak (a torque loss the rotor loop has learned,
//! which lowers its speed bound) the allocator may give up up to `yaw_give` of yaw torque to
//! keep the collective, instead of clipping the thrust to what the weak rotor allows — the
//! chapter's faulted follower needs this to ride out the down gust. With `yaw_give = 0` the yaw
//! demand is only scaled towards zero, as PX4 does. Shared by the SMDO cascade and the PID.

use super::desaturation::fit_common_mode;
use super::model::AirframeModel;
use crate::hal::ROTOR_COUNT;
use nalgebra::{Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// Rotor-speed bounds of the allocator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllocationTuning {
    /// Lowest rotor speed the allocator asks for, rad/s (keeps every rotor spinning).
    pub speed_min: f64,
    /// Highest rotor speed the allocator asks for, rad/s (below the torque-limited 1420).
    pub speed_max: f64,
    /// Yaw torque the allocator may give up beyond scaling the yaw demand to zero, to keep the
    /// collective thrust when a rotor bound is reached, N·m (0: thrust is clipped instead).
    #[serde(default)]
    pub yaw_give: f64,
}

/// The allocator's result.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Allocation {
    /// Rotor thrusts, N.
    pub force: [f64; ROTOR_COUNT],
    /// Desired rotor speeds √(F/b), rad/s.
    pub speed: [f64; ROTOR_COUNT],
    /// Fraction of the roll/pitch demand kept.
    pub tilt_scale: f64,
    /// Fraction of the yaw demand kept (may leave [0, 1] when yaw gives way to thrust).
    pub yaw_scale: f64,
    /// Collective thrust actually allocated, N.
    pub thrust: f64,
}

/// The X allocator for one airframe model.
///
/// What depends only on the geometry — M⁻¹'s columns per rotor, each rotor's diagonal pair
/// and the pairs themselves — is taken apart once here rather than on every tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator {
    inverse: Matrix4<f64>,
    b: f64,
    /// Roll and pitch columns of M⁻¹, per rotor.
    roll: [f64; ROTOR_COUNT],
    pitch: [f64; ROTOR_COUNT],
    /// The collective column's first entry (1/4 for an X).
    collective: f64,
    /// |yaw column| (±1/(4κ) by pair for an X).
    yaw: f64,
    /// Each rotor's diagonal pair, ±1 (the sign of its yaw column).
    sigma: [f64; ROTOR_COUNT],
    /// The two diagonal pairs (σ = +1, σ = −1), if the geometry has two of each.
    pairs: Option<([usize; 2], [usize; 2])>,
}

impl Allocator {
    /// Builds M⁻¹ from the model's rotor geometry.
    pub fn new(model: &AirframeModel) -> Self {
        let kappa = model.drag_torque_coefficient / model.thrust_coefficient;
        let rotors = model.rotors();
        let m = Matrix4::from_fn(|row, i| {
            let g = &rotors[i];
            match row {
                0 => 1.0,
                1 => -g.position.y,
                2 => g.position.x,
                _ => -kappa * g.spin,
            }
        });
        let inverse = m.try_inverse().unwrap_or_else(Matrix4::zeros);
        let col = |k: usize| -> [f64; ROTOR_COUNT] { std::array::from_fn(|i| inverse[(i, k)]) };
        let (c_t, c_y) = (col(0), col(3));
        let sigma = c_y.map(f64::signum);
        Allocator {
            inverse,
            b: model.thrust_coefficient,
            roll: col(1),
            pitch: col(2),
            collective: c_t[0],
            yaw: c_y[0].abs(),
            sigma,
            pairs: diagonal_pairs(&sigma),
        }
    }

    /// Rotor thrusts for thrust `t` (N) and torque `tau` (N·m, body) before any limit.
    pub fn unlimited(&self, t: f64, tau: &Vector3<f64>) -> [f64; ROTOR_COUNT] {
        let f = self.inverse * Vector4::new(t, tau.x, tau.y, tau.z);
        [f[0], f[1], f[2], f[3]]
    }

    /// Allocates with desaturation; `speed_max` is each rotor's own upper speed bound (the
    /// tuning's bound, or lower for a rotor the rotor loop has learned to be weak).
    ///
    /// Forces are F_i = u + λ·rp_i + σ_i·y: u the common part (T/4), rp the roll/pitch
    /// differential, σ_i = ±1 the rotor's diagonal pair and y the yaw part. In priority order:
    /// the largest λ ≤ 1 for which some (u, y) fits, the u nearest the demand for which some
    /// y fits, then the y nearest the demand; y is kept between 0 and the demand widened by
    /// `yaw_give` on either side. A demand that is not finite (a loop upstream has diverged)
    /// allocates every rotor its lowest speed rather than spreading the NaN to the motors.
    pub fn allocate(
        &self,
        tuning: &AllocationTuning,
        thrust: f64,
        tau: &Vector3<f64>,
        speed_max: &[f64; ROTOR_COUNT],
    ) -> Allocation {
        let (c_r, c_p, sigma) = (&self.roll, &self.pitch, &self.sigma);
        let lo = [self.b * tuning.speed_min.powi(2); ROTOR_COUNT];
        if !(thrust.is_finite() && tau.iter().all(|x| x.is_finite())) {
            return Allocation {
                force: lo,
                speed: [tuning.speed_min; ROTOR_COUNT],
                tilt_scale: 0.0,
                yaw_scale: 0.0,
                thrust: lo.iter().sum(),
            };
        }
        let hi: [f64; ROTOR_COUNT] = std::array::from_fn(|i| {
            self.b
                * speed_max[i]
                    .min(tuning.speed_max)
                    .max(tuning.speed_min)
                    .powi(2)
        });
        let rp: [f64; ROTOR_COUNT] = std::array::from_fn(|i| c_r[i] * tau.x + c_p[i] * tau.y);
        // the collective column is 1/4 per rotor for an X; the yaw column ±1/(4κ) by pair
        let common = thrust * self.collective;
        let c = self.yaw;
        let y_d = tau.z * c * sigma[0];
        let give = tuning.yaw_give.max(0.0) * c;
        let y_band = (y_d.min(0.0) - give, y_d.max(0.0) + give);
        let Some(fit) = self
            .pairs
            .and_then(|pairs| fit_pairs(common, y_d, &rp, sigma, pairs, &lo, &hi, y_band))
        else {
            // bounds that cannot hold even a level collective: clip rotor by rotor
            let fit = fit_common_mode(common, &rp, &lo, &hi);
            let force = fit.values;
            return Allocation {
                force,
                speed: std::array::from_fn(|i| (force[i] / self.b).sqrt()),
                tilt_scale: fit.scale,
                yaw_scale: 0.0,
                thrust: force.iter().sum(),
            };
        };
        let force: [f64; ROTOR_COUNT] = std::array::from_fn(|i| {
            (fit.u + fit.scale * rp[i] + sigma[i] * fit.y).clamp(lo[i], hi[i])
        });
        let speed = std::array::from_fn(|i| (force[i] / self.b).sqrt());
        Allocation {
            force,
            speed,
            tilt_scale: fit.scale,
            yaw_scale: if y_d.abs() > 1e-12 { fit.y / y_d } else { 1.0 },
            thrust: force.iter().sum(),
        }
    }
}

/// The two diagonal pairs of rotors, σ = +1 then σ = −1 (an X has two rotors of each spin);
/// `None` for a geometry without two of each.
fn diagonal_pairs(sigma: &[f64; ROTOR_COUNT]) -> Option<([usize; 2], [usize; 2])> {
    let (mut pa, mut pb) = ([0usize; 2], [0usize; 2]);
    let (mut na, mut nb) = (0, 0);
    for (i, &s) in sigma.iter().enumerate() {
        if s > 0.0 && na < 2 {
            pa[na] = i;
            na += 1;
        } else if s < 0.0 && nb < 2 {
            pb[nb] = i;
            nb += 1;
        }
    }
    (na == 2 && nb == 2).then_some((pa, pb))
}

/// The result of [`fit_pairs`]: roll/pitch scale λ, common part u and yaw part y.
struct PairFit {
    scale: f64,
    u: f64,
    y: f64,
}

/// Fits F_i = u + λ·rp_i + σ_i·y into [lo_i, hi_i] with y inside `y_band`, in priority order
/// λ (largest ≤ 1), u (nearest `u_d`), y (nearest `y_d`). Eliminating u and y from the box
/// constraints (Fourier–Motzkin) leaves constraints λ·a ≤ b on pairs and quadruples of rotors;
/// `None` if even λ = 0 does not fit.
#[allow(clippy::too_many_arguments)]
fn fit_pairs(
    u_d: f64,
    y_d: f64,
    rp: &[f64; ROTOR_COUNT],
    sigma: &[f64; ROTOR_COUNT],
    (pa, pb): ([usize; 2], [usize; 2]),
    lo: &[f64; ROTOR_COUNT],
    hi: &[f64; ROTOR_COUNT],
    y_band: (f64, f64),
) -> Option<PairFit> {
    let (y_min, y_max) = y_band;
    let mut scale: f64 = 1.0;
    let mut bound = |a: f64, b: f64| -> bool {
        if a > 0.0 {
            scale = scale.min(b / a);
        }
        b >= -1e-12
    };
    let mut ok = true;
    // u ≥ lo_i − λ rp_i − σ_i y and u ≤ hi_j − λ rp_j − σ_j y for every i, j; the
    // differences are kept for the quadruples below
    let mut diff = [[0.0; ROTOR_COUNT]; ROTOR_COUNT];
    let mut room = diff;
    for i in 0..ROTOR_COUNT {
        for j in 0..ROTOR_COUNT {
            let a = rp[j] - rp[i];
            let b = hi[j] - lo[i];
            (diff[i][j], room[i][j]) = (a, b);
            ok &= match (sigma[i] > 0.0, sigma[j] > 0.0) {
                (si, sj) if si == sj => bound(a, b),
                // 2y ≥ λa − b, with y ≤ y_max
                (true, false) => bound(a, b + 2.0 * y_max),
                // −2y ≥ λa − b, with y ≥ y_min
                (false, true) => bound(a, b - 2.0 * y_min),
                _ => true,
            };
        }
    }
    // a lower bound on y from (i∈A, j∈B) against an upper bound from (k∈B, l∈A)
    for &i in &pa {
        for &j in &pb {
            for &k in &pb {
                for &l in &pa {
                    ok &= bound(diff[i][j] + diff[k][l], room[i][j] + room[k][l]);
                }
            }
        }
    }
    if !ok {
        return None;
    }
    let scale = scale.clamp(0.0, 1.0);
    let range = |g: &[usize]| {
        let l = g
            .iter()
            .map(|&i| lo[i] - scale * rp[i])
            .fold(f64::NEG_INFINITY, f64::max);
        let h = g
            .iter()
            .map(|&i| hi[i] - scale * rp[i])
            .fold(f64::INFINITY, f64::min);
        (l, h)
    };
    // u + y ∈ [la, ha], u − y ∈ [lb, hb]
    let ((la, ha), (lb, hb)) = (range(&pa), range(&pb));
    let y_lo = y_min.max((la - hb) / 2.0);
    let y_hi = y_max.min((ha - lb) / 2.0).max(y_lo);
    let y_up = ((ha - hb) / 2.0).clamp(y_lo, y_hi);
    let u_max = (ha - y_up).min(hb + y_up);
    let y_dn = ((la - lb) / 2.0).clamp(y_lo, y_hi);
    let u_min = (la - y_dn).max(lb + y_dn).min(u_max);
    let u = u_d.clamp(u_min, u_max);
    let y_from = y_lo.max(la - u).max(u - hb);
    let y_to = y_hi.min(ha - u).min(u - lb).max(y_from);
    Some(PairFit {
        scale,
        u,
        y: y_d.clamp(y_from, y_to),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::attitude::rotor_torque;

    fn tuning() -> AllocationTuning {
        AllocationTuning {
            speed_min: 150.0,
            speed_max: 1350.0,
            yaw_give: 0.0,
        }
    }

    #[test]
    fn unsaturated_allocation_realises_the_wrench() {
        let m = AirframeModel::x4();
        let a = Allocator::new(&m);
        let tau = Vector3::new(0.3, -0.2, 0.05);
        let out = a.allocate(&tuning(), 45.0, &tau, &[1350.0; 4]);
        assert_eq!((out.tilt_scale, out.yaw_scale), (1.0, 1.0));
        assert!((out.thrust - 45.0).abs() < 1e-9);
        assert!((rotor_torque(&m, &out.speed) - tau).norm() < 1e-9);
    }

    #[test]
    fn yaw_gives_way_before_roll_and_thrust() {
        let m = AirframeModel::x4();
        let a = Allocator::new(&m);
        let f_max = m.thrust_coefficient * 1350.0_f64.powi(2);
        let tau = Vector3::new(2.0, 0.0, 1.0);
        let out = a.allocate(&tuning(), 3.8 * f_max, &tau, &[1350.0; 4]);
        let got = rotor_torque(&m, &out.speed);
        assert!((got.x - 2.0).abs() < 1e-9, "roll kept: {got}");
        assert!(out.yaw_scale < 1.0 && out.thrust < 3.8 * f_max);
        for f in out.force {
            assert!(f <= f_max + 1e-9);
        }
    }

    #[test]
    fn a_demand_that_is_not_finite_idles_the_rotors_without_a_panic() {
        let m = AirframeModel::x4();
        let a = Allocator::new(&m);
        for (t, tau) in [
            (f64::NAN, Vector3::zeros()),
            (10.0, Vector3::new(0.0, f64::INFINITY, 0.0)),
            (10.0, Vector3::new(0.0, 0.0, f64::NAN)),
        ] {
            let out = a.allocate(&tuning(), t, &tau, &[1350.0; 4]);
            assert_eq!(out.speed, [tuning().speed_min; 4]);
            assert!(out.force.iter().all(|f| f.is_finite()));
        }
    }

    /// A weak rotor (lowered speed bound) limits the collective unless yaw may give way: the
    /// pairs are then fitted apart and the thrust is kept, roll and pitch exactly, yaw not.
    #[test]
    fn a_weak_rotor_keeps_the_thrust_when_yaw_may_give() {
        let m = AirframeModel::x4();
        let a = Allocator::new(&m);
        let bounds = [1000.0, 1350.0, 1350.0, 1350.0];
        let f_weak = m.thrust_coefficient * 1000.0_f64.powi(2);
        let demand = 4.6 * f_weak;
        let tau = Vector3::new(0.1, -0.05, 0.0);
        let strict = a.allocate(&tuning(), demand, &tau, &bounds);
        assert!(strict.thrust < 4.0 * f_weak + 1.0, "{}", strict.thrust);
        let give = AllocationTuning {
            yaw_give: 0.5,
            ..tuning()
        };
        let out = a.allocate(&give, demand, &tau, &bounds);
        assert!((out.thrust - demand).abs() < 1e-9, "{}", out.thrust);
        assert!(out.force[0] <= f_weak + 1e-9);
        let got = rotor_torque(&m, &out.speed);
        assert!((got.x - tau.x).abs() < 1e-9 && (got.y - tau.y).abs() < 1e-9);
        assert!(got.z.abs() <= 0.5 + 1e-9);
    }
}
