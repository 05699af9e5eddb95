//! Per-vehicle step logs: the CSV ([`COLUMNS`], described in `docs/architecture.md`), or PX4's
//! ULog with the same numbers ([`UlogFiles`]), each written off the stepping thread.

pub use log_set::{LogFormat, LogSet, LogSettings};
use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
pub use ulog_files::UlogFiles;
pub use writer::RowText;
use writer::{BATCH, Target, Writer};

mod log_set;
pub mod ulog;
mod ulog_files;
mod writer;

/// Column names, in file order. The first 25 are the stable contract (world NED);
/// the rest are the controller's own view: commanded torques, the shaped reference it
/// actually tracked, the translation observer's auxiliary variable s and estimate v̂, the
/// learned rotor effectiveness, the wind acting on the vehicle, and the tilt.
pub const COLUMNS: [&str; 47] = [
    "t",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "qw",
    "qx",
    "qy",
    "qz",
    "p",
    "q",
    "r",
    "w1",
    "w2",
    "w3",
    "w4",
    "tau1",
    "tau2",
    "tau3",
    "tau4",
    "x_c",
    "y_c",
    "z_c",
    "tau_c1",
    "tau_c2",
    "tau_c3",
    "tau_c4",
    "x_r",
    "y_r",
    "z_r",
    "s_x",
    "s_y",
    "s_z",
    "vhat_x",
    "vhat_y",
    "vhat_z",
    "eta1",
    "eta2",
    "eta3",
    "eta4",
    "wind_n",
    "wind_e",
    "wind_d",
    "tilt_deg",
    "on_ground",
];

/// One row of [`COLUMNS`].
pub type Row = [f64; COLUMNS.len()];

/// Index of a column by name (panics on a typo: names are compile-time constants).
pub const fn col(name: &str) -> usize {
    let mut i = 0;
    while i < COLUMNS.len() {
        if str_eq(COLUMNS[i], name) {
            return i;
        }
        i += 1;
    }
    panic!("unknown column");
}

const fn str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// A CSV file of rows, numbers written with shortest round-trip precision.
///
/// Rows are only copied here; a writer thread shared by every log formats them (Żmij,
/// printed as `ryu` prints) and writes them in batches of 64 rows (`writer::BATCH`). With every
/// step of a swarm logged, text is the run's largest cost after the simulation itself
/// (≈ 820 bytes a row), and on its own thread it no longer holds the stepping back. A
/// write error is reported by a later [`CsvLog::write`] or by [`CsvLog::finish`].
pub struct CsvLog {
    target: Arc<Target>,
    writer: &'static Writer,
    batch: Vec<Row>,
    /// For the batches this thread formats itself when the writer is behind.
    text: RowText,
    finished: bool,
}

impl CsvLog {
    /// Creates `path` and writes the header.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut file = File::create(path)?;
        file.write_all(format!("{}\n", COLUMNS.join(",")).as_bytes())?;
        Ok(CsvLog {
            target: Target::new(file),
            writer: Writer::get()?,
            batch: Vec::with_capacity(BATCH),
            text: RowText::default(),
            finished: false,
        })
    }

    /// Appends one row.
    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        self.batch.push(*row);
        if self.batch.len() == BATCH {
            self.hand_over()?;
        }
        Ok(())
    }

    fn hand_over(&mut self) -> std::io::Result<()> {
        if let Some(e) = self.target.take_error() {
            return Err(e);
        }
        let rows = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
        self.writer.send(&self.target, rows, &mut self.text)
    }

    /// Writes everything handed over so far and reports the first error writing the file.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.finished = true;
        self.close()
    }

    fn close(&mut self) -> std::io::Result<()> {
        if !self.batch.is_empty() {
            self.hand_over()?;
        }
        self.writer.flush(&self.target)?;
        self.target.take_error().map_or(Ok(()), Err)
    }
}

impl Drop for CsvLog {
    /// Like a `BufWriter`, a log dropped without [`CsvLog::finish`] is still written out
    /// (errors then only go to the log as a warning).
    fn drop(&mut self) {
        if !self.finished
            && let Err(e) = self.close()
        {
            tracing::warn!("CSV log dropped unfinished: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contract_columns_come_first_in_order() {
        let head = "t,x,y,z,vx,vy,vz,qw,qx,qy,qz,p,q,r,w1,w2,w3,w4,tau1,tau2,tau3,tau4,x_c,y_c,z_c";
        assert_eq!(COLUMNS[..25].join(","), head);
        assert_eq!(col("z_c"), 24);
    }

    /// The text of a number is what `ryu` prints (the CSV contract since the first logs):
    /// shortest round-trip digits, `1e16` and `1e-7` style exponents, `NaN` for non-finite.
    #[test]
    fn numbers_print_exactly_as_ryu_prints_them() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            0.001,
            1e-7,
            -1.5e-5,
            1e15,
            1e16,
            -1.2345678901234568e17,
            9.81,
            896.8,
            0.1 + 0.2,
            5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
        ];
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push(f64::from_bits(x));
            values.push((x >> 11) as f64 / (1u64 << 53) as f64 * 10f64.powi((x % 40) as i32 - 20));
        }
        let (mut line, mut text, mut ryu) = (Vec::new(), RowText::default(), ryu::Buffer::new());
        for chunk in values.chunks(COLUMNS.len()) {
            let mut row = [f64::INFINITY; COLUMNS.len()];
            row[..chunk.len()].copy_from_slice(chunk);
            row[COLUMNS.len() - 1] = f64::NAN;
            line.clear();
            text.append(&mut line, &row);
            let want: Vec<String> = row
                .iter()
                .map(|&v| match v.is_finite() {
                    true => ryu.format_finite(v).to_owned(),
                    false => "NaN".to_owned(),
                })
                .collect();
            assert_eq!(std::str::from_utf8(&line).unwrap(), want.join(",") + "\n");
        }
    }

    /// A log whose disk is full says so (at the latest when finished): the run then ends
    /// with an error instead of leaving a short file behind silently.
    #[test]
    fn a_full_disk_is_reported() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            return;
        }
        let Ok(mut log) = CsvLog::create(full) else {
            return; // the header already failed: reported at creation
        };
        let row = [1.0; COLUMNS.len()];
        let mut failed = false;
        for _ in 0..10 * BATCH {
            failed |= log.write(&row).is_err();
        }
        assert!(failed || log.finish().is_err());
    }

    #[test]
    fn numbers_round_trip_exactly() {
        let dir = std::env::temp_dir().join(format!("x4-log-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("v.csv");
        let mut log = CsvLog::create(&path).unwrap();
        let mut row = [0.0; COLUMNS.len()];
        row[1] = 0.1 + 0.2;
        row[2] = -1.0e-300;
        row[3] = std::f64::consts::PI;
        log.write(&row).unwrap();
        log.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let line: Vec<f64> = text
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|s| s.parse().unwrap())
            .collect();
        assert_eq!(line[1], 0.1 + 0.2);
        assert_eq!(line[2], -1.0e-300);
        assert_eq!(line[3], std::f64::consts::PI);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
