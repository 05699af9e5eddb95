//! The headless run's console: what a PX4 console would have shown of the flight, derived
//! from each step's reports on the stepping thread (take-offs and landings from the ground
//! contact, crashes, the scenario's motor failures starting and ending, the formation's
//! layout changes), as [`crate::console`] events stamped with simulation time. The run has
//! no autopilot modes or commands, so nothing else is there to tell.

use super::super::scenario::{FaultChoice, FaultConfig, Scenario};
use crate::console::{self, Watch};
use crate::physics::CrashRecord;
use autopilot::hal::TimeUs;
use tracing::Level;

/// What the console needs of one vehicle's step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Look {
    /// Resting on the ground at the step's start.
    pub(super) on_ground: bool,
    /// Its crash, once it has had one.
    pub(super) crash: Option<CrashRecord>,
}

/// The console's memory of the run.
pub(super) struct RunConsole {
    watches: Vec<Watch>,
    crashed: Vec<bool>,
    faults: Vec<(FaultConfig, u8)>,
    layouts: usize,
}

/// The system id `x4 sitl` gives vehicle `i`, so both consoles name a vehicle alike.
fn sysid(i: usize) -> u8 {
    (i + 1).min(254) as u8
}

impl RunConsole {
    pub(super) fn new(scenario: &Scenario) -> Self {
        RunConsole {
            watches: vec![Watch::default(); scenario.vehicles],
            crashed: vec![false; scenario.vehicles],
            faults: scenario.faults.iter().map(|&f| (f, 0)).collect(),
            layouts: 0,
        }
    }

    /// The events of step `time`, whose reports are `looks` (in vehicle order).
    pub(super) fn observe(&mut self, time: TimeUs, looks: &[Look]) {
        for (i, l) in looks.iter().enumerate() {
            let id = sysid(i);
            if let (Some(c), false) = (l.crash, self.crashed[i]) {
                self.crashed[i] = true;
                let text = format!(
                    "Crash: hit the ground at {:.1} m/s, tilted {:.0} deg",
                    c.speed,
                    c.tilt.to_degrees()
                );
                console::vehicle(Level::ERROR, id, c.time, &text, None);
            }
            let was_airborne = self.watches[i].airborne();
            self.watches[i].liftoff(id, time, !l.on_ground);
            if was_airborne && l.on_ground && !self.crashed[i] {
                console::vehicle(Level::INFO, id, time, "Landing detected", None);
            }
        }
        let t = console::seconds(time);
        for (f, state) in &mut self.faults {
            let id = sysid(f.vehicle);
            if *state == 0 && t >= f.start {
                *state = 1;
                let what = match f.kind {
                    FaultChoice::TorqueEfficiency => {
                        format!("torque at {:.0} %", 100.0 * f.factor.unwrap_or(1.0))
                    }
                    FaultChoice::MotorStop => "stopped".to_string(),
                    FaultChoice::ThrustLoss => {
                        format!("thrust at {:.0} %", 100.0 * f.factor.unwrap_or(1.0))
                    }
                };
                let text = format!("Failure injected: motor {} {what}", f.rotor);
                console::vehicle(Level::WARN, id, time, &text, None);
            }
            if *state == 1 && f.end.is_some_and(|end| t >= end) {
                *state = 2;
                let text = format!("Failure cleared: motor {}", f.rotor);
                console::vehicle(Level::INFO, id, time, &text, None);
            }
        }
    }

    /// The formation's layout changed at `time` (new leader, spacing, members), to
    /// `pairs` neighbour pairs; the first layout is the start, not a change.
    pub(super) fn layout(&mut self, time: TimeUs, pairs: usize) {
        self.layouts += 1;
        if self.layouts > 1 {
            let text = format!(
                "formation leader: layout change {}, {pairs} neighbour pairs",
                self.layouts - 1
            );
            console::leader(time, &text);
        }
    }
}
