//! What the autopilot believes of its airframe: the nominal X-4 numbers, the set the simulated
//! plant flies by default.
//!
//! The controller never sees the plant's true parameters; robustness cases change the plant,
//! not this model, so every mismatch appears to the loops as a disturbance for the observers.

use crate::hal::{ROTOR_COUNT, RotorGeometry, px4_quad_x};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The airframe model used by inverse dynamics, allocation and the rotor loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirframeModel {
    /// Take-off mass, kg.
    pub mass: f64,
    /// Inertia about the centre of mass, body FRD, kg·m².
    pub inertia: Matrix3<f64>,
    /// Gravitational acceleration, m/s².
    pub gravity: f64,
    /// Arm length, centre of mass to rotor hub, m (PX4 quad-X at 45°).
    pub arm: f64,
    /// Hub height along body z (FRD), m.
    pub hub_z: f64,
    /// Thrust coefficient b: thrust = b·Ω², N·s².
    pub thrust_coefficient: f64,
    /// Rotor drag-torque coefficient k_Q: drag torque = k_Q·Ω², N·m·s².
    pub drag_torque_coefficient: f64,
    /// Rotor plus motor-bell inertia about the spin axis j_z, kg·m².
    pub rotor_inertia: f64,
    /// Motor viscous friction c_v, N·m·s.
    pub motor_friction: f64,
    /// Lowest motor torque the ESC can command, N·m (no active braking: 0).
    pub torque_min: f64,
    /// Highest motor torque, N·m.
    pub torque_max: f64,
}

impl AirframeModel {
    /// The X-4 Flyer (Pounds et al. 2010 mass and inertia, the Robotics Toolbox's rotor
    /// aerodynamics).
    pub fn x4() -> Self {
        AirframeModel {
            mass: 4.34,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.0820, 0.0845, 0.1377)),
            gravity: 9.81,
            arm: 0.315,
            hub_z: 0.0,
            thrust_coefficient: 1.3234e-5,
            drag_torque_coefficient: 1.0697e-7,
            rotor_inertia: 1e-4,
            motor_friction: 3e-6,
            torque_min: 0.0,
            torque_max: 0.22,
        }
    }

    /// Rotor positions and spins, PX4 quad-X order.
    pub fn rotors(&self) -> [RotorGeometry; ROTOR_COUNT] {
        px4_quad_x(self.arm, self.hub_z)
    }

    /// Motor torque that holds rotor speed `omega` steady: k_Q·Ω² + c_v·Ω, N·m.
    pub fn steady_torque(&self, omega: f64) -> f64 {
        self.drag_torque_coefficient * omega * omega + self.motor_friction * omega
    }

    /// Rotor speed at which a motor torque `torque` balances drag and friction, rad/s.
    pub fn steady_speed(&self, torque: f64) -> f64 {
        let (k, c) = (self.drag_torque_coefficient, self.motor_friction);
        ((c * c + 4.0 * k * torque.max(0.0)).sqrt() - c) / (2.0 * k)
    }

    /// Rotor speed at which the four rotors together carry the weight, rad/s (896.8 for the X-4).
    pub fn hover_speed(&self) -> f64 {
        (self.mass * self.gravity / (ROTOR_COUNT as f64 * self.thrust_coefficient)).sqrt()
    }
}

impl Default for AirframeModel {
    fn default() -> Self {
        Self::x4()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn x4_numbers_match_the_notes() {
        let m = AirframeModel::x4();
        assert!((m.hover_speed() - 896.8).abs() < 0.1);
        assert!((m.steady_speed(0.22) - 1420.0).abs() < 5.0);
        let w = 1000.0;
        assert!((m.steady_speed(m.steady_torque(w)) - w).abs() < 1e-6);
    }
}
