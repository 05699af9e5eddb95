//! The chapter's X-4 model (eqs. 2–5 with its misprints corrected, as listed in
//! `docs/architecture.md`), integrated with RK4,
//! with the ground, wind, faults and sensors around it.
//!
//! Conventions: world NED, body FRD, SI, `f64`; the attitude is a Hamilton
//! unit quaternion from body to world; rotors in PX4 quad-X order with the spin convention
//! of [`autopilot::hal::px4_quad_x`]. Everything is deterministic: randomness comes only
//! from generators seeded by (seed, vehicle index).
//!
//! ```
//! use sitl_plant::physics::{SimVehicle, VehicleParams, WindCoupling, WindField};
//! use autopilot::hal::{MotorCommand, TimeUs};
//! use nalgebra::Vector3;
//!
//! let params = VehicleParams::default();
//! let hover = params.hover_torque();
//! let mut v = SimVehicle::new(params, Vector3::new(0.0, 0.0, -2.0), params.hover_rotor_speed());
//! let mut wind = WindField::calm();
//! let cmd = MotorCommand { torque: [hover; 4] };
//! let dt = 1e-3;
//! for k in 0..1000u64 {
//!     let t = TimeUs(k * 1000);
//!     let w = wind.step(t, dt, v.state());
//!     v.step(&cmd, w, WindCoupling::VelocityOffset, t, dt);
//! }
//! assert!((v.state().position.z + 2.0).abs() < 1e-9);
//! ```

mod battery;
mod faults;
pub mod ground;
mod model;
mod params;
mod params_file;
mod rk4;
mod seeding;
mod sensor_failures;
mod sensors;
mod state;
pub mod turbulence;
mod vehicle;
mod wind;

pub use battery::{Battery, BatteryParams, DrainSpeedUp, cell_open_circuit_voltage};
pub use faults::{Fault, FaultError, FaultKind, FaultSchedule, RotorEffects};
pub use ground::CrashRecord;
pub use model::{PlantModel, derivative, rotation_matrix};
pub use params::{Inertia, VehicleParams};
pub use params_file::ParamsError;
pub use rk4::{DEFAULT_DT, rk4_step};
pub use seeding::{RandomUse, seeded_rng};
pub use sensor_failures::{SensorFailures, SensorUnit};
pub use sensors::{RotorChannel, SensorModel, Sensors, VectorChannel};
pub use state::{Inputs, PlantDerivative, PlantState};
pub use turbulence::{
    DrydenScales, DrydenStream, FrozenField, Turbulence, TurbulenceIntensity, TurbulenceModel,
};
pub use vehicle::SimVehicle;
pub use wind::{GustPulse, SURFACE_LAYER_DEPTH, WindCoupling, WindField, surface_layer_scale};
