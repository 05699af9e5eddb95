//! The formation figures of the `paper` flight, measured through the project's harness
//! (`sitl_plant::harness::run` on the built-in scenarios), so the search scores exactly what
//! `x4 sim paper` and the paper tests measure.

use autopilot::control::{ControllerKind, Tuning};
use sitl_plant::harness::log::{Row, col};
use sitl_plant::harness::scenario::{Commands, TurbulenceChoice};
use sitl_plant::harness::sweep::TUMBLE_TILT_DEG;
use sitl_plant::harness::{NoClock, RowSink, RunOptions, Scenario, Summary, builtin, run};

/// The follower slot-entry blend durations (Placement, Anti-Collision), s: formation command
/// shaping, searched with the tuning but kept outside it.
pub type Blends = [f64; 2];

/// The faulted vehicle (follower 1) and its faulted rotor's column.
const F1: usize = 1;

/// Keeps only what the figures need of follower 1's rows: its commanded torque on rotor 1 and
/// its position error from the fault's start.
#[derive(Default)]
struct F1Sink {
    before: (f64, usize),
    after: (f64, usize),
    max_from_fault: f64,
}

impl RowSink for F1Sink {
    fn row(&mut self, vehicle: usize, row: &Row) -> std::io::Result<()> {
        if vehicle != F1 {
            return Ok(());
        }
        let t = row[col("t")];
        let tau = row[col("tau_c1")];
        if (3.5..4.0).contains(&t) {
            self.before.0 += tau;
            self.before.1 += 1;
        } else if (6.0..=10.0).contains(&t) {
            self.after.0 += tau;
            self.after.1 += 1;
        }
        if t >= 4.0 {
            let e = (0..3)
                .map(|k| (row[col("x") + k] - row[col("x_c") + k]).powi(2))
                .sum::<f64>()
                .sqrt();
            self.max_from_fault = self.max_from_fault.max(e);
        }
        Ok(())
    }
}

/// One `paper`-family run's figures.
#[derive(Debug, Clone, Default)]
pub struct PaperRun {
    /// RMS |p − p_c| over [6, 10] s per vehicle, m.
    pub rms: Vec<f64>,
    /// Max |p − p_c| over [6, 10] s per vehicle, m.
    pub max: Vec<f64>,
    /// Separation RMS error per pair over [6, 10] s, m.
    pub sep: Vec<f64>,
    /// Largest tilt of any vehicle after 0.5 s, degrees.
    pub tilt: f64,
    /// A vehicle tumbled (tilt beyond the sweep's 60°) or crashed.
    pub tumbled: bool,
    /// Follower 1's rotor-1 commanded torque, mean over [3.5, 4) s and over [6, 10] s, N·m.
    pub torque: (f64, f64),
    /// Follower 1's max |p − p_c| from t = 4 s, m.
    pub f1_max_from_fault: f64,
}

impl PaperRun {
    /// Mean of the per-vehicle RMS errors, m.
    pub fn mean_rms(&self) -> f64 {
        self.rms.iter().sum::<f64>() / self.rms.len().max(1) as f64
    }

    /// Worst separation RMS error, m.
    pub fn worst_sep(&self) -> f64 {
        self.sep.iter().copied().fold(0.0, f64::max)
    }

    /// Worst per-vehicle RMS error, m.
    pub fn worst_rms(&self) -> f64 {
        self.rms.iter().copied().fold(0.0, f64::max)
    }
}

/// The built-in `name` (`paper` or `paper-nofault`) flown with `tuning` and `blends`.
pub fn scenario(name: &str, tuning: &Tuning, blends: &Blends) -> Scenario {
    let mut s = builtin(name, None).expect("a built-in paper scenario");
    s.controller = *tuning;
    if let Commands::Formation { schedule, .. } = &mut s.commands {
        schedule.placement_blend = blends[0];
        schedule.anti_collision_blend = blends[1];
    }
    s
}

