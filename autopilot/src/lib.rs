//! Flight code of an X-4 quadrotor: everything that would fly on the real vehicle.
//!
//! The crate never sees the simulator. Its only contact with the world is [`hal`]: a
//! [`hal::SensorFrame`] in, a [`hal::MotorCommand`] out, and the time as a count of
//! microseconds. Control code is pure and deterministic: no clock, no socket, no
//! unseeded randomness.
//!
//! What it holds: the SMDO cascade and a PX4-style PID baseline ([`control`]), formation
//! geometry, strategies and plans ([`formation`]), PX4's flight modes, arming, failsafes,
//! parameters and missions around the controller ([`vehicle`]), and, behind the default-on
//! `link` feature, the vehicle's PX4-compatible MAVLink endpoint (`link`). Without default
//! features it builds with neither tokio nor the MAVLink crate.
//!
//! Running the SMDO on a plant of your own: every 1 ms, your sensors in, motor torques out.
//!
//! ```
//! use autopilot::control::{AirframeModel, ControllerKind, FlightController, Setpoint, Tuning};
//! use autopilot::hal::{SensorFrame, TimeUs};
//! use nalgebra::Vector3;
//!
//! let model = AirframeModel::x4();
//! let mut controller =
//!     FlightController::new(ControllerKind::Smdo, &model, &Tuning::default(), 1e-3);
//! // your plant's sensor frame (here: at rest on the ground, 9.81 m/s² of gravity)
//! let frame = SensorFrame::at_rest(TimeUs::ZERO, Vector3::zeros(), 9.81);
//! // hold 2 m above the start (NED: z is down), heading north
//! let command = controller.update(&frame, &Setpoint::hold(Vector3::new(0.0, 0.0, -2.0), 0.0));
//! // drive the four motors with these torques, N·m
//! assert!(command.torque.iter().all(|t| t.is_finite() && *t >= 0.0));
//! ```
//!
//! Planning a formation for N vehicles: the chapter's triangle (d = 3 m, followers 1 m
//! above), grown into rows for a larger swarm, each vehicle's reference from the fixes.
//!
//! ```
//! use autopilot::formation::{
//!     Formation, FormationGeometry, FormationPlan, LeaderPath, SlotIndex, StartSchedule,
//!     VehicleFix,
//! };
//! use nalgebra::Vector3;
//!
//! let n = 6;
//! let geometry = FormationGeometry::default();
//! let starts = FormationPlan::ground_starts(&geometry, Vector3::zeros(), n);
//! let path = LeaderPath::Hover { origin: [0.0, 0.0, 0.0], altitude: 3.0, climb_time: 4.0 };
//! let plan = FormationPlan::simple(geometry, path, StartSchedule::default(), starts.clone());
//! let mut formation = Formation::new(plan);
//! let mut fixes: Vec<VehicleFix> = starts
//!     .iter()
//!     .map(|&position| VehicleFix { position, velocity: Vector3::zeros() })
//!     .collect();
//! let mut references = Vec::new();
//! for k in 0..=300 {
//!     // at 10 Hz for 30 s; here each vehicle flies its reference perfectly
//!     formation.commands(k as f64 * 0.1, &fixes, &mut references);
//!     for (fix, r) in fixes.iter_mut().zip(&references) {
//!         *fix = VehicleFix { position: r.position, velocity: r.velocity };
//!     }
//! }
//! assert_eq!(references.len(), n);
//! // every vehicle flies its slot, offset from the leader's reference
//! for (i, r) in references.iter().enumerate() {
//!     let slot = geometry.slot_offset(SlotIndex::of_vehicle(i));
//!     let off = (r.position - references[0].position - slot).norm();
//!     assert!(off < 1e-6, "vehicle {i} is {off} m off its slot");
//! }
//! ```

pub mod control;
pub mod formation;
pub mod hal;
#[cfg(feature = "link")]
pub mod link;
pub mod vehicle;
