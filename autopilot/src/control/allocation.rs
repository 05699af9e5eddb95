//! X allocation with PX4-like desaturation: collective thrust and body torque → rotor speeds.
//!
//! Wrench rows [T; τ_x; τ_y; τ_z] = M·F with F the rotor thrusts (b·Ω²), τ = Σ r_i × (−F_i ẑ) and
//! the steady drag reaction τ_z = −κ Σ spin_i F_i, κ = k_Q/b. Desaturation gives roll and pitch
//! priority, then thrust, then yaw (the weakest axis): the roll/pitch differential is scaled only
//! if no collective fits it, the collective is shifted into the remaining room, yaw is scaled
//! last, then everything is clipped. Shared by the SMDO cascade and the PID baseline.

use super::desaturation::{fit_common_mode, max_scale};
use super::model::AirframeModel;
use crate::hal::ROTOR_COUNT;
use nalgebra::{Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// Rotor-speed bounds of the allocator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AllocationTuning {
    /// Lowest rotor speed the allocator asks for, rad/s (keeps every rotor spinning).
    pub speed_min: f64,
    /// Highest rotor speed the allocator asks for, rad/s (below the torque-limited 1420).
    pub speed_max: f64,
}

/// The allocator's result.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Allocation {
    /// Rotor thrusts, N.
    pub force: [f64; ROTOR_COUNT],
    /// Desired rotor speeds √(F/b), rad/s.
    pub speed: [f64; ROTOR_COUNT],
    /// Fraction of the roll/pitch demand kept.
    pub tilt_scale: f64,
    /// Fraction of the yaw demand kept.
    pub yaw_scale: f64,
    /// Collective thrust actually allocated, N.
    pub thrust: f64,
}

/// The X allocator for one airframe model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator {
    inverse: Matrix4<f64>,
    b: f64,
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
        Allocator {
            inverse: m.try_inverse().unwrap_or_else(Matrix4::zeros),
            b: model.thrust_coefficient,
        }
    }

    /// Rotor thrusts for thrust `t` (N) and torque `tau` (N·m, body) before any limit.
    pub fn unlimited(&self, t: f64, tau: &Vector3<f64>) -> [f64; ROTOR_COUNT] {
        let f = self.inverse * Vector4::new(t, tau.x, tau.y, tau.z);
        [f[0], f[1], f[2], f[3]]
    }

    /// Allocates with desaturation; `speed_max` is each rotor's own upper speed bound (the
    /// tuning's bound, or lower for a rotor the rotor loop has learned to be weak).
    pub fn allocate(
        &self,
        tuning: &AllocationTuning,
        thrust: f64,
        tau: &Vector3<f64>,
        speed_max: &[f64; ROTOR_COUNT],
    ) -> Allocation {
        let col =
            |k: usize| -> [f64; ROTOR_COUNT] { std::array::from_fn(|i| self.inverse[(i, k)]) };
        let (c_t, c_r, c_p, c_y) = (col(0), col(1), col(2), col(3));
        let lo = [self.b * tuning.speed_min.powi(2); ROTOR_COUNT];
        let hi: [f64; ROTOR_COUNT] = std::array::from_fn(|i| {
            self.b
                * speed_max[i]
                    .min(tuning.speed_max)
                    .max(tuning.speed_min)
                    .powi(2)
        });
        let rp: [f64; ROTOR_COUNT] = std::array::from_fn(|i| c_r[i] * tau.x + c_p[i] * tau.y);
        // the collective column is 1/4 per rotor for an X: the common part is T/4
        let common = thrust * c_t[0];
        let fit = fit_common_mode(common, &rp, &lo, &hi);
        let yaw: [f64; ROTOR_COUNT] = std::array::from_fn(|i| c_y[i] * tau.z);
        let mu = max_scale(&fit.values, &yaw, &lo, &hi);
        let force: [f64; ROTOR_COUNT] =
            std::array::from_fn(|i| (fit.values[i] + mu * yaw[i]).clamp(lo[i], hi[i]));
        let speed = std::array::from_fn(|i| (force[i] / self.b).sqrt());
        Allocation {
            force,
            speed,
            tilt_scale: fit.scale,
            yaw_scale: mu,
            thrust: force.iter().sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::attitude::rotor_torque;

    fn tuning() -> AllocationTuning {
        AllocationTuning {
            speed_min: 150.0,
            speed_max: 1350.0,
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
}
