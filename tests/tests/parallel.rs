//! Stepping the vehicles on a thread pool changes nothing: every row of a noisy, turbulent
//! swarm run and every figure of its summary are bit-for-bit those of the serial run.

use autopilot::formation::Avoidance;
use sitl_plant::harness::log::{Row, col};
use sitl_plant::harness::scenario::{Commands, SensorChoice, TurbulenceChoice};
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

/// Flies `s` on 1, 2 and 3 threads and checks that every row and the summary match.
fn assert_bit_for_bit(s: &Scenario) -> Vec<Vec<Row>> {
    let (serial, a) = fly(s, 1);
    let serial_bits = bits(&serial);
    for threads in [2, 3] {
        let (parallel, b) = fly(s, threads);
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
    serial
}

#[test]
fn parallel_stepping_is_bit_for_bit_the_serial_run() {
    let serial = assert_bit_for_bit(&noisy_swarm());
    assert_eq!(serial.len(), 15);
    assert_eq!(serial[0].len(), 2501);
}

/// The repulsion layer's push is computed by whichever thread flies the vehicle: with a
/// 3.5 m shell around the 3 m lattice every neighbour pair pushes its commands apart, and
/// the parallel runs still match the serial one bit for bit.
#[test]
fn parallel_repulsion_is_bit_for_bit_the_serial_one() {
    let mut s = noisy_swarm();
    let Commands::Formation { avoidance, .. } = &mut s.commands else {
        panic!("formation is a formation flight");
    };
    *avoidance = Avoidance {
        enabled: true,
        min_separation: 3.5,
        gain: 1.0,
    };
    let repelled = assert_bit_for_bit(&s);
    // The layer did act: followers are commanded farther out than without it.
    let Commands::Formation { avoidance, .. } = &mut s.commands else {
        unreachable!()
    };
    *avoidance = Avoidance::off();
    let (plain, _) = fly(&s, 1);
    let x_c = col("x_c");
    let moved = repelled
        .iter()
        .zip(&plain)
        .map(|(r, p)| {
            let (r, p) = (r.last().unwrap(), p.last().unwrap());
            let d: f64 = (0..3).map(|k| (r[x_c + k] - p[x_c + k]).powi(2)).sum();
            d.sqrt()
        })
        .fold(0.0, f64::max);
    assert!(
        moved > 0.2,
        "the 3.5 m shell moved no command by more than {moved} m"
    );
}