/// Runs `s` with `kind` and `seed` through the harness and collects the figures.
pub fn fly(s: &Scenario, kind: ControllerKind, seed: u64) -> PaperRun {
    let mut sink = F1Sink::default();
    let opts = RunOptions {
        controller: kind,
        seed,
        log_every: 1,
        ..RunOptions::default()
    };
    let sum: Summary = run(s, &opts, &mut sink, &NoClock).expect("a valid built-in scenario");
    let mean = |(a, n): (f64, usize)| a / n.max(1) as f64;
    PaperRun {
        rms: sum
            .per_vehicle
            .iter()
            .map(|v| v.position_error.rms)
            .collect(),
        max: sum
            .per_vehicle
            .iter()
            .map(|v| v.position_error.max)
            .collect(),
        sep: sum.separations.iter().map(|p| p.error.rms).collect(),
        tilt: sum
            .per_vehicle
            .iter()
            .map(|v| v.max_tilt_deg)
            .fold(0.0, f64::max),
        tumbled: !sum.crashes.is_empty()
            || sum
                .per_vehicle
                .iter()
                .any(|v| v.tumbled_at.is_some() || v.max_tilt_deg > TUMBLE_TILT_DEG),
        torque: (mean(sink.before), mean(sink.after)),
        f1_max_from_fault: sink.max_from_fault,
    }
}

/// A formation robustness case: `paper` (with its fault) on a scaled plant or in turbulence.
#[derive(Debug, Clone, Copy)]
pub struct RobustCase {
    /// Plant mass scale.
    pub mass: f64,
    /// Plant inertia scale (all axes).
    pub inertia: f64,
    /// Dryden light turbulence seed (None: the chapter's wind only).
    pub dryden: Option<u64>,
}

impl RobustCase {
    /// The case's label.
    pub fn name(&self) -> String {
        match self.dryden {
            Some(s) => format!("Dryden light seed {s}"),
            None => format!("m×{} I×{}", self.mass, self.inertia),
        }
    }

    /// This case is excused from keeping the formation: +20 % mass with the fault leaves
    /// the weakened rotor about 1.03× its hover thrust.
    pub fn excused(&self) -> bool {
        self.mass > 1.1
    }

    /// The case's scenario and seed.
    pub fn scenario(&self, tuning: &Tuning, blends: &Blends) -> (Scenario, u64) {
        let mut s = scenario("paper", tuning, blends);
        s.vehicle.mass *= self.mass;
        s.vehicle.inertia.ixx *= self.inertia;
        s.vehicle.inertia.iyy *= self.inertia;
        s.vehicle.inertia.izz *= self.inertia;
        if self.dryden.is_some() {
            s.wind.turbulence = Some(TurbulenceChoice::Light);
        }
        (s, self.dryden.unwrap_or(0))
    }

    /// Flies the case.
    pub fn fly(&self, tuning: &Tuning, blends: &Blends) -> PaperRun {
        let (s, seed) = self.scenario(tuning, blends);
        fly(&s, ControllerKind::Smdo, seed)
    }
}

/// Mass and inertia at −20 %, 0 and +20 % (the eight off-nominal combinations).
pub fn mass_inertia_cases() -> Vec<RobustCase> {
    let mut v = Vec::new();
    for m in [0.8, 1.0, 1.2] {
        for i in [0.8, 1.0, 1.2] {
            if m != 1.0 || i != 1.0 {
                v.push(RobustCase {
                    mass: m,
                    inertia: i,
                    dryden: None,
                });
            }
        }
    }
    v
}

/// Dryden light seeds `seeds` of `paper`, as `x4 sim paper --seeds N` flies them.
pub fn dryden_cases(seeds: std::ops::Range<u64>) -> Vec<RobustCase> {
    seeds
        .map(|s| RobustCase {
            mass: 1.0,
            inertia: 1.0,
            dryden: Some(s),
        })
        .collect()
}

