//! The chapter's equations of motion, eqs. 2–5 with its misprints corrected (listed in
//! `docs/architecture.md`).

use super::{Inputs, PlantDerivative, PlantState, VehicleParams, WindCoupling};
use autopilot::hal::{ROTOR_COUNT, RotorGeometry};
use nalgebra::{Matrix3, Quaternion, Vector3};

/// A vehicle's parameters with the constants the derivative needs precomputed.
///
/// The derivative runs four times a step for every vehicle, so the inverse inertia, the
/// rotor layout and the ρ/2 products are worked out once here rather than on every call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantModel {
    params: VehicleParams,
    inertia: Matrix3<f64>,
    inertia_inv: Matrix3<f64>,
    rotors: [RotorGeometry; ROTOR_COUNT],
    thrust_k: f64,
    drag_torque_k: f64,
    inv_mass: f64,
    inv_jz: f64,
    half_rho_cadf: Vector3<f64>,
    half_rho_cadt: Vector3<f64>,
}

impl PlantModel {
    /// Precomputes the constants of `params`.
    ///
    /// # Panics
    /// If the inertia matrix is singular; [`VehicleParams::validate`] rejects that first.
    pub fn new(params: VehicleParams) -> Self {
        let inertia = params.inertia.matrix();
        let inertia_inv = inertia
            .try_inverse()
            .expect("inertia matrix must be invertible (VehicleParams::validate checks it)");
        let half_rho = 0.5 * params.air_density;
        PlantModel {
            params,
            inertia,
            inertia_inv,
            rotors: params.rotors(),
            thrust_k: params.thrust_constant(),
            drag_torque_k: params.drag_torque_constant(),
            inv_mass: 1.0 / params.mass,
            inv_jz: 1.0 / params.rotor_inertia,
            half_rho_cadf: Vector3::from(params.drag_area) * half_rho,
            half_rho_cadt: Vector3::from(params.drag_torque_coefficient) * half_rho,
        }
    }

    /// The parameters this model was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// The rotor layout (PX4 quad X) the model uses.
    pub fn rotors(&self) -> &[RotorGeometry; ROTOR_COUNT] {
        &self.rotors
    }

    /// The time derivative of `s` under the held inputs `u`.
    ///
    /// Translational (eq. 2, NED): m v̇ = m g ẑ + R (Σ F_i − (ρ/2) C_ADF ⊙ v_b|v_b|), with
    /// F_i = −b_i Ω_i|Ω_i| ẑ_b and v_b the body-frame air-relative velocity. Rotational
    /// (eq. 3): I ω̇ = Σ r_i × F_i − (ρ/2) C_ADT ⊙ ω|ω| − Σ s_i (τ_i − c_v Ω_i) ẑ
    /// − ω × (I ω + Σ j_z s_i Ω_i ẑ). Rotors (eq. 4): j_z Ω̇_i = τ_i − k Ω_i|Ω_i| − c_v Ω_i.
    /// Attitude (eq. 5 as a quaternion): q̇ = ½ q ⊗ (0, ω). The quaternion need not be unit
    /// (RK4 stages): the rotation uses its normalised form.
    pub fn derivative(&self, s: &PlantState, u: &Inputs) -> PlantDerivative {
        let p = &self.params;
        let q = s.attitude.quaternion();
        let r = rotation_matrix(q);

        let (v_air, p_dot) = match u.coupling {
            WindCoupling::VelocityOffset => (s.velocity, s.velocity + u.wind),
            WindCoupling::AirRelative => (s.velocity - u.wind, s.velocity),
        };
        let v_b = r.tr_mul(&v_air);
        let drag = -self
            .half_rho_cadf
            .component_mul(&v_b.component_mul(&v_b.abs()));

        let mut thrust = 0.0;
        let mut moment_x = 0.0;
        let mut moment_y = 0.0;
        let mut reaction_z = 0.0;
        let mut h_rot_z = 0.0;
        let mut rotor_dot = [0.0; ROTOR_COUNT];
        for (i, g) in self.rotors.iter().enumerate() {
            let w = s.rotor_speed[i];
            let w_sq = w * w.abs();
            let tau = u.torque[i];
            let f = u.thrust_scale[i] * self.thrust_k * w_sq;
            thrust += f;
            // r × (0, 0, −f) = (−r_y f, r_x f, 0)
            moment_x -= g.position.y * f;
            moment_y += g.position.x * f;
            let friction = p.viscous_friction * w;
            reaction_z -= g.spin * (tau - friction);
            h_rot_z += g.spin * w;
            rotor_dot[i] = (tau - self.drag_torque_k * w_sq - friction) * self.inv_jz;
        }
        h_rot_z *= p.rotor_inertia;

        let force_b = Vector3::new(drag.x, drag.y, drag.z - thrust);
        let specific_force = force_b * self.inv_mass;
        let mut v_dot = r * specific_force;
        v_dot.z += p.gravity;

        let w = &s.body_rate;
        let mut h = self.inertia * w;
        h.z += h_rot_z;
        let drag_torque = self.half_rho_cadt.component_mul(&w.component_mul(&w.abs()));
        let torque = Vector3::new(moment_x, moment_y, reaction_z) - drag_torque - w.cross(&h);
        let w_dot = self.inertia_inv * torque;

        let q_dot = q * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;

        PlantDerivative {
            position: p_dot,
            velocity: v_dot,
            attitude: q_dot,
            body_rate: w_dot,
            rotor_speed: rotor_dot,
            specific_force,
        }
    }
}

/// Body-to-world rotation of the (not necessarily unit) quaternion `q`, as if normalised.
pub fn rotation_matrix(q: &Quaternion<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let s = 2.0 / (w * w + x * x + y * y + z * z);
    let (xx, yy, zz) = (s * x * x, s * y * y, s * z * z);
    let (xy, xz, yz) = (s * x * y, s * x * z, s * y * z);
    let (wx, wy, wz) = (s * w * x, s * w * y, s * w * z);
    Matrix3::new(
        1.0 - yy - zz,
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - xx - zz,
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - xx - yy,
    )
}

/// The derivative of `state` under `inputs` for a vehicle with `params` (pure; for tests and
/// benches — a loop should build a [`PlantModel`] once and call its method).
pub fn derivative(state: &PlantState, inputs: &Inputs, params: &VehicleParams) -> PlantDerivative {
    PlantModel::new(*params).derivative(state, inputs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn rotation_matrix_matches_nalgebra_and_ignores_scale() {
        let uq = UnitQuaternion::from_euler_angles(0.3, -0.7, 2.1);
        let r = rotation_matrix(&(uq.quaternion() * 1.7));
        assert!((r - uq.to_rotation_matrix().into_inner()).norm() < 1e-14);
    }
}
