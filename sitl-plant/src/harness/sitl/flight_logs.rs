//! Every vehicle's flight logs on disk: the host's side of the vehicle's flight recorder.
//! The recorder decides what goes in a log and when ([`FlightRecorder`], from the telemetry
//! and its simulated time alone); here the bytes go into `<folder>/<date>/<time>.ulg`, the
//! UTC wall-clock date and time the log began, as PX4 SITL names its logs.
//!
//! A log is written through a buffer and flushed when it closes (disarming), so the file a
//! ground station downloads afterwards is the whole flight. A file that cannot be written
//! ends that log with a console warning; the flight goes on.

use autopilot::link::log_transfer::log_path;
use autopilot::link::ulog::{FlightRecorder, LogEvent, LogMode};
use autopilot::vehicle::{TangentPlane, Telemetry};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Buffer of an open log: a few seconds of flight per write.
const BUFFER: usize = 64 << 10;

/// One vehicle's recorder and the file of its open log.
struct VehicleLog {
    folder: PathBuf,
    recorder: FlightRecorder,
    file: Option<(PathBuf, BufWriter<File>)>,
}

/// The flight logs of every vehicle of a world.
pub struct FlightLogs {
    vehicles: Vec<VehicleLog>,
}

/// The UTC wall clock, s since 1970 (the log's name; never its contents).
fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

fn create(path: &Path) -> std::io::Result<BufWriter<File>> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    Ok(BufWriter::with_capacity(BUFFER, File::create(path)?))
}

impl FlightLogs {
    /// Vehicle `i` logs into `folders[i]` (created with its first log).
    pub fn new(folders: Vec<PathBuf>, plane: TangentPlane) -> Self {
        FlightLogs {
            vehicles: folders
                .into_iter()
                .map(|folder| VehicleLog {
                    folder,
                    recorder: FlightRecorder::new(plane),
                    file: None,
                })
                .collect(),
        }
    }

    /// Logs a console message of vehicle `i` (MAVLink severity) at `time_us`; a step's
    /// messages go before its [`FlightLogs::record`].
    pub fn text(&mut self, i: usize, time_us: u64, severity: u8, text: &str) {
        if let Some(v) = self.vehicles.get_mut(i) {
            v.recorder.text(time_us, severity, text);
        }
    }

    /// Feeds vehicle `i`'s telemetry of this step under SDLOG_MODE `mode`; what a PX4
    /// console says of a log opened or closed (or of one that could not be written).
    pub fn record(&mut self, i: usize, t: &Telemetry, mode: LogMode) -> Option<String> {
        let v = self.vehicles.get_mut(i)?;
        let event = v.recorder.record(t, mode);
        let mut note = None;
        if event == LogEvent::Started {
            let path = log_path(&v.folder, unix_now());
            match create(&path) {
                Ok(w) => {
                    note = Some(format!("[logger] Opened full log file: {}", path.display()));
                    v.file = Some((path, w));
                }
                Err(e) => note = Some(format!("[logger] {}: {e}", path.display())),
            }
        }
        if let Some((path, w)) = &mut v.file
            && let Err(e) = w.write_all(v.recorder.pending())
        {
            note = Some(format!("[logger] {}: {e}; log closed", path.display()));
            v.file = None;
        }
        v.recorder.clear();
        if event == LogEvent::Stopped
            && let Some((path, mut w)) = v.file.take()
        {
            note = Some(match w.flush() {
                Ok(()) => format!("[logger] Closed log file: {}", path.display()),
                Err(e) => format!("[logger] {}: {e}", path.display()),
            });
        }
        note
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::hal::TimeUs;
    use autopilot::link::ulog::parse;

    /// Arm, a second of steps, disarm: one file in a date folder, whole and readable.
    #[test]
    fn a_flight_is_one_file_in_a_date_folder() {
        let root = std::env::temp_dir().join(format!("x4-flight-logs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let mut logs = FlightLogs::new(vec![root.clone()], TangentPlane::default());
        let mut world = super::super::SitlWorld::new(&super::super::SitlOptions {
            vehicles: 1,
            ..Default::default()
        });
        let mut t = world.initial_telemetry()[0];
        let mut notes = Vec::new();
        for k in 0..1200u64 {
            t.time = TimeUs(k * 1000);
            t.armed = (100..1100).contains(&k);
            notes.extend(logs.record(0, &t, LogMode::ArmToDisarm));
        }
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(notes[0].starts_with("[logger] Opened full log file: "));
        let day = std::fs::read_dir(&root)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        let file = std::fs::read_dir(&day)
            .unwrap()
            .next()
            .unwrap()
            .unwrap()
            .path();
        assert!(file.to_string_lossy().ends_with(".ulg"));
        let log = parse(&std::fs::read(&file).unwrap()).unwrap();
        assert_eq!(log.start_us, 100_000);
        assert!(log.formats.contains_key("vehicle_local_position"));
        assert!(log.data.len() > 300);
        let _ = std::fs::remove_dir_all(&root);
    }
}
