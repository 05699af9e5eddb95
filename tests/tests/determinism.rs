//! The same scenario and seed give the same trajectory, bit for bit; another seed does not.

use sitl_plant::harness::log::CsvLog;
use sitl_plant::harness::log::Row;
use sitl_plant::harness::scenario::{SensorChoice, TurbulenceChoice};
use sitl_plant::harness::{MemorySink, NoClock, RowSink, RunOptions, Scenario, builtin, run};

struct CsvSink(Vec<CsvLog>);

impl RowSink for CsvSink {
    fn row(&mut self, vehicle: usize, row: &Row) -> std::io::Result<()> {
        self.0[vehicle].write(row)
    }
}

/// `paper` shortened to 3 s, with turbulence and sensor noise so the seed matters.
fn noisy_paper() -> Scenario {
    let mut s = builtin("paper", None).unwrap();
    s.duration = 3.0;
    s.wind.turbulence = Some(TurbulenceChoice::Light);
    s.sensors = SensorChoice::Typical;
    s
}

fn csv_bytes(s: &Scenario, seed: u64, tag: &str) -> Vec<Vec<u8>> {
    let dir = std::env::temp_dir().join(format!("x4-determinism-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let paths: Vec<_> = (0..s.vehicles)
        .map(|i| dir.join(format!("vehicle-{i}.csv")))
        .collect();
    let mut sink = CsvSink(paths.iter().map(|p| CsvLog::create(p).unwrap()).collect());
    let opts = RunOptions {
        seed,
        ..RunOptions::default()
    };
    run(s, &opts, &mut sink, &NoClock).unwrap();
    for log in sink.0 {
        log.finish().unwrap();
    }
    let bytes = paths.iter().map(|p| std::fs::read(p).unwrap()).collect();
    std::fs::remove_dir_all(&dir).unwrap();
    bytes
}

#[test]
fn same_scenario_and_seed_give_byte_identical_csvs() {
    let s = noisy_paper();
    let a = csv_bytes(&s, 7, "a");
    let b = csv_bytes(&s, 7, "b");
    assert_eq!(a.len(), 3);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(x == y, "vehicle {i}: the two runs differ");
        // one row per step from t = 0 to the end inclusive, plus the header
        assert_eq!(x.iter().filter(|&&c| c == b'\n').count(), 3001 + 1);
    }
}

#[test]
fn another_seed_gives_another_trajectory() {
    let s = noisy_paper();
    let run_rows = |seed| {
        let mut sink = MemorySink { rows: Vec::new() };
        run(
            &s,
            &RunOptions {
                seed,
                ..RunOptions::default()
            },
            &mut sink,
            &NoClock,
        )
        .unwrap();
        sink.rows
    };
    let (a, b) = (run_rows(1), run_rows(2));
    let last = |rows: &Vec<Vec<Row>>| rows[0].last().unwrap()[1..4].to_vec();
    let gap: f64 = last(&a)
        .iter()
        .zip(last(&b))
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    // different turbulence and noise move the leader by more than a millimetre in 3 s
    assert!(gap > 1e-3, "seeds 1 and 2 end {gap} m apart");
}
