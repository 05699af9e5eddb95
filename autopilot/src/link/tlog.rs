//! Telemetry logs in the `.tlog` format QGroundControl and MAVProxy write and pymavlink's
//! `mavlogdump.py` reads: each frame preceded by its wall-clock time as a big-endian u64 of
//! microseconds since the Unix epoch.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// An open telemetry log.
#[derive(Debug)]
pub struct Tlog {
    out: BufWriter<File>,
    last_flush: Instant,
    failed: bool,
}

impl Tlog {
    /// Creates (truncates) the log at `path`.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Ok(Tlog {
            out: BufWriter::new(File::create(path)?),
            last_flush: Instant::now(),
            failed: false,
        })
    }

    /// Appends `frames` (one or more whole MAVLink frames) stamped now. A write error stops
    /// the log (reported once) rather than the link.
    pub fn write(&mut self, frames: &[u8]) {
        if self.failed {
            return;
        }
        let us = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_micros() as u64);
        let r = self
            .out
            .write_all(&us.to_be_bytes())
            .and_then(|_| self.out.write_all(frames));
        if let Err(e) = r {
            tracing::warn!("telemetry log stopped: {e}");
            self.failed = true;
        }
    }

    /// Flushes at most once a second, so a killed process loses at most a second of log.
    pub fn maybe_flush(&mut self) {
        if self.last_flush.elapsed() > Duration::from_secs(1) {
            self.flush();
        }
    }

    /// Flushes now.
    pub fn flush(&mut self) {
        self.last_flush = Instant::now();
        if let Err(e) = self.out.flush()
            && !self.failed
        {
            tracing::warn!("telemetry log flush failed: {e}");
        }
    }
}
