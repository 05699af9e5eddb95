//! MAV_CMD_INJECT_FAILURE, as PX4's SITL takes it: only with SYS_FAILURE_EN set, and only
//! the failures the plant simulates. The vehicle passes the failure to its host (the plant)
//! and is not otherwise told of it: it meets the fault in its sensors like a real autopilot.

use crate::vehicle::command::{HostRequest, Response, Severity};
use crate::vehicle::state::Vehicle;

/// FAILURE_UNIT_SYSTEM_MOTOR.
const FAILURE_UNIT_MOTOR: u16 = 101;

/// The sensors the plant can switch off, by FAILURE_UNIT_SENSOR_* (0 gyro … 4 GPS).
const SENSOR_UNITS: [&str; 5] = ["gyro", "accel", "mag", "baro", "GPS"];

/// What is simulated, for the refusals.
const SIMULATED: &str = "simulated: sensors 0 gyro, 1 accel, 2 mag, 3 baro, 4 GPS with types 0 ok, 1 off; motors 101 with types 0 ok, 1 off, 5 slow";

impl Vehicle {
    /// Failure `kind` (FAILURE_TYPE) of `instance` of `unit` (FAILURE_UNIT).
    pub(super) fn inject_failure(&mut self, unit: u16, kind: u16, instance: u16) -> Response {
        if !self.settings.failure_injection {
            return Response::Denied("Failure injection disabled: set SYS_FAILURE_EN to 1".into());
        }
        let what = if let Some(name) = SENSOR_UNITS.get(usize::from(unit)) {
            // one of each sensor: instance 0 (all) or 1
            if kind > 1 || instance > 1 {
                return Response::Unsupported(format!(
                    "Failure type {kind} instance {instance} of {name} not {SIMULATED}; instances 0-1"
                ));
            }
            let state = if kind == 0 { "ok" } else { "off" };
            format!("{name} {state}")
        } else if unit == FAILURE_UNIT_MOTOR {
            if !matches!(kind, 0 | 1 | 5) || instance > 4 {
                return Response::Unsupported(format!(
                    "Motor failure type {kind} instance {instance} not {SIMULATED}; instances 0-4"
                ));
            }
            format!("motor {instance} type {kind}")
        } else {
            return Response::Unsupported(format!("Failure unit {unit} not {SIMULATED}"));
        };
        self.host(HostRequest::InjectFailure {
            unit,
            kind,
            instance,
        });
        self.say(Severity::Warning, format!("Failure injected: {what}"));
        Response::Accepted
    }
}
