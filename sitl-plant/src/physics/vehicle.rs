//! One simulated X-4: the model, its state, its faults and the ground, stepped together.

use super::ground::{self, Contact, CrashRecord};
use super::{FaultSchedule, Inputs, PlantModel, PlantState, VehicleParams, WindCoupling};
use autopilot::hal::{MotorCommand, ROTOR_COUNT, TimeUs};
use nalgebra::Vector3;

/// A vehicle of the simulated world: what the harness steps once per tick.
///
/// Each step holds the motor command and the wind (zero-order hold), clips the command to
/// the motor limits, applies the faults active at the step's start, integrates one RK4
/// step and lets the ground act.
#[derive(Debug, Clone)]
pub struct SimVehicle {
    model: PlantModel,
    state: PlantState,
    faults: FaultSchedule,
    inputs: Inputs,
    on_ground: bool,
    crash: Option<CrashRecord>,
    time: TimeUs,
}

impl SimVehicle {
    /// A vehicle with `params` at rest, level, at `position` (NED; z = 0 is on the ground),
    /// every rotor turning at `rotor_speed` rad/s (e.g. `params.hover_rotor_speed()`).
    ///
    /// # Panics
    /// If `params` fail [`VehicleParams::validate`] (load user files with
    /// [`VehicleParams::from_toml_file`], which reports why instead).
    pub fn new(params: VehicleParams, position: Vector3<f64>, rotor_speed: f64) -> Self {
        if let Err(e) = params.validate() {
            panic!("invalid vehicle parameters: {e}");
        }
        Self::from_state(params, PlantState::at_rest(position, rotor_speed))
    }

    /// A vehicle with `params` in an arbitrary `state` (on the ground if z ≥ 0).
    ///
    /// # Panics
    /// If `params` fail [`VehicleParams::validate`].
    pub fn from_state(params: VehicleParams, state: PlantState) -> Self {
        if let Err(e) = params.validate() {
            panic!("invalid vehicle parameters: {e}");
        }
        let hold = params.holding_torque(0.0);
        SimVehicle {
            model: PlantModel::new(params),
            state,
            faults: FaultSchedule::none(),
            inputs: Inputs::calm([hold; ROTOR_COUNT]),
            on_ground: state.position.z >= 0.0,
            crash: None,
            time: TimeUs::ZERO,
        }
    }

    /// Replaces the fault schedule (at any time; it is read at the start of each step).
    pub fn set_faults(&mut self, faults: FaultSchedule) {
        self.faults = faults;
    }

    /// The fault schedule, to add faults while running.
    pub fn faults_mut(&mut self) -> &mut FaultSchedule {
        &mut self.faults
    }

    /// Advances by `dt` seconds from `time` (the start of the step) holding `command` and the
    /// world-frame `wind`, coupled as `coupling`.
    pub fn step(
        &mut self,
        command: &MotorCommand,
        wind: Vector3<f64>,
        coupling: WindCoupling,
        time: TimeUs,
        dt: f64,
    ) {
        let p = self.model.params();
        let effects = self.faults.effects(time);
        let mut torque = [0.0; ROTOR_COUNT];
        for (i, t) in torque.iter_mut().enumerate() {
            let clipped = command.torque[i].clamp(p.torque_min, p.torque_max);
            // A NaN command (a controller bug) means the ESC sees garbage: treat as off.
            let clipped = if clipped.is_nan() { 0.0 } else { clipped };
            *t = effects.torque_scale[i] * clipped;
        }
        self.inputs = Inputs {
            torque,
            thrust_scale: effects.thrust_scale,
            wind,
            coupling,
        };
        let offset = match coupling {
            WindCoupling::VelocityOffset => wind,
            WindCoupling::AirRelative => Vector3::zeros(),
        };
        let mut prev = self.state;
        if self.on_ground {
            // At rest the ground velocity is zero whatever the wind does.
            prev.velocity = -offset;
        }
        prev.velocity_offset = offset;
        let mut next = self.model.rk4_step(&prev, &self.inputs, dt);
        self.time = time + TimeUs::from_secs_f64(dt);
        match ground::resolve(&prev, &mut next, self.on_ground) {
            Contact::Airborne => self.on_ground = false,
            Contact::Resting => {}
            Contact::Touchdown { speed, tilt, crash } => {
                self.on_ground = true;
                if crash && self.crash.is_none() {
                    self.crash = Some(CrashRecord {
                        time: self.time,
                        speed,
                        tilt,
                    });
                }
            }
        }
        self.state = next;
    }

    /// The state after the last step.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// Overwrites the state (scenario set-up, tests); ground contact is re-evaluated.
    pub fn set_state(&mut self, state: PlantState) {
        self.on_ground = state.position.z >= 0.0;
        self.state = state;
    }

    /// The parameters of this vehicle.
    pub fn params(&self) -> &VehicleParams {
        self.model.params()
    }

    /// The model (parameters with precomputed constants).
    pub fn model(&self) -> &PlantModel {
        &self.model
    }

    /// The motor torques actually applied in the last step, after clipping and faults, N·m
    /// (the CSV's `tau` columns).
    pub fn applied_torque(&self) -> [f64; ROTOR_COUNT] {
        self.inputs.torque
    }

    /// The inputs held over the last step.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }

    /// Whether the vehicle rests on the ground.
    pub fn on_ground(&self) -> bool {
        self.on_ground
    }

    /// The first crash, if the vehicle has had one.
    pub fn crash(&self) -> Option<&CrashRecord> {
        self.crash.as_ref()
    }

    /// The end time of the last step.
    pub fn time(&self) -> TimeUs {
        self.time
    }

    /// What an ideal accelerometer reads now: specific force in body FRD, m/s². On the
    /// ground the ground reaction balances the rest, so it reads −g along world z
    /// ((0, 0, −g) when level); in the air, thrust plus drag over mass. A velocity-offset
    /// wind drifts the vehicle kinematically and exerts no force, so its own rate of change
    /// is not felt here (as in the chapter's model, where it is an offset on ṗ).
    pub fn specific_force(&self) -> Vector3<f64> {
        if self.on_ground {
            let g = Vector3::new(0.0, 0.0, -self.model.params().gravity);
            return self.state.attitude.inverse_transform_vector(&g);
        }
        self.model
            .derivative(&self.state, &self.inputs)
            .specific_force
    }
}
