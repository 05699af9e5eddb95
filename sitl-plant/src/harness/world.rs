//! One simulated vehicle's world: its airframe, its sensors and the wind it meets.
//!
//! The headless run loop and the SITL loop both step vehicles through this, so a vehicle
//! behaves the same whether its commands come from a scenario or over MAVLink.

use super::scenario::{Scenario, SensorChoice, TurbulenceChoice};
use crate::physics::{
    Battery, BatteryParams, FaultSchedule, PlantState, SensorModel, Sensors, SimVehicle,
    Turbulence, TurbulenceIntensity, WindCoupling, WindField,
};
use autopilot::hal::{MotorCommand, SensorFrame, TimeUs};
use nalgebra::Vector3;

/// The plant side of one vehicle.
#[derive(Debug, Clone)]
pub struct SimAgent {
    /// The airframe and its state.
    pub body: SimVehicle,
    /// Its sensors.
    pub sensors: Sensors,
    /// The wind it flies in (its own copy: an independent stream is seeded per vehicle, and
    /// the shared field is drawn alike in every vehicle's copy from the run's seed).
    pub wind: WindField,
    /// How the wind acts on it.
    pub coupling: WindCoupling,
    /// Its flight pack, drained by the motors.
    pub battery: Battery,
}

/// What happened during one step of one vehicle, for logs and metrics.
#[derive(Debug, Clone, Copy)]
pub struct StepOutcome {
    /// The state at the start of the step.
    pub state: PlantState,
    /// Whether it rested on the ground at the start of the step.
    pub grounded: bool,
    /// The wind during the step, NED, m/s.
    pub wind: Vector3<f64>,
    /// The torques the motors applied during the step (after limits and faults), N·m.
    pub applied: [f64; 4],
}

impl SimAgent {
    /// Vehicle `index` of `scenario`, resting at `start`, rotors at hover speed, its faults,
    /// wind and sensor noise seeded by `seed`.
    pub fn new(scenario: &Scenario, index: usize, start: Vector3<f64>, seed: u64) -> Self {
        let mut body = SimVehicle::new(
            scenario.vehicle,
            start,
            scenario.vehicle.hover_rotor_speed(),
        );
        body.set_faults(FaultSchedule::new(
            scenario
                .faults
                .iter()
                .filter(|f| f.vehicle == index)
                .map(|f| f.fault())
                .collect(),
        ));
        let model = match scenario.sensors {
            SensorChoice::Ideal => SensorModel::ideal(),
            SensorChoice::Typical => SensorModel::typical(),
        };
        let mut wind = WindField::steady(Vector3::from(scenario.wind.steady));
        wind.gusts = scenario.wind.gusts.iter().map(|g| g.pulse()).collect();
        if let Some(level) = scenario.wind.turbulence {
            wind.turbulence = Some(Turbulence::of_model(
                scenario.wind.turbulence_model(),
                intensity(level),
                seed,
                index,
                body.state().altitude(),
            ));
        }
        SimAgent {
            body,
            sensors: Sensors::new(model, seed, index),
            wind,
            coupling: scenario.wind.coupling.into(),
            battery: Battery::full(
                BatteryParams::default(),
                scenario.vehicle.hover_shaft_power(),
            ),
        }
    }

    /// The sensor frame the autopilot reads at `time`.
    pub fn sense(&mut self, time: TimeUs) -> SensorFrame {
        SensorFrame {
            power: Some(self.battery.reading()),
            ..self.sensors.sample(time, &self.body)
        }
    }

    /// Integrates one step of `dt` s from `time` holding `motor`.
    pub fn step(&mut self, motor: &MotorCommand, time: TimeUs, dt: f64) -> StepOutcome {
        let state = *self.body.state();
        let grounded = self.body.on_ground();
        let wind = self.wind.step(time, dt, &state);
        self.body.step(motor, wind, self.coupling, time, dt);
        let applied = self.body.applied_torque();
        let spin = self.body.state().rotor_speed;
        let shaft_power: f64 = applied.iter().zip(spin).map(|(t, w)| t * w).sum();
        self.battery.step(shaft_power, dt);
        StepOutcome {
            state,
            grounded,
            wind,
            applied,
        }
    }
}

fn intensity(level: TurbulenceChoice) -> TurbulenceIntensity {
    match level {
        TurbulenceChoice::Light => TurbulenceIntensity::Light,
        TurbulenceChoice::Moderate => TurbulenceIntensity::Moderate,
        TurbulenceChoice::Severe => TurbulenceIntensity::Severe,
    }
}
