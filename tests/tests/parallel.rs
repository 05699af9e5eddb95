//! Stepping the vehicles on a thread pool changes nothing: every row of a noisy, turbulent
//! swarm run and every figure of its summary are bit-for-bit those of the serial run.

use sitl_plant::harness::log::Row;
use sitl_plant::harness::scenario::{SensorChoice, TurbulenceChoice};
use sitl_plant::harness::{MemorySink, NoClock, RunOptions, Scenario, Summary, builtin, run};

/// The `formation` flight of 15 vehicles (repulsion layer on), shortened to 2.5 s, with
/// Dryden turbulence and sensor noise so every random stream is exercised.
fn noisy_swarm() -> Scenario {
    let mut s = builtin("formation", Some(15)).unwrap();
    s.duration = 2.5;
    s.metric_window = [1.5, 2.5];
    s.wind.turbulence = Some(TurbulenceChoice::Moderate);
    s.sensors = SensorChoice::Typical;
    s
}

fn fly(s: &Scenario, threads: usize) -> (Vec<Vec<Row>>, Summary) {
    let mut sink = MemorySink { rows: Vec::new() };
    let opts = RunOptions {
        seed: 11,
        threads,
        ..RunOptions::default()
    };
    let summary = run(s, &opts, &mut sink, &NoClock).unwrap();
    (sink.rows, summary)
}

fn bits(rows: &[Vec<Row>]) -> Vec<Vec<Vec<u64>>> {
    rows.iter()
        .map(|v| {
            v.iter()
                .map(|r| r.iter().map(|x| x.to_bits()).collect())
                .collect()
        })
        .collect()
}

#[test]
fn parallel_stepping_is_bit_for_bit_the_serial_run() {
    let s = noisy_swarm();
    let (serial, a) = fly(&s, 1);
    assert_eq!(serial.len(), 15);
    assert_eq!(serial[0].len(), 2501);
    let serial_bits = bits(&serial);
    for threads in [2, 3] {
        let (parallel, b) = fly(&s, threads);
        let parallel_bits = bits(&parallel);
        for (i, (x, y)) in serial_bits.iter().zip(&parallel_bits).enumerate() {
            let first = x.iter().zip(y).position(|(r, q)| r != q);
            assert!(
                first.is_none(),
                "{threads} threads: vehicle {i} differs at row {first:?}"
            );
        }
        assert_eq!(serial_bits.len(), parallel_bits.len());
        assert_eq!(a.per_vehicle, b.per_vehicle, "{threads} threads");
        assert_eq!(a.separations, b.separations, "{threads} threads");
        assert_eq!(a.closest_approach, b.closest_approach, "{threads} threads");
        assert_eq!(a.crashes, b.crashes, "{threads} threads");
        assert_eq!(b.threads, threads);
    }
}
