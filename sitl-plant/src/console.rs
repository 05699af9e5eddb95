//! The console: what a PX4 SITL console shows (arming, mode changes, take-off and landing,
//! mission progress, refusals, failsafes, crashes, the formation leader's decisions), as
//! `tracing` events a host emits for its vehicles.
//!
//! The flight code stays pure: a [`Vehicle`](autopilot::vehicle::Vehicle) only queues
//! `VehicleEvent`s, and the host that drains them (the SITL world, the headless run) turns
//! them into events here, stamped with simulation time, never wall time. Every event carries
//! the fields `sysid` (the MAVLink system id of the vehicle it is about) and `t` (simulation
//! seconds), and its level follows PX4's console: a status text of severity emergency is an
//! ERROR, critical, error and warning are WARNs (PX4 prints `mavlink_log_critical` as a
//! warning, and refusals are errors on the link but warnings on its console), info an INFO.
//!
//! Events about vehicles use the target [`VEHICLE`], the formation leader's [`LEADER`]; a
//! filter can pick them by target. With the `console` feature, the `layer` module formats
//! them as PX4-like lines or as JSON lines.

use autopilot::hal::TimeUs;
use autopilot::vehicle::{FlightMode, Severity, Telemetry};
use tracing::Level;

#[cfg(feature = "console")]
pub mod layer;

/// Target of the events about one vehicle.
pub const VEHICLE: &str = "x4::vehicle";
/// Target of the formation leader's events.
pub const LEADER: &str = "x4::leader";

/// Simulation seconds as the events' `t` field: microseconds divided (not multiplied by
/// 1e-6), so a time of 12.345 s is the double nearest 12.345 and prints as such.
pub fn seconds(t: TimeUs) -> f64 {
    t.0 as f64 / 1e6
}

/// The console level of a status text of `severity` (see the module's documentation).
pub fn level_of(severity: Severity) -> Level {
    match severity {
        Severity::Emergency => Level::ERROR,
        Severity::Critical | Severity::Error | Severity::Warning => Level::WARN,
        Severity::Info => Level::INFO,
    }
}

/// Emits one event at a level chosen at run time (`tracing`'s macros want it constant).
macro_rules! event_at {
    ($level:expr, $($rest:tt)+) => {
        match $level {
            Level::ERROR => tracing::error!($($rest)+),
            Level::WARN => tracing::warn!($($rest)+),
            Level::INFO => tracing::info!($($rest)+),
            Level::DEBUG => tracing::debug!($($rest)+),
            _ => tracing::trace!($($rest)+),
        }
    };
}

/// One console line about vehicle `sysid` at `t`; `by` names who asked for it (a command's
/// sender, `vehicle` for the vehicle's own decisions), when known.
pub fn vehicle(level: Level, sysid: u8, t: TimeUs, text: &str, by: Option<&str>) {
    let (sysid, t) = (u64::from(sysid), seconds(t));
    event_at!(level, target: "x4::vehicle", sysid, t, by, "{text}");
}

/// One console line of the formation leader at leader time `t` (simulation time inside
/// `x4 sitl`): its engage, reassignments, joins and leaves, refusals it met. The leader's
/// own shell emits its report lines the same way.
pub fn leader(t: TimeUs, text: &str) {
    x4_leader::console::report_event(t, text);
}

/// What the host saw of one vehicle at its last look: the state whose changes become
/// console lines that no status text carries (mode changes, take-off detected, failsafe
/// flag).
#[derive(Debug, Clone, PartialEq)]
pub struct Watch {
    mode: FlightMode,
    airborne: bool,
    failsafe: bool,
    /// The last status text shown, its level and when, and how many repeats of it were
    /// held back since.
    last: Option<(String, Level, TimeUs)>,
    held: u64,
}

/// How long the same status text of one vehicle is shown only once, s of simulation time:
/// a script streaming refused setpoints at 100 Hz gets one WARN a second, not a hundred
/// (and a console nobody reads fills no pipe that would stall the physics).
pub const REPEAT_WINDOW: f64 = 1.0;

impl Default for Watch {
    /// A vehicle as it boots: on the ground in Hold, no failsafe.
    fn default() -> Self {
        Watch {
            mode: FlightMode::Hold,
            airborne: false,
            failsafe: false,
            last: None,
            held: 0,
        }
    }
}

impl Watch {
    /// Shows status text `text` of vehicle `sysid` at `level`, unless it repeats the last
    /// one within [`REPEAT_WINDOW`]; a repeat shown after the window says how many were held
    /// back (`repeats`), and so does a line for the held text before a different one.
    pub fn status(&mut self, level: Level, sysid: u8, t: TimeUs, text: &str, by: Option<&str>) {
        if let Some((last, last_level, at)) = &self.last {
            if last == text && seconds(t) - seconds(*at) < REPEAT_WINDOW {
                self.held += 1;
                return;
            }
            if last != text && self.held > 0 {
                let note = format!("{last} (repeated {} more times)", self.held);
                vehicle(*last_level, sysid, t, &note, None);
                self.held = 0;
            }
        }
        if self.held > 0 {
            let (sysid, secs, repeats) = (u64::from(sysid), seconds(t), self.held);
            event_at!(level, target: "x4::vehicle", sysid, t = secs, by, repeats, "{text}");
        } else {
            vehicle(level, sysid, t, text, by);
        }
        self.held = 0;
        self.last = Some((text.to_owned(), level, t));
    }

    /// Reports the mode change from the last look to `mode`, asked by `by`.
    pub fn mode(&mut self, sysid: u8, t: TimeUs, mode: FlightMode, by: &str) {
        if mode != self.mode {
            let text = format!("Mode changed to {} (was {})", mode.name(), self.mode.name());
            vehicle(Level::INFO, sysid, t, &text, Some(by));
            self.mode = mode;
        }
    }

    /// Reports what changed in `tel` since the last look: the mode (the vehicle's own
    /// decision: a failsafe, a take-off or mission done), the failsafe flag, and, from
    /// `airborne` (the airframe off the ground, as PX4's land detector sees it), the
    /// take-off.
    pub fn telemetry(&mut self, tel: &Telemetry, airborne: bool) {
        let (sysid, t) = (tel.system_id, tel.time);
        self.mode(sysid, t, tel.mode, "vehicle");
        if tel.failsafe != self.failsafe {
            self.failsafe = tel.failsafe;
            if tel.failsafe {
                let text = format!("Failsafe activated: {}", tel.mode.name());
                vehicle(Level::WARN, sysid, t, &text, None);
            } else {
                vehicle(Level::INFO, sysid, t, "Failsafe cleared", None);
            }
        }
        self.liftoff(sysid, t, airborne && tel.armed);
    }

    /// Whether the last look saw the airframe off the ground.
    pub fn airborne(&self) -> bool {
        self.airborne
    }

    /// Reports a take-off when `airborne` turns true (the landing is the vehicle's own
    /// "Landing detected").
    pub fn liftoff(&mut self, sysid: u8, t: TimeUs, airborne: bool) {
        if airborne && !self.airborne {
            vehicle(Level::INFO, sysid, t, "Takeoff detected", None);
        }
        self.airborne = airborne;
    }
}
