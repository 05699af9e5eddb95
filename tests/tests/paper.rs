//! The figures of the chapter's section 7 (`paper` and `paper-nofault`), with the default
//! tuning, measured by the harness exactly as `x4 sim paper` measures them: over t ∈ [6, 10] s
//! every vehicle's RMS of |p − p_c| ≤ 0.10 m and every separation's RMS error ≤ 0.10 m in both
//! runs; the fault (50 % torque on follower 1's rotor 1 from t = 4 s, never told to the
//! controller) adds at most 0.05 m to follower 1's RMS and 0.15 m to its maximum; that rotor's
//! commanded torque roughly doubles while its speed recovers; the PID baseline's mean RMS is at
//! least 3× the SMDO's; 20 Dryden light seeds fly without a tumble and keep every separation
//! within 0.3 m RMS. Each run takes about 0.1 s, and the runs are shared by the tests.

use autopilot::control::ControllerKind;
use sitl_plant::harness::log::col;
use sitl_plant::harness::sweep::{TUMBLE_TILT_DEG, monte_carlo_cases, run_all};
use sitl_plant::harness::{MemorySink, NoClock, RunOptions, Summary, builtin, run};
use std::sync::OnceLock;

/// Follower 1, the vehicle with the fault.
const F1: usize = 1;

/// A run's summary and its logged rows.
struct Flight {
    summary: Summary,
    sink: MemorySink,
}

impl Flight {
    fn fly(name: &str, controller: ControllerKind) -> Flight {
        let scenario = builtin(name, None).expect("a built-in scenario");
        let mut sink = MemorySink { rows: Vec::new() };
        let opts = RunOptions {
            controller,
            ..RunOptions::default()
        };
        let summary = run(&scenario, &opts, &mut sink, &NoClock).expect("a valid scenario");
        Flight { summary, sink }
    }

    /// Per-vehicle RMS of |p − p_c| over the metric window.
    fn rms(&self) -> Vec<f64> {
        self.summary
            .per_vehicle
            .iter()
            .map(|v| v.position_error.rms)
            .collect()
    }

    /// Mean of `column` of `vehicle`'s rows with t in [t0, t1).
    fn mean(&self, vehicle: usize, column: &str, t0: f64, t1: f64) -> f64 {
        let v: Vec<f64> = self.sink.rows[vehicle]
            .iter()
            .filter(|r| r[col("t")] >= t0 - 1e-9 && r[col("t")] < t1 - 1e-9)
            .map(|r| r[col(column)])
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    }
}

fn paper() -> &'static Flight {
    static F: OnceLock<Flight> = OnceLock::new();
    F.get_or_init(|| Flight::fly("paper", ControllerKind::Smdo))
}

fn paper_nofault() -> &'static Flight {
    static F: OnceLock<Flight> = OnceLock::new();
    F.get_or_init(|| Flight::fly("paper-nofault", ControllerKind::Smdo))
}

fn paper_pid() -> &'static Flight {
    static F: OnceLock<Flight> = OnceLock::new();
    F.get_or_init(|| Flight::fly("paper", ControllerKind::Pid))
}

fn assert_flight_tracks(f: &Flight) {
    let name = &f.summary.scenario;
    assert!(f.summary.crashes.is_empty(), "{name}: crashes");
    for v in &f.summary.per_vehicle {
        assert!(
            v.position_error.rms <= 0.10,
            "{name}: vehicle {} RMS |p − p_c| {:.4} m over [6, 10] s",
            v.vehicle,
            v.position_error.rms
        );
    }
    assert_eq!(f.summary.separations.len(), 3, "{name}: three pairs");
    for p in &f.summary.separations {
        assert!(
            p.error.rms <= 0.10,
            "{name}: separation {:?} RMS error {:.4} m over [6, 10] s",
            p.pair,
            p.error.rms
        );
    }
}

#[test]
fn every_vehicle_and_separation_within_10_cm_rms_in_paper() {
    assert_flight_tracks(paper());
}

#[test]
fn every_vehicle_and_separation_within_10_cm_rms_in_paper_nofault() {
    assert_flight_tracks(paper_nofault());
}

