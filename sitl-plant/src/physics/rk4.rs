//! Fixed-step classical Runge–Kutta (RK4) with zero-order-hold inputs.

use super::{Inputs, PlantDerivative, PlantModel, PlantState, VehicleParams};
use nalgebra::UnitQuaternion;

/// The physics step the project runs at unless told otherwise: 1 ms (1 kHz).
pub const DEFAULT_DT: f64 = 1e-3;

impl PlantModel {
    /// One RK4 step of `dt` seconds from `s` with `u` held, then the attitude renormalised.
    ///
    /// RK4 because the model is smooth between input updates and the chapter's 1 kHz step
    /// then leaves an error far below anything the controllers notice; renormalising keeps
    /// the quaternion a rotation over arbitrarily many steps.
    pub fn rk4_step(&self, s: &PlantState, u: &Inputs, dt: f64) -> PlantState {
        let half = 0.5 * dt;
        let k1 = self.derivative(s, u);
        let k2 = self.derivative(&s.advanced(&k1, half), u);
        let k3 = self.derivative(&s.advanced(&k2, half), u);
        let k4 = self.derivative(&s.advanced(&k3, dt), u);
        let k14 = PlantDerivative::combine(1.0, &k1, 1.0, &k4);
        let k23 = PlantDerivative::combine(1.0, &k2, 1.0, &k3);
        let slope = PlantDerivative::combine(1.0 / 6.0, &k14, 1.0 / 3.0, &k23);
        let mut next = s.advanced(&slope, dt);
        next.attitude = UnitQuaternion::new_normalize(next.attitude.into_inner());
        next
    }
}

/// One RK4 step for a vehicle with `params` (pure; builds the model's constants each call).
pub fn rk4_step(
    state: &PlantState,
    inputs: &Inputs,
    params: &VehicleParams,
    dt: f64,
) -> PlantState {
    PlantModel::new(*params).rk4_step(state, inputs, dt)
}
