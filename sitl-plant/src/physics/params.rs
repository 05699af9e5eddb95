//! The vehicle's physical constants: an X-4 Flyer set as the default (its sources in
//! `docs/architecture.md`).

use autopilot::hal::{ROTOR_COUNT, RotorGeometry, px4_quad_x};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// The airframe inertia matrix about the centre of mass, body FRD, kg·m².
///
/// The off-diagonal fields are the *matrix entries* (so a product of inertia ∫xz dm enters
/// as `ixz = −∫xz dm`): what is written here is exactly what multiplies ω, with no sign
/// convention to get wrong. They default to zero (a symmetric frame); a non-zero `ixz`
/// exercises the full-matrix path of the rotational dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Inertia {
    /// Roll moment of inertia I_xx, kg·m².
    pub ixx: f64,
    /// Pitch moment of inertia I_yy, kg·m².
    pub iyy: f64,
    /// Yaw moment of inertia I_zz, kg·m².
    pub izz: f64,
    /// Matrix entry I_xy (= I_yx), kg·m².
    pub ixy: f64,
    /// Matrix entry I_xz (= I_zx), kg·m².
    pub ixz: f64,
    /// Matrix entry I_yz (= I_zy), kg·m².
    pub iyz: f64,
}

impl Default for Inertia {
    /// Pounds et al. 2010: diag(0.0820, 0.0845, 0.1377).
    fn default() -> Self {
        Inertia {
            ixx: 0.0820,
            iyy: 0.0845,
            izz: 0.1377,
            ixy: 0.0,
            ixz: 0.0,
            iyz: 0.0,
        }
    }
}

impl Inertia {
    /// The symmetric 3×3 matrix these entries describe.
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.ixx, self.ixy, self.ixz, //
            self.ixy, self.iyy, self.iyz, //
            self.ixz, self.iyz, self.izz,
        )
    }
}

/// Everything physical about one X-4: mass, inertia, rotors, motors, drag, environment.
///
/// The defaults are an X-4 Flyer set (mass and inertia from Pounds et al. 2010, rotor aerodynamics
/// from the Robotics Toolbox X-4 model, the motor and drag values sized from first principles), so
/// a vehicle file need only name what it changes. Field names are the TOML keys; unknown keys are
/// rejected so a misspelt override cannot be silently ignored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Total mass m, kg.
    pub mass: f64,
    /// Airframe inertia about the centre of mass, body FRD.
    pub inertia: Inertia,
    /// Distance from the centre of mass to each rotor hub, m (PX4 quad X, 45° arms).
    pub arm_length: f64,
    /// Hub height along body z (FRD: negative is above the centre of mass), m.
    pub hub_height: f64,
    /// Air density ρ, kg/m³.
    pub air_density: f64,
    /// Rotor radius, m. Only the thrust and drag coefficients enter the dynamics; the radius
    /// is kept so a file states a physically complete rotor and validation can reject a
    /// rotor of no size.
    pub rotor_radius: f64,
    /// Rotor thrust coefficient c_rdf, m⁴: thrust F = (ρ/2)·c_rdf·Ω|Ω| (the chapter's
    /// symbol list calls it a drag-torque coefficient in m⁵).
    pub thrust_coefficient: f64,
    /// Rotor drag-torque coefficient c_rdt, m⁵: aerodynamic torque (ρ/2)·c_rdt·Ω|Ω| (eq. 4).
    pub rotor_drag_coefficient: f64,
    /// Rotor plus motor-bell inertia about the spin axis j_z, kg·m².
    pub rotor_inertia: f64,
    /// Viscous friction on the rotor axle c_v, N·m·s.
    pub viscous_friction: f64,
    /// Lowest motor torque the ESC can apply, N·m (0: no active braking).
    pub torque_min: f64,
    /// Highest motor torque, N·m: sets the thrust-to-weight ratio (2.5 for the default).
    pub torque_max: f64,
    /// Airframe drag areas C_ADF along body x, y, z, m²: drag −(ρ/2)·C_ADF ⊙ v|v|.
    pub drag_area: [f64; 3],
    /// Airframe drag-torque coefficients C_ADT about body x, y, z, m⁵: −(ρ/2)·C_ADT ⊙ ω|ω|.
    pub drag_torque_coefficient: [f64; 3],
    /// Gravitational acceleration g, m/s² (along +z in NED).
    pub gravity: f64,
}