/// The nominal formation figures: `paper`, `paper-nofault` and `paper` with the PID.
#[derive(Debug, Clone)]
pub struct Nominal {
    /// `paper` with SMDO.
    pub fault: PaperRun,
    /// `paper-nofault` with SMDO.
    pub nofault: PaperRun,
    /// `paper` with the PID baseline (same lower layers).
    pub pid: PaperRun,
}

impl Nominal {
    /// Flies the three runs.
    pub fn fly(tuning: &Tuning, blends: &Blends) -> Self {
        Nominal {
            fault: fly(&scenario("paper", tuning, blends), ControllerKind::Smdo, 0),
            nofault: fly(
                &scenario("paper-nofault", tuning, blends),
                ControllerKind::Smdo,
                0,
            ),
            pid: fly(&scenario("paper", tuning, blends), ControllerKind::Pid, 0),
        }
    }

    /// The fault's effect on follower 1: (RMS added, window max added, max-from-4 s added), m.
    pub fn fault_effect(&self) -> (f64, f64, f64) {
        (
            self.fault.rms[F1] - self.nofault.rms[F1],
            self.fault.max[F1] - self.nofault.max[F1],
            self.fault.f1_max_from_fault - self.nofault.f1_max_from_fault,
        )
    }

    /// Follower 1's rotor-1 commanded torque after the fault over before it.
    pub fn torque_ratio(&self) -> f64 {
        self.fault.torque.1 / self.fault.torque.0
    }

    /// PID mean RMS over SMDO mean RMS in `paper`.
    pub fn pid_ratio(&self) -> f64 {
        self.pid.mean_rms() / self.fault.mean_rms()
    }

    /// One line of figures.
    pub fn line(&self) -> String {
        let f = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join("/")
        };
        let (dr, dm, df) = self.fault_effect();
        format!(
            "paper rms {} sep {} | nofault rms {} sep {} | fault +{dr:.3} rms +{dm:.3} max (+{df:.3} from 4 s) | τ1 {:.3}→{:.3} ×{:.2} | pid {} ×{:.2}",
            f(&self.fault.rms),
            f(&self.fault.sep),
            f(&self.nofault.rms),
            f(&self.nofault.sep),
            self.fault.torque.0,
            self.fault.torque.1,
            self.torque_ratio(),
            f(&self.pid.rms),
            self.pid_ratio()
        )
    }
}

/// Prints `vehicle`'s rows of case `rc` every 0.1 s: position, command, tilt, rotor speeds,
/// commanded torques, η, the translation observer (diagnosis only).
pub fn trace(rc: &RobustCase, c: &super::Candidate, vehicle: usize) {
    let (s, seed) = rc.scenario(&c.tuning, &c.blends);
    let mut sink = sitl_plant::harness::MemorySink { rows: Vec::new() };
    let opts = RunOptions {
        controller: ControllerKind::Smdo,
        seed,
        log_every: 100,
        ..RunOptions::default()
    };
    run(&s, &opts, &mut sink, &NoClock).expect("a valid scenario");
    for r in &sink.rows[vehicle] {
        let g = |n: &str| r[col(n)];
        println!(
            "{:5.2} p {:6.2} {:6.2} {:6.2} c {:6.2} {:6.2} {:6.2} tilt {:5.1} w {:4.0} {:4.0} {:4.0} {:4.0} τ {:.3} {:.3} {:.3} {:.3} η {:.2} v̂ {:5.2} {:5.2} {:5.2} pqr {:5.2} {:5.2} {:5.2}",
            g("t"),
            g("x"),
            g("y"),
            g("z"),
            g("x_c"),
            g("y_c"),
            g("z_c"),
            g("tilt_deg"),
            g("w1"),
            g("w2"),
            g("w3"),
            g("w4"),
            g("tau_c1"),
            g("tau_c2"),
            g("tau_c3"),
            g("tau_c4"),
            g("eta1"),
            g("vhat_x"),
            g("vhat_y"),
            g("vhat_z"),
            g("p"),
            g("q"),
            g("r")
        );
    }
}
