//! PX4's ULog format for the step log (`x4 sim --log-format ulog`): the same rows as the
//! CSV, as binary records that PX4's own tools read (pyulog, `ulog2csv`, PlotJuggler,
//! Flight Review).
//!
//! A row of text is ≈ 820 bytes and ≈ 1.2 µs to format, more than the vehicle step it
//! describes; a ULog record is 197 bytes, encoded in ≈ 10 ns, so every step of a swarm can
//! be logged without the log costing more than the flight. As in PX4's own topics, the
//! numbers are `float` (a position keeps 7 significant digits: 0.1 mm at 1 km) and `t`
//! becomes ULog's `timestamp` in whole microseconds; the CSV is the log with every digit.
//!
//! The file is the ULog header, the definitions (flag bits, one format, information
//! messages) and one subscription, then one data message per row. Format:
//! <https://docs.px4.io/main/en/dev_log/ulog_file_format.html>.

use super::{COLUMNS, Row};
use autopilot::link::ulog::encoder::{header, info_text, message, subscribe};

/// The ULog message every row is written as; its fields are [`COLUMNS`] with `t` as
/// `timestamp`.
pub const MESSAGE: &str = "vehicle_step";

/// The message id of [`MESSAGE`]'s subscription (the file has only this one).
const MSG_ID: u16 = 0;

/// Bytes of one data message: 3 of message header, 2 of message id, the 8-byte timestamp
/// and a 4-byte `float` for each column after `t`.
pub const RECORD_BYTES: usize = 3 + 2 + 8 + 4 * (COLUMNS.len() - 1);

/// The information messages of every log: who wrote it, as PX4's `sys_name` and `ver_sw`.
const INFO: [(&str, &str); 2] = [
    ("sys_name", "x4-formation"),
    ("ver_sw", env!("CARGO_PKG_VERSION")),
];

/// The file up to the first data message: header, definitions (flag bits, the format of
/// [`MESSAGE`], information messages) and the subscription to [`MESSAGE`].
pub fn definitions() -> Vec<u8> {
    // the log starts at t = 0; flag bits: no compatible or incompatible flags
    let mut out = header(0);
    let mut format = format!("{MESSAGE}:uint64_t timestamp;");
    for name in &COLUMNS[1..] {
        format.push_str("float ");
        format.push_str(name);
        format.push(';');
    }
    message(&mut out, b'F', format.as_bytes());
    for (key, value) in INFO {
        info_text(&mut out, key, value);
    }
    subscribe(&mut out, 0, MSG_ID, MESSAGE);
    out
}

/// Appends `row` as one data message of [`MESSAGE`]: `t` in whole microseconds, then the
/// other columns rounded to `f32`, little-endian.
pub fn append_row(out: &mut Vec<u8>, row: &Row) {
    let mut record = [0u8; RECORD_BYTES];
    let (head, numbers) = record.split_at_mut(13);
    head[..2].copy_from_slice(&((RECORD_BYTES - 3) as u16).to_le_bytes());
    head[2] = b'D';
    head[3..5].copy_from_slice(&MSG_ID.to_le_bytes());
    head[5..].copy_from_slice(&timestamp_us(row[0]).to_le_bytes());
    for (bytes, x) in numbers.chunks_exact_mut(4).zip(&row[1..]) {
        bytes.copy_from_slice(&(*x as f32).to_le_bytes());
    }
    out.extend_from_slice(&record);
}

/// Simulated time `t` (s) as ULog's timestamp: whole microseconds (a 1 kHz step is 1000);
/// a time that is negative or not a number is 0.
pub fn timestamp_us(t: f64) -> u64 {
    (t * 1e6).round().max(0.0) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header is PX4's: magic, version 1, then a flag-bits message right after it, at
    /// the fixed offset 16 that readers look for.
    #[test]
    fn the_file_starts_as_px4_writes_it() {
        let d = definitions();
        assert_eq!(&d[..7], b"ULog\x01\x12\x35");
        assert_eq!(d[7], 1);
        assert_eq!(&d[16..19], &[40, 0, b'B']);
        let text = String::from_utf8_lossy(&d);
        assert!(text.contains("vehicle_step:uint64_t timestamp;float x;float y;"));
        assert!(text.contains("float on_ground;"));
        assert!(text.contains("\u{11}char[12] sys_namex4-formation"));
    }

    /// A record is its fixed size and carries every number, rounded to `f32`.
    #[test]
    fn a_record_carries_the_row_as_floats() {
        let mut row = [0.0; COLUMNS.len()];
        row[0] = 4.001;
        row[1] = 0.1 + 0.2;
        row[2] = f64::NAN;
        row[COLUMNS.len() - 1] = 1.0;
        let mut out = Vec::new();
        append_row(&mut out, &row);
        assert_eq!(out.len(), RECORD_BYTES);
        assert_eq!(
            u16::from_le_bytes([out[0], out[1]]) as usize,
            RECORD_BYTES - 3
        );
        assert_eq!(out[2], b'D');
        assert_eq!(
            u64::from_le_bytes(out[5..13].try_into().unwrap()),
            4_001_000
        );
        let x = f32::from_le_bytes(out[13..17].try_into().unwrap());
        assert_eq!(x, 0.3f32);
        assert!(f32::from_le_bytes(out[17..21].try_into().unwrap()).is_nan());
        let last = f32::from_le_bytes(out[RECORD_BYTES - 4..].try_into().unwrap());
        assert_eq!(last, 1.0);
    }

    #[test]
    fn time_becomes_whole_microseconds() {
        assert_eq!(timestamp_us(0.0), 0);
        assert_eq!(timestamp_us(12.345), 12_345_000);
        assert_eq!(timestamp_us(1e-3 * 7.0), 7000);
        assert_eq!(timestamp_us(-1.0), 0);
        assert_eq!(timestamp_us(f64::NAN), 0);
    }
}