impl Default for VehicleParams {
    /// The X-4 Flyer set.
    fn default() -> Self {
        VehicleParams {
            mass: 4.34,
            inertia: Inertia::default(),
            arm_length: 0.315,
            hub_height: 0.0,
            air_density: 1.184,
            rotor_radius: 0.165,
            thrust_coefficient: 2.2354e-5,
            rotor_drag_coefficient: 1.8070e-7,
            rotor_inertia: 1.0e-4,
            viscous_friction: 3.0e-6,
            torque_min: 0.0,
            torque_max: 0.22,
            drag_area: [0.05, 0.05, 0.10],
            drag_torque_coefficient: [2.0e-4, 2.0e-4, 3.0e-4],
            gravity: 9.81,
        }
    }
}

impl VehicleParams {
    /// Thrust constant b = (ρ/2)·c_rdf, N·s²: thrust per rotor is b·Ω|Ω| (1.3234e-5 for X-4).
    pub fn thrust_constant(&self) -> f64 {
        0.5 * self.air_density * self.thrust_coefficient
    }

    /// Rotor drag-torque constant k = (ρ/2)·c_rdt, N·m·s² (1.0697e-7 for X-4).
    pub fn drag_torque_constant(&self) -> f64 {
        0.5 * self.air_density * self.rotor_drag_coefficient
    }

    /// Rotor speed at which four equal rotors carry the weight: √(mg/4b), rad/s (896.8).
    pub fn hover_rotor_speed(&self) -> f64 {
        (self.mass * self.gravity / (ROTOR_COUNT as f64 * self.thrust_constant())).sqrt()
    }

    /// Motor torque that holds rotor speed `omega` steady (eq. 4 with Ω̇ = 0), N·m.
    pub fn holding_torque(&self, omega: f64) -> f64 {
        self.drag_torque_constant() * omega * omega.abs() + self.viscous_friction * omega
    }

    /// Motor torque that holds the hover rotor speed, N·m (0.0887 for X-4).
    pub fn hover_torque(&self) -> f64 {
        self.holding_torque(self.hover_rotor_speed())
    }

    /// The motors' shaft power at hover, W (318 for X-4): what the flight pack feeds.
    pub fn hover_shaft_power(&self) -> f64 {
        ROTOR_COUNT as f64 * self.hover_torque() * self.hover_rotor_speed()
    }

    /// Steady rotor speed under a constant non-negative motor torque `tau` (eq. 4 solved for
    /// Ω̇ = 0: kΩ² + c_vΩ = τ), rad/s.
    pub fn steady_rotor_speed(&self, tau: f64) -> f64 {
        let k = self.drag_torque_constant();
        let c = self.viscous_friction;
        if k == 0.0 {
            return tau / c;
        }
        // The root of kΩ² + cΩ − τ = 0 written without cancellation.
        2.0 * tau / (c + (c * c + 4.0 * k * tau).sqrt())
    }

    /// The rotors in PX4 quad-X order with this arm and hub height (autopilot::hal's layout).
    pub fn rotors(&self) -> [RotorGeometry; ROTOR_COUNT] {
        px4_quad_x(self.arm_length, self.hub_height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_constants_of_the_x4() {
        let p = VehicleParams::default();
        assert!((p.thrust_constant() - 1.3234e-5).abs() < 1e-9);
        assert!((p.drag_torque_constant() - 1.0697e-7).abs() < 1e-11);
        assert!((p.hover_rotor_speed() - 896.8).abs() < 0.05);
        assert!((p.hover_torque() - 0.0887).abs() < 5e-5);
        let w = p.steady_rotor_speed(p.hover_torque());
        assert!((w - p.hover_rotor_speed()).abs() < 1e-9);
    }
}
