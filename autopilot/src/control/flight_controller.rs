//! The one type the harness drives: either controller behind the same call.

use super::diagnostics::ControllerDiagnostics;
use super::model::AirframeModel;
use super::pid::PidController;
use super::smdo_controller::SmdoController;
use super::target::ControlTarget;
use super::tuning::Tuning;
use crate::hal::{MotorCommand, SensorFrame};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The raw command a vehicle is asked to follow, world NED; any shaping happens inside.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Setpoint {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Velocity feed-forward, m/s (zero for a plain position command).
    pub velocity: Vector3<f64>,
    /// Acceleration feed-forward, m/s².
    pub acceleration: Vector3<f64>,
    /// Heading, rad (angle of body x about world z from north).
    pub yaw: f64,
}

impl Setpoint {
    /// Hold `position` with heading `yaw`, no feed-forward.
    pub fn hold(position: Vector3<f64>, yaw: f64) -> Self {
        Setpoint {
            position,
            yaw,
            ..Default::default()
        }
    }
}

/// Which controller flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The chapter's SMDO cascade.
    #[default]
    Smdo,
    /// The PX4-style PID baseline (its gains are `Tuning::pid`).
    Pid,
}

/// A flight controller of either kind (an enum, so no dynamic dispatch in the 1 kHz loop).
#[derive(Debug, Clone, PartialEq)]
pub enum FlightController {
    /// The SMDO cascade.
    Smdo(Box<SmdoController>),
    /// The PID baseline.
    Pid(Box<PidController>),
}

impl FlightController {
    /// A controller of `kind` for `model` with `tuning`, to be called every `dt_s` seconds.
    pub fn new(kind: ControllerKind, model: &AirframeModel, tuning: &Tuning, dt_s: f64) -> Self {
        match kind {
            ControllerKind::Smdo => {
                FlightController::Smdo(Box::new(SmdoController::new(model, tuning, dt_s)))
            }
            ControllerKind::Pid => {
                FlightController::Pid(Box::new(PidController::new(model, tuning, dt_s)))
            }
        }
    }

    /// Which kind this is.
    pub fn kind(&self) -> ControllerKind {
        match self {
            FlightController::Smdo(_) => ControllerKind::Smdo,
            FlightController::Pid(_) => ControllerKind::Pid,
        }
    }

    /// One control tick: the motor torques for this sensor frame and setpoint. Pure: the same
    /// sequence of frames and setpoints always gives the same commands.
    pub fn update(&mut self, frame: &SensorFrame, setpoint: &Setpoint) -> MotorCommand {
        match self {
            FlightController::Smdo(c) => c.update(frame, setpoint),
            FlightController::Pid(c) => c.update(frame, setpoint),
        }
    }

    /// One control tick on any [`ControlTarget`]: a trajectory as [`FlightController::update`]
    /// flies it, or an attitude (or body rates) and a collective thrust entering below the
    /// translation loop (PX4's offboard attitude setpoints, Stabilized flight). Switching
    /// between the two is bumpless: a trajectory after an attitude command starts its
    /// reference at the measured state.
    pub fn track(&mut self, frame: &SensorFrame, target: &ControlTarget) -> MotorCommand {
        match self {
            FlightController::Smdo(c) => c.track(frame, target),
            FlightController::Pid(c) => c.track(frame, target),
        }
    }

    /// What the last tick did inside (commanded torques, observers, γ, η, the tracked reference).
    pub fn diagnostics(&self) -> &ControllerDiagnostics {
        match self {
            FlightController::Smdo(c) => c.diagnostics(),
            FlightController::Pid(c) => c.diagnostics(),
        }
    }
}
