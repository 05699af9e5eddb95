//! What goes into a flight log and when: a log opens when SDLOG_MODE says (at arming, by
//! default) and closes at disarming, and in between each topic is written at its interval
//! of simulated time. Pure: telemetry and its time in, bytes out; the caller owns the file.

use super::encoder;
use super::topics::{StatusTimes, TOPICS, Topic};
use crate::vehicle::{LandedState, TangentPlane, Telemetry};

/// PX4's SDLOG_MODE: when logs begin and end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogMode {
    /// -1: no logs.
    Disabled,
    /// 0: from arming to disarming (PX4's default).
    #[default]
    ArmToDisarm,
    /// 1: from boot to the first disarming, then arming to disarming.
    BootToDisarm,
    /// 2: from boot until the simulation stops.
    BootToShutdown,
}

impl LogMode {
    /// The mode of an SDLOG_MODE value; one out of range is the default.
    pub fn from_param(v: f64) -> LogMode {
        match v.round() as i64 {
            -1 => LogMode::Disabled,
            1 => LogMode::BootToDisarm,
            2 => LogMode::BootToShutdown,
            _ => LogMode::ArmToDisarm,
        }
    }
}

/// What one step of the recorder did to the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogEvent {
    /// Nothing opened or closed (bytes may still be waiting).
    None,
    /// A new log began: the waiting bytes start a new file.
    Started,
    /// The log ended with the waiting bytes: write them, then close the file.
    Stopped,
}

/// One vehicle's flight recorder.
#[derive(Debug, Clone)]
pub struct FlightRecorder {
    plane: TangentPlane,
    /// The bytes not yet taken by the caller.
    pending: Vec<u8>,
    /// Whether a log is open.
    open: bool,
    /// Whether a log from boot was begun already (it is only for the first).
    booted: bool,
    /// When each topic was last written, µs.
    last: [Option<u64>; TOPICS.len()],
    /// What vehicle_status last said: armed, mode, failsafe.
    said: Option<(bool, crate::vehicle::FlightMode, bool)>,
    times: StatusTimes,
    /// The previous step's arming and landed state, to see them change.
    seen: Option<(bool, bool, crate::vehicle::FlightMode)>,
    /// Console messages of this step given while no log was open: the log opening at this
    /// step begins with them (the arming message, say).
    held: Vec<u8>,
}

impl FlightRecorder {
    /// A recorder for a vehicle flying over `plane`.
    pub fn new(plane: TangentPlane) -> Self {
        FlightRecorder {
            plane,
            pending: Vec::new(),
            open: false,
            booted: false,
            last: [None; TOPICS.len()],
            said: None,
            times: StatusTimes::default(),
            seen: None,
            held: Vec::new(),
        }
    }

    /// Whether a log is being written.
    pub fn is_logging(&self) -> bool {
        self.open
    }

