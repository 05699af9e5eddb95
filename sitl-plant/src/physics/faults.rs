//! Actuator faults scheduled in time: what the chapter injects at t = 4 s, and more.

use autopilot::hal::{ROTOR_COUNT, TimeUs};
use serde::{Deserialize, Serialize};

/// What goes wrong with one rotor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FaultKind {
    /// The motor delivers only this fraction η of its (clipped) command: applied torque
    /// = η·τ_cmd. The chapter's fault is `TorqueEfficiency(0.5)`.
    TorqueEfficiency(f64),
    /// The motor stops driving (applied torque 0): the rotor freewheels down against its
    /// aerodynamic drag and friction, as after an ESC cut-out.
    MotorStop,
    /// The rotor makes only this fraction of its healthy thrust at a given speed (thrust
    /// coefficient c_rdf scaled), as with a damaged blade; its drag torque is unchanged.
    ThrustEfficiency(f64),
}

/// One fault on one rotor over a time window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fault {
    /// When the fault starts (inclusive).
    pub start: TimeUs,
    /// When it clears (exclusive); `None` lasts for ever.
    pub end: Option<TimeUs>,
    /// Rotor index, 0-based PX4 quad-X order (0 is PX4 rotor 1).
    pub rotor: usize,
    /// What happens.
    pub kind: FaultKind,
}

impl Fault {
    /// Whether the fault acts at `time`.
    pub fn active(&self, time: TimeUs) -> bool {
        time >= self.start && self.end.is_none_or(|e| time < e)
    }
}

/// Why a fault schedule was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FaultError {
    /// The rotor index is not one of the four.
    #[error("fault {index}: rotor {rotor} does not exist (rotors are 0..{ROTOR_COUNT})")]
    NoSuchRotor {
        /// Position of the fault in the list.
        index: usize,
        /// The offending rotor index.
        rotor: usize,
    },
    /// An efficiency outside [0, 1] or not finite.
    #[error("fault {index}: efficiency {value} is outside [0, 1]")]
    BadEfficiency {
        /// Position of the fault in the list.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The window ends before it starts.
    #[error("fault {index}: ends before it starts")]
    EndBeforeStart {
        /// Position of the fault in the list.
        index: usize,
    },
}

/// The per-rotor multipliers the faults active at one instant amount to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorEffects {
    /// Multiplier of each clipped motor torque command.
    pub torque_scale: [f64; ROTOR_COUNT],
    /// Multiplier of each rotor's thrust coefficient.
    pub thrust_scale: [f64; ROTOR_COUNT],
}

impl RotorEffects {
    /// No fault anywhere.
    pub const HEALTHY: RotorEffects = RotorEffects {
        torque_scale: [1.0; ROTOR_COUNT],
        thrust_scale: [1.0; ROTOR_COUNT],
    };
}

/// Every fault of a vehicle. Faults compose: any number, on any rotors, overlapping in time;
/// several on one rotor multiply.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FaultSchedule {
    faults: Vec<Fault>,
}

impl FaultSchedule {
    /// A schedule of `faults`, checked.
    ///
    /// # Panics
    /// If a fault is malformed (see [`FaultSchedule::try_new`], for faults from user input).
    pub fn new(faults: Vec<Fault>) -> Self {
        match Self::try_new(faults) {
            Ok(s) => s,
            Err(e) => panic!("invalid fault schedule: {e}"),
        }
    }

    /// A schedule of `faults`, or why one of them cannot happen.
    pub fn try_new(faults: Vec<Fault>) -> Result<Self, FaultError> {
        for (index, f) in faults.iter().enumerate() {
            if f.rotor >= ROTOR_COUNT {
                return Err(FaultError::NoSuchRotor {
                    index,
                    rotor: f.rotor,
                });
            }
            if let FaultKind::TorqueEfficiency(v) | FaultKind::ThrustEfficiency(v) = f.kind
                && !(0.0..=1.0).contains(&v)
            {
                return Err(FaultError::BadEfficiency { index, value: v });
            }
            if f.end.is_some_and(|e| e < f.start) {
                return Err(FaultError::EndBeforeStart { index });
            }
        }
        Ok(FaultSchedule { faults })
    }

    /// No faults.
    pub fn none() -> Self {
        FaultSchedule::default()
    }

    /// The scheduled faults.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// Adds a fault while running (e.g. MAV_CMD_INJECT_FAILURE arriving mid-flight); a
    /// malformed one is refused and the schedule left as it was.
    pub fn push(&mut self, fault: Fault) -> Result<(), FaultError> {
        let index = self.faults.len();
        let mut checked = Self::try_new(vec![fault]).map_err(|e| match e {
            FaultError::NoSuchRotor { rotor, .. } => FaultError::NoSuchRotor { index, rotor },
            FaultError::BadEfficiency { value, .. } => FaultError::BadEfficiency { index, value },
            FaultError::EndBeforeStart { .. } => FaultError::EndBeforeStart { index },
        })?;
        self.faults.append(&mut checked.faults);
        Ok(())
    }

    /// The combined effect of the faults active at `time`.
    pub fn effects(&self, time: TimeUs) -> RotorEffects {
        let mut e = RotorEffects::HEALTHY;
        for f in self.faults.iter().filter(|f| f.active(time)) {
            match f.kind {
                FaultKind::TorqueEfficiency(eta) => e.torque_scale[f.rotor] *= eta,
                FaultKind::MotorStop => e.torque_scale[f.rotor] = 0.0,
                FaultKind::ThrustEfficiency(s) => e.thrust_scale[f.rotor] *= s,
            }
        }
        e
    }
}
