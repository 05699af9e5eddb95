//! Writing one vehicle's log row (47 numbers) to its CSV file (shortest round-trip text) or
//! its ULog file (binary records): with every step of a large swarm logged, this is the
//! output cost per vehicle-step.
//!
//! `cargo bench -p sitl-plant --bench log_row`. `row_text` is the formatting alone (the
//! writer thread's work per row); `csv_row` goes through the real `CsvLog` to `/dev/null`,
//! so it times the whole pipeline at the rate the writer sustains (rows are handed over
//! faster than they can be formatted, so the logging thread waits or formats too).

use divan::{Bencher, black_box};
use sitl_plant::harness::log::{COLUMNS, CsvLog, Row, RowText, UlogFiles, ulog};

fn main() {
    divan::main();
}

/// A row of flight-like numbers: most carry 15–17 significant digits, as in a real log.
fn flight_row(k: usize) -> Row {
    let mut row = [0.0; COLUMNS.len()];
    for (i, x) in row.iter_mut().enumerate() {
        *x = ((k * 31 + i * 7) as f64 * 0.013).sin() * 10f64.powi(i as i32 % 4 - 1);
    }
    row[0] = k as f64 * 1e-3;
    row[COLUMNS.len() - 1] = 0.0;
    row
}

/// One row through `CsvLog::write`.
#[divan::bench]
fn csv_row(bencher: Bencher) {
    let mut log = CsvLog::create(std::path::Path::new("/dev/null")).expect("/dev/null");
    let rows: Vec<Row> = (0..1000).map(flight_row).collect();
    let mut k = 0;
    bencher.bench_local(move || {
        log.write(black_box(&rows[k % rows.len()]))
            .expect("writing to /dev/null");
        k += 1;
    });
}

/// One row formatted into a reused line buffer (`RowText::append`).
#[divan::bench]
fn row_text(bencher: Bencher) {
    let rows: Vec<Row> = (0..1000).map(flight_row).collect();
    let (mut text, mut line) = (RowText::default(), Vec::with_capacity(1 << 12));
    let mut k = 0;
    bencher.bench_local(move || {
        line.clear();
        text.append(&mut line, black_box(&rows[k % rows.len()]));
        k += 1;
        line.len()
    });
}

/// One row encoded as a ULog record (`ulog::append_row`), into a buffer in the cache.
#[divan::bench]
fn ulog_record(bencher: Bencher) {
    let rows: Vec<Row> = (0..1000).map(flight_row).collect();
    let mut bytes = Vec::with_capacity(1 << 12);
    let mut k = 0;
    bencher.bench_local(move || {
        bytes.clear();
        ulog::append_row(&mut bytes, black_box(&rows[k % rows.len()]));
        k += 1;
        bytes.len()
    });
}

/// One row of a 300-vehicle swarm through `UlogFiles::write` to `/dev/null` (what the
/// stepping thread pays with `--log-format ulog`, less the kernel's copy into the page
/// cache that a real file adds).
#[divan::bench]
fn ulog_swarm_row(bencher: Bencher) {
    let paths = vec![std::path::PathBuf::from("/dev/null"); 300];
    let mut logs = UlogFiles::create(&paths).expect("/dev/null");
    let rows: Vec<Row> = (0..1000).map(flight_row).collect();
    let mut k = 0;
    bencher.bench_local(move || {
        logs.write(k % 300, black_box(&rows[k % rows.len()]))
            .expect("writing to /dev/null");
        k += 1;
    });
}
