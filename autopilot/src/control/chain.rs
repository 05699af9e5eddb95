//! The parts both controllers share: command shaping in front, allocation and rotor loop behind.
//!
//! Sharing them is what makes the SMDO/PID comparison fair: the same references, the same
//! desaturation and the same rotor-speed loop, so only the middle of the cascade differs.

use super::Setpoint;
use super::allocation::{Allocation, Allocator};
use super::geometry::{wrap_pi, yaw_of};
use super::model::AirframeModel;
use super::position_reference::{PositionReference, PositionShaper};
use super::rotor::RotorLoop;
use super::shaping::JerkLimitedAxis;
use super::tuning::Tuning;
use crate::hal::{MotorCommand, ROTOR_COUNT, SensorFrame};
use nalgebra::Vector3;

/// Position and yaw references built from the raw setpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaping {
    position: PositionShaper,
    yaw: JerkLimitedAxis,
}

impl Shaping {
    /// Starts the yaw reference at the measured heading.
    pub fn new(frame: &SensorFrame) -> Self {
        Shaping {
            position: PositionShaper::new(),
            yaw: JerkLimitedAxis::at(yaw_of(&frame.attitude)),
        }
    }

    /// The position reference and the yaw reference (angle, rate, acceleration) for this tick.
    pub fn update(
        &mut self,
        t: &Tuning,
        frame: &SensorFrame,
        sp: &Setpoint,
        dt: f64,
    ) -> (PositionReference, JerkLimitedAxis) {
        let r = self.position.update(
            &t.position_reference,
            sp,
            frame.position,
            frame.velocity,
            dt,
        );
        (r, self.steer_yaw(t, sp.yaw, dt))
    }

    /// Moves the yaw reference one tick towards heading `yaw` (rad) the short way round.
    pub fn steer_yaw(&mut self, t: &Tuning, yaw: f64, dt: f64) -> JerkLimitedAxis {
        self.yaw
            .step(&t.yaw_reference, wrap_pi(yaw - self.yaw.pos), 0.0, dt);
        self.yaw.pos = wrap_pi(self.yaw.pos);
        self.yaw
    }

    /// Sets the yaw reference where something else steered it (a body-rate reference), so
    /// the next heading command continues from there.
    pub fn set_yaw(&mut self, yaw: JerkLimitedAxis) {
        self.yaw = yaw;
    }

    /// Forgets the position command: the next [`Shaping::update`] starts its reference at
    /// the measured position and velocity again, as on the first tick (after a stretch
    /// flown on attitude, where the vehicle went wherever its thrust took it).
    pub fn restart_position(&mut self) {
        self.position = PositionShaper::new();
    }

    /// A position reference at the measured state, for the diagnostics of a tick that
    /// tracked no position.
    pub fn measured(frame: &SensorFrame) -> PositionReference {
        PositionReference {
            position: frame.position,
            velocity: frame.velocity,
            ..Default::default()
        }
    }
}

/// Allocation and the rotor-speed loop: thrust and torque demand → motor torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    allocator: Allocator,
    /// The rotor-speed loop (public for diagnostics).
    pub rotor: RotorLoop,
}

impl Actuation {
    /// Starts the rotor loop at the measured rotor speeds.
    pub fn new(t: &Tuning, model: &AirframeModel, frame: &SensorFrame) -> Self {
        Actuation {
            allocator: Allocator::new(model),
            rotor: RotorLoop::new(&t.rotor, &frame.rotor_speed),
        }
    }

    /// Allocates thrust `thrust` (N) and body torque `tau` (N·m), then runs the rotor loop.
    pub fn actuate(
        &mut self,
        t: &Tuning,
        model: &AirframeModel,
        thrust: f64,
        tau: &Vector3<f64>,
        omega: &[f64; ROTOR_COUNT],
        dt: f64,
    ) -> (Allocation, MotorCommand) {
        let bounds = self.rotor.speed_bounds(&t.rotor, model);
        let alloc = self.allocator.allocate(&t.allocation, thrust, tau, &bounds);
        let torque = self.rotor.command(&t.rotor, model, &alloc.speed, omega, dt);
        (alloc, MotorCommand { torque })
    }
}

/// Specific thrust the measured rotor speeds realise, world NED: (Σ bΩ²/m) along the thrust axis.
pub fn realised_specific_thrust(model: &AirframeModel, frame: &SensorFrame) -> Vector3<f64> {
    let t: f64 = frame
        .rotor_speed
        .iter()
        .map(|w| model.thrust_coefficient * w * w)
        .sum();
    super::geometry::thrust_axis(&frame.attitude) * (t / model.mass)
}
