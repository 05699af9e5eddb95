//! Every vehicle's log of a run, in the format the user chose (`x4 sim --log-format`).

use super::{CsvLog, Row, UlogFiles};
use serde::Serialize;
use std::io;
use std::path::{Path, PathBuf};

/// The file format of the per-vehicle logs; also the choices of `x4 sim --log-format`
/// (`csv`, `ulog`), whose `--help` lines are the `help` strings below.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum LogFormat {
    /// The CSV (`vehicle-<i>.csv`, columns [`COLUMNS`](super::COLUMNS)): a header line, then a line
    /// per row, numbers in their shortest round-trip form.
    #[default]
    #[cfg_attr(
        feature = "clap",
        value(help = "Text, one line per step, numbers with round-trip precision")
    )]
    Csv,
    /// PX4's ULog (`vehicle-<i>.ulg`): one `vehicle_step` record per row, the numbers as
    /// `float`s like PX4's topics; a quarter of the bytes and nothing to format, so every
    /// step of a swarm can be logged.
    #[cfg_attr(
        feature = "clap",
        value(
            help = "PX4's ULog: one `vehicle_step` record per step (pyulog, PlotJuggler, Flight Review)"
        )
    )]
    Ulog,
}

impl LogFormat {
    /// The extension a log of this format is named with, as PX4 names its logs `.ulg`.
    pub fn extension(self) -> &'static str {
        match self {
            LogFormat::Csv => "csv",
            LogFormat::Ulog => "ulg",
        }
    }

    /// Vehicle `vehicle`'s log in `dir`: `vehicle-<i>.csv` or `vehicle-<i>.ulg`.
    pub fn path(self, dir: &Path, vehicle: usize) -> PathBuf {
        dir.join(format!("vehicle-{vehicle}.{}", self.extension()))
    }
}

/// How a run's per-vehicle logs were written (`summary.json`'s `log`), so a summary says
/// which files sit beside it and how densely they sample the flight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LogSettings {
    /// The format of the logs; `None` (null) when the run wrote none (`x4 sim --seeds`, the
    /// sweep, a library caller's own sink). Filled in by the caller that writes them, as the
    /// loop only hands rows to a sink.
    pub format: Option<LogFormat>,
    /// Rows went to the output every `every`-th step (`--log-every`; 1: every step).
    pub every: usize,
}

/// The logs of every vehicle of a run.
pub enum LogSet {
    /// One CSV per vehicle.
    Csv(Vec<CsvLog>),
    /// One ULog per vehicle, behind one writer.
    Ulog(UlogFiles),
}

impl LogSet {
    /// Creates the logs of `vehicles` vehicles in `dir` (see [`LogFormat::path`]).
    pub fn create(dir: &Path, vehicles: usize, format: LogFormat) -> io::Result<Self> {
        let paths: Vec<PathBuf> = (0..vehicles).map(|i| format.path(dir, i)).collect();
        match format {
            LogFormat::Csv => paths
                .iter()
                .map(|p| {
                    CsvLog::create(p)
                        .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", p.display())))
                })
                .collect::<io::Result<_>>()
                .map(LogSet::Csv),
            LogFormat::Ulog => UlogFiles::create(&paths).map(LogSet::Ulog),
        }
    }

    /// Appends `row` to vehicle `vehicle`'s log.
    pub fn write(&mut self, vehicle: usize, row: &Row) -> io::Result<()> {
        match self {
            LogSet::Csv(logs) => match logs.get_mut(vehicle) {
                Some(log) => log.write(row),
                None => Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("vehicle {vehicle} has no CSV log"),
                )),
            },
            LogSet::Ulog(files) => files.write(vehicle, row),
        }
    }

    /// Writes everything out and reports the first error writing any log.
    pub fn finish(self) -> io::Result<()> {
        match self {
            LogSet::Csv(logs) => logs.into_iter().try_for_each(CsvLog::finish),
            LogSet::Ulog(files) => files.finish(),
        }
    }
}