/// The fault's own effect on follower 1, from the paired runs.
#[test]
fn the_fault_adds_at_most_5_cm_rms_and_15_cm_max_to_follower_1() {
    let (a, b) = (
        &paper().summary.per_vehicle[F1],
        &paper_nofault().summary.per_vehicle[F1],
    );
    let d_rms = a.position_error.rms - b.position_error.rms;
    let d_max = a.position_error.max - b.position_error.max;
    assert!(
        d_rms <= 0.05,
        "the fault adds {d_rms:.4} m RMS ({:.4} vs {:.4})",
        a.position_error.rms,
        b.position_error.rms
    );
    assert!(
        d_max <= 0.15,
        "the fault adds {d_max:.4} m max ({:.4} vs {:.4})",
        a.position_error.max,
        b.position_error.max
    );
}

/// Rotor 1 of follower 1 is commanded about twice the torque it needs without the fault once
/// the loss is learned, and its speed comes back to where it was. Paired runs, the same
/// window: a window before the fault in the faulted run measures the manoeuvre of that moment
/// (with the default tuning rotor 1 sits at 0.069 N·m over [3.5, 4] s, below its
/// 0.087 N·m hover torque), not the torque this flight needs.
#[test]
fn the_faulted_rotor_torque_doubles_while_its_speed_recovers() {
    let f = paper();
    let clean = paper_nofault().mean(F1, "tau_c1", 6.0, 10.0);
    let faulted = f.mean(F1, "tau_c1", 6.0, 10.0);
    let ratio = faulted / clean;
    assert!(
        (1.7..=2.3).contains(&ratio),
        "rotor 1 commanded torque {clean:.4} N·m without the fault, {faulted:.4} with it \
         (×{ratio:.3})"
    );
    // the same rotor without the fault, same window: the speed the flight needs
    let w_fault = f.mean(F1, "w1", 6.0, 10.0);
    let w_clean = paper_nofault().mean(F1, "w1", 6.0, 10.0);
    assert!(
        (w_fault / w_clean - 1.0).abs() <= 0.02,
        "rotor 1 speed {w_fault:.1} rad/s with the fault, {w_clean:.1} without"
    );
    let eta = f.mean(F1, "eta1", 6.0, 10.0);
    assert!((eta - 0.5).abs() <= 0.05, "learned effectiveness {eta:.3}");
}

#[test]
fn pid_mean_rms_is_at_least_three_times_smdo() {
    let mean = |f: &Flight| f.rms().iter().sum::<f64>() / f.rms().len() as f64;
    let (smdo, pid) = (mean(paper()), mean(paper_pid()));
    assert!(
        pid >= 3.0 * smdo,
        "mean RMS PID {pid:.4} m, SMDO {smdo:.4} m (×{:.2})",
        pid / smdo
    );
}

/// `x4 sim paper --seeds 20`: Dryden light seeds 0–19 over the chapter's wind, as the CLI
/// flies them (in parallel, default options).
fn twenty_dryden_seeds() -> &'static Vec<Summary> {
    static RUNS: OnceLock<Vec<Summary>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let paper = builtin("paper", None).expect("built-in");
        run_all(&monte_carlo_cases(&paper, 20), &RunOptions::default())
    })
}

#[test]
fn paper_flies_twenty_dryden_seeds_without_a_tumble() {
    for (seed, s) in twenty_dryden_seeds().iter().enumerate() {
        for v in &s.per_vehicle {
            assert!(
                v.tumbled_at.is_none() && v.max_tilt_deg <= TUMBLE_TILT_DEG,
                "seed {seed}: vehicle {} tumbled at {:?} s (tilt {:.1}°)",
                v.vehicle,
                v.tumbled_at,
                v.max_tilt_deg
            );
        }
    }
}

#[test]
fn paper_keeps_the_formation_in_twenty_dryden_seeds() {
    for (seed, s) in twenty_dryden_seeds().iter().enumerate() {
        for p in &s.separations {
            assert!(
                p.error.rms <= 0.3,
                "seed {seed}: separation {:?} RMS error {:.3} m",
                p.pair,
                p.error.rms
            );
        }
    }
}
