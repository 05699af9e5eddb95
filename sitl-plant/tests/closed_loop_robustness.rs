//! The single-vehicle robustness matrix with the default tuning and typical sensor noise: mass and
//! each inertia axis at −20 %, 0 and +20 % (all 81 combinations) and 10 Dryden "light" seeds,
//! each for `hover` and `step`. No tumble (tilt ≤ 60°), no ground contact after take-off, and at
//! most 0.3 m RMS from the tracked reference after take-off.
mod common;
use autopilot::control::{ControllerKind, Tuning};
use common::*;
use rayon::prelude::*;
use sitl_plant::harness::sweep::robustness_cases;

fn run_matrix(kind: ControllerKind) -> Vec<(String, Robustness)> {
    let t = Tuning::default();
    robustness_cases()
        .into_par_iter()
        .map(|c| {
            let r = robustness(&fly(kind, &t, &c));
            (c.name, r)
        })
        .collect()
}

fn report(kind: ControllerKind) -> usize {
    let rows = run_matrix(kind);
    let mut fails = 0;
    for (name, r) in &rows {
        let bad = r.tumbled || r.ground_contact || r.rms > 0.3;
        fails += bad as usize;
        if bad {
            println!(
                "{kind:?} FAIL {name}: rms {:.3} m, max tilt {:.1}°, ground {}",
                r.rms,
                r.max_tilt.to_degrees(),
                r.ground_contact
            );
        }
    }
    let worst = rows.iter().map(|(_, r)| r.rms).fold(0.0, f64::max);
    let tilt = rows.iter().map(|(_, r)| r.max_tilt).fold(0.0, f64::max);
    println!(
        "{kind:?}: {fails} of {} cases fail; worst RMS {worst:.3} m, worst tilt {:.1}°",
        rows.len(),
        tilt.to_degrees()
    );
    fails
}

/// All 182 cases, in parallel: ≈ 6 s in the test profile (which is optimised), so it runs
/// in every `cargo test`; `x4 sim --sweep` prints the same matrix as a table.
#[test]
fn smdo_flies_the_whole_robustness_matrix() {
    assert_eq!(report(ControllerKind::Smdo), 0);
}

#[test]
#[ignore = "a printout: the PID baseline's figures over the same matrix, for comparison; asserts nothing (run with -- --ignored --nocapture)"]
fn pid_robustness_matrix_report() {
    report(ControllerKind::Pid);
}
