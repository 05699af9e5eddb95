//! The plant's state, its time derivative and the inputs held over a step.

use super::WindCoupling;
use autopilot::hal::ROTOR_COUNT;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The integrated state of one vehicle (17 numbers) plus the wind offset of the last step.
///
/// A plain `Copy` value so that a step is a pure function of it and tests can build any
/// state they like.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Position of the centre of mass, world NED, m.
    pub position: Vector3<f64>,
    /// Velocity state, world NED, m/s. Under [`WindCoupling::VelocityOffset`] (the chapter's)
    /// it is the velocity relative to the air mass, the one drag acts on; under
    /// [`WindCoupling::AirRelative`] it is the ground velocity. Use
    /// [`PlantState::ground_velocity`] for what a sensor sees.
    pub velocity: Vector3<f64>,
    /// Attitude, body FRD to world NED, Hamilton.
    pub attitude: UnitQuaternion<f64>,
    /// Body angular rate ω, FRD, rad/s.
    pub body_rate: Vector3<f64>,
    /// Rotor speed magnitudes Ω_i, rad/s, PX4 quad-X order (each spins at spin_i·Ω_i·ẑ).
    pub rotor_speed: [f64; ROTOR_COUNT],
    /// World-frame offset between ground velocity and the velocity state, held from the
    /// last step's wind (the wind under velocity-offset coupling, zero under air-relative).
    /// Not integrated: it lets [`PlantState::ground_velocity`] answer without the wind.
    pub velocity_offset: Vector3<f64>,
}

impl PlantState {
    /// A vehicle at `position`, level, at rest, with every rotor at `rotor_speed`.
    pub fn at_rest(position: Vector3<f64>, rotor_speed: f64) -> Self {
        PlantState {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            body_rate: Vector3::zeros(),
            rotor_speed: [rotor_speed; ROTOR_COUNT],
            velocity_offset: Vector3::zeros(),
        }
    }

    /// Velocity over the ground ṗ, world NED, m/s: what GNSS and the EKF report.
    pub fn ground_velocity(&self) -> Vector3<f64> {
        self.velocity + self.velocity_offset
    }

    /// Altitude above the ground plane, m (−z in NED).
    pub fn altitude(&self) -> f64 {
        -self.position.z
    }

    /// Tilt: the angle between body z and world z, rad (0 level, π upside down).
    pub fn tilt(&self) -> f64 {
        let q = self.attitude.quaternion();
        // R₃₃ = 1 − 2(x² + y²) for a unit quaternion.
        let r33 = 1.0 - 2.0 * (q.i * q.i + q.j * q.j);
        r33.clamp(-1.0, 1.0).acos()
    }

    /// This state moved along `d` for `h` seconds (an RK4 stage): no renormalisation, so
    /// the stages see the unprojected quaternion and the method keeps its order.
    pub fn advanced(&self, d: &PlantDerivative, h: f64) -> PlantState {
        let mut rotor_speed = self.rotor_speed;
        for (w, wd) in rotor_speed.iter_mut().zip(d.rotor_speed.iter()) {
            *w += h * wd;
        }
        PlantState {
            position: self.position + d.position * h,
            velocity: self.velocity + d.velocity * h,
            attitude: UnitQuaternion::new_unchecked(self.attitude.quaternion() + d.attitude * h),
            body_rate: self.body_rate + d.body_rate * h,
            rotor_speed,
            velocity_offset: self.velocity_offset,
        }
    }
}

/// The time derivative of a [`PlantState`], plus the specific force the accelerometer reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantDerivative {
    /// ṗ: ground velocity, world NED, m/s.
    pub position: Vector3<f64>,
    /// v̇: acceleration of the velocity state, world NED, m/s².
    pub velocity: Vector3<f64>,
    /// q̇ = ½ q ⊗ (0, ω), on the raw quaternion coefficients.
    pub attitude: Quaternion<f64>,
    /// ω̇: body angular acceleration, FRD, rad/s².
    pub body_rate: Vector3<f64>,
    /// Ω̇_i: rotor accelerations (eq. 4), rad/s².
    pub rotor_speed: [f64; ROTOR_COUNT],
    /// Non-gravitational force per unit mass, body FRD, m/s² (thrust and drag, no ground
    /// reaction): a by-product the accelerometer model reads, not a state derivative.
    pub specific_force: Vector3<f64>,
}

impl PlantDerivative {
    /// The weighted sum `a·x + b·y`, for combining RK4 stages.
    pub fn combine(a: f64, x: &PlantDerivative, b: f64, y: &PlantDerivative) -> PlantDerivative {
        let mut rotor_speed = [0.0; ROTOR_COUNT];
        for (i, w) in rotor_speed.iter_mut().enumerate() {
            *w = a * x.rotor_speed[i] + b * y.rotor_speed[i];
        }
        PlantDerivative {
            position: x.position * a + y.position * b,
            velocity: x.velocity * a + y.velocity * b,
            attitude: x.attitude * a + y.attitude * b,
            body_rate: x.body_rate * a + y.body_rate * b,
            rotor_speed,
            specific_force: x.specific_force * a + y.specific_force * b,
        }
    }
}

/// What is held constant over one step (zero-order hold): motor torques after limits and
/// faults, per-rotor thrust scaling from faults, and the wind with its coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Applied motor torque of each rotor, N·m (already clipped and fault-scaled).
    pub torque: [f64; ROTOR_COUNT],
    /// Multiplier of each rotor's thrust coefficient (1 healthy, less after a thrust loss).
    pub thrust_scale: [f64; ROTOR_COUNT],
    /// Wind velocity, world NED, m/s.
    pub wind: Vector3<f64>,
    /// How the wind acts on the vehicle.
    pub coupling: WindCoupling,
}

impl Inputs {
    /// Healthy rotors at `torque`, no wind.
    pub fn calm(torque: [f64; ROTOR_COUNT]) -> Self {
        Inputs {
            torque,
            thrust_scale: [1.0; ROTOR_COUNT],
            wind: Vector3::zeros(),
            coupling: WindCoupling::VelocityOffset,
        }
    }
}
