//! Flight control: the chapter's three nested sliding-mode loops driven by sliding-mode
//! disturbance observers (SMDO), and a PX4-style PID baseline on the same lower layers.
//!
//! ```text
//! Setpoint ─▶ position/yaw shaping ─▶ translation SMDO (γ) ─▶ thrust-direction reference
//!          ─▶ attitude SMDO + inverse dynamics (τ_d) ─▶ X allocation ─▶ rotor-speed SMDO ─▶ MotorCommand
//! ```
//! An attitude (or body-rate) command with a collective thrust ([`ControlTarget::Attitude`])
//! enters at the thrust-direction reference instead, its thrust going straight to allocation.
//! Every observer is closed with the control actually realised (measured rotor speeds, the torque
//! actually commanded), which is the anti-windup the cascade needs; every reference is jerk-limited
//! because the rotors' slew rate is the airframe's binding limit (see [`shaping`]).
//! Control code is pure and deterministic: no clock, no I/O, no randomness.

pub mod allocation;
pub mod attitude;
pub mod attitude_reference;
pub mod chain;
pub mod desaturation;
pub mod diagnostics;
mod flight_controller;
pub mod geometry;
pub mod integrator;
pub mod memo;
pub mod model;
pub mod pid;
mod pid_tuning;
pub mod poles;
pub mod position_reference;
pub mod rate_reference;
pub mod rotor;
pub mod shaping;
pub mod smdo;
pub mod smdo_controller;
mod target;
pub mod translation;
mod tuning;

pub use diagnostics::{ControllerDiagnostics, ObserverRotors, ObserverVector};
pub use flight_controller::{ControllerKind, FlightController, Setpoint};
pub use model::AirframeModel;
pub use pid::PidController;
pub use pid_tuning::{PidTuning, RateOutput};
pub use poles::{LoopGains, PolePattern};
pub use smdo_controller::SmdoController;
pub use target::{AttitudeCommand, ControlTarget, Orientation, collective_max, hover_thrust};
pub use tuning::Tuning;