    /// The bytes written since the last call, taken.
    pub fn take(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.pending)
    }

    /// The bytes written since the last [`FlightRecorder::clear`].
    pub fn pending(&self) -> &[u8] {
        &self.pending
    }

    /// Forgets the waiting bytes (the caller has written them).
    pub fn clear(&mut self) {
        self.pending.clear();
    }

    /// Logs a console message (a STATUSTEXT) of severity `severity` (MAVLink's, which is
    /// syslog's: 0 emergency to 7 debug) at `time_us`, as PX4 logs its console messages. Give
    /// a step's messages before its [`FlightRecorder::record`].
    pub fn text(&mut self, time_us: u64, severity: u8, text: &str) {
        let level = b'0' + severity.min(7);
        let out = if self.open {
            &mut self.pending
        } else {
            &mut self.held
        };
        encoder::logged_string(out, level, time_us, text);
    }

    /// Feeds one step's telemetry under SDLOG_MODE `mode`.
    pub fn record(&mut self, t: &Telemetry, mode: LogMode) -> LogEvent {
        let held = std::mem::take(&mut self.held);
        self.track(t);
        let want = match mode {
            LogMode::Disabled => false,
            LogMode::ArmToDisarm => t.armed,
            LogMode::BootToDisarm => t.armed || (!self.booted && !self.open),
            LogMode::BootToShutdown => true,
        };
        if !self.open {
            if !want || (mode == LogMode::BootToDisarm && self.booted && !t.armed) {
                return LogEvent::None;
            }
            self.start(t);
            self.booted = true;
            self.pending.extend_from_slice(&held);
            self.write_due(t, true);
            return LogEvent::Started;
        }
        let disarmed = self.said.is_some_and(|(armed, _, _)| armed) && !t.armed;
        let stop = match mode {
            LogMode::Disabled => true,
            LogMode::ArmToDisarm => !t.armed,
            LogMode::BootToDisarm => disarmed,
            LogMode::BootToShutdown => false,
        };
        self.write_due(t, stop);
        if stop {
            self.open = false;
            return LogEvent::Stopped;
        }
        LogEvent::None
    }

    /// Keeps vehicle_status's times: arming, take-off, mode.
    fn track(&mut self, t: &Telemetry) {
        let now = t.time.0;
        let airborne = t.landed != LandedState::OnGround;
        match self.seen {
            None => {
                self.times.nav_state_us = now;
                if t.armed {
                    self.times.armed_us = now;
                }
            }
            Some((armed, was_airborne, mode)) => {
                if t.armed && !armed {
                    self.times.armed_us = now;
                }
                if !t.armed {
                    self.times.armed_us = 0;
                    self.times.takeoff_us = 0;
                }
                if airborne && !was_airborne {
                    self.times.takeoff_us = now;
                }
                if mode != t.mode {
                    self.times.nav_state_us = now;
                }
            }
        }
        self.seen = Some((t.armed, airborne, t.mode));
    }

    /// Begins a log: header, formats, information, subscriptions.
    fn start(&mut self, t: &Telemetry) {
        self.pending = encoder::header(t.time.0);
        let out = &mut self.pending;
        for topic in TOPICS {
            encoder::format(out, topic.name(), &topic.fields());
        }
        encoder::info_text(out, "sys_name", "x4-formation");
        encoder::info_text(out, "ver_sw", env!("CARGO_PKG_VERSION"));
        encoder::info_text(out, "ver_hw", "PX4_SITL");
        // UTC offset of the log's local times, s (PX4's `time_ref_utc`): they are UTC
        encoder::info(out, "int32_t time_ref_utc", &0i32.to_le_bytes());
        for topic in TOPICS {
            encoder::subscribe(out, 0, topic.msg_id(), topic.name());
        }
        self.open = true;
        self.last = [None; TOPICS.len()];
        self.said = None;
    }

    /// Writes every topic whose interval has passed (all of them with `all`), and
    /// vehicle_status also when what it says changed.
    fn write_due(&mut self, t: &Telemetry, all: bool) {
        let now = t.time.0;
        let says = (t.armed, t.mode, t.failsafe);
        for (topic, last) in TOPICS.iter().zip(self.last.iter_mut()) {
            let due = last.is_none_or(|l| now >= l + topic.interval_us());
            let changed = *topic == Topic::Status && self.said != Some(says);
            if (all || due || changed) && topic.has_data(t) {
                topic.write(&mut self.pending, t, &self.plane, &self.times);
                *last = Some(now);
            }
        }
        self.said = Some(says);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::TimeUs;
    use crate::link::ulog::sample_telemetry;

    fn fly(rec: &mut FlightRecorder, mode: LogMode, armed: &[bool]) -> Vec<LogEvent> {
        armed
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let mut t = sample_telemetry(*a);
                t.time = TimeUs(k as u64 * 1000);
                rec.record(&t, mode)
            })
            .collect()
    }

    #[test]
    fn a_log_runs_from_arming_to_disarming_by_default() {
        let mut rec = FlightRecorder::new(TangentPlane::default());
        let ev = fly(
            &mut rec,
            LogMode::ArmToDisarm,
            &[false, true, true, false, false],
        );
        use LogEvent::*;
        assert_eq!(ev, [None, Started, None, Stopped, None]);
        assert!(!rec.is_logging());
        assert_eq!(&rec.pending()[..4], b"ULog");
    }

    /// The messages of the arming step open the log; those while disarmed are not kept.
    #[test]
    fn console_messages_are_logged_strings() {
        let mut rec = FlightRecorder::new(TangentPlane::default());
        let mut t = sample_telemetry(false);
        rec.text(1, 6, "not logged");
        rec.record(&t, LogMode::ArmToDisarm);
        t.armed = true;
        rec.text(2, 6, "Armed by external command");
        assert_eq!(rec.record(&t, LogMode::ArmToDisarm), LogEvent::Started);
        rec.text(3, 4, "Disarmed");
        t.armed = false;
        assert_eq!(rec.record(&t, LogMode::ArmToDisarm), LogEvent::Stopped);
        let bytes = rec.pending();
        let find = |s: &[u8]| bytes.windows(s.len()).any(|w| w == s);
        assert!(find(b"6\x02\0\0\0\0\0\0\0Armed by external command"));
        assert!(find(b"4\x03\0\0\0\0\0\0\0Disarmed"));
        assert!(!find(b"not logged"));
    }

    #[test]
    fn boot_to_disarm_begins_at_once_and_then_logs_flights() {
        let mut rec = FlightRecorder::new(TangentPlane::default());
        let ev = fly(
            &mut rec,
            LogMode::BootToDisarm,
            &[false, false, true, false, false, true, false],
        );
        use LogEvent::*;
        assert_eq!(ev, [Started, None, None, Stopped, None, Started, Stopped]);
    }

    #[test]
    fn disabled_logs_nothing_and_boot_to_shutdown_never_stops() {
        let mut rec = FlightRecorder::new(TangentPlane::default());
        let ev = fly(&mut rec, LogMode::Disabled, &[false, true, false]);
        assert!(ev.iter().all(|e| *e == LogEvent::None));
        assert!(rec.pending().is_empty());
        let ev = fly(&mut rec, LogMode::BootToShutdown, &[false, true, false]);
        assert_eq!(ev, [LogEvent::Started, LogEvent::None, LogEvent::None]);
        assert_eq!(LogMode::from_param(-1.0), LogMode::Disabled);
        assert_eq!(LogMode::from_param(7.0), LogMode::ArmToDisarm);
        assert_eq!(LogMode::from_param(f64::NAN), LogMode::ArmToDisarm);
    }

    /// Each topic keeps its interval of simulated time: one second of 1 kHz steps holds
    /// 100 attitudes and 2 or 3 statuses (the changes at arming and disarming as well).
    #[test]
    fn topics_are_written_at_their_rates() {
        let mut rec = FlightRecorder::new(TangentPlane::default());
        let mut armed = vec![true; 1000];
        armed.push(false);
        fly(&mut rec, LogMode::ArmToDisarm, &armed);
        let log = crate::link::ulog::parse(rec.pending()).expect("the log parses");
        let count = |id: Topic| log.data.iter().filter(|(m, _)| *m == id.msg_id()).count();
        assert_eq!(count(Topic::Attitude), 101);
        assert_eq!(count(Topic::LocalPosition), 101);
        assert_eq!(count(Topic::ActuatorOutputs), 11);
        assert_eq!(count(Topic::Status), 3);
    }
}
