//! Per-vehicle step logs: the CSV contract of DESIGN.md §3 and an in-memory copy for figures.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// Column names, in file order. The first 25 are the contract of DESIGN.md §3 (world NED);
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

/// A buffered CSV file of rows, numbers written with shortest round-trip precision.
///
/// Rows are formatted straight into one reused line buffer and written to a 256 KiB
/// buffer: numbers never need CSV quoting, so going through a general CSV writer (which
/// scans every field for quotes) only costs time, and with every step of a swarm logged
/// this is the run's largest cost after the simulation itself.
pub struct CsvLog {
    out: BufWriter<File>,
    line: Vec<u8>,
    buf: ryu::Buffer,
}

impl CsvLog {
    /// Creates `path` and writes the header.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = BufWriter::with_capacity(1 << 18, File::create(path)?);
        out.write_all(COLUMNS.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(CsvLog {
            out,
            line: Vec::with_capacity(COLUMNS.len() * 24),
            buf: ryu::Buffer::new(),
        })
    }

    /// Appends one row.
    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        self.line.clear();
        for (i, &x) in row.iter().enumerate() {
            if i > 0 {
                self.line.push(b',');
            }
            let s = if x.is_finite() {
                self.buf.format_finite(x)
            } else {
                "NaN"
            };
            self.line.extend_from_slice(s.as_bytes());
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    /// Flushes everything to disk.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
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
