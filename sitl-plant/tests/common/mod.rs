//! What the closed-loop tests share: one X-4 flown through the harness's own loop
//! ([`sitl_plant::harness::run`], the loop `x4 sim` runs) on the built-in `hover` and `step`
//! scenarios as sweep cases (`sitl_plant::harness::sweep::Case`: a scenario and its seed),
//! varied as a scenario file would vary them (the chapter's wind, a rotor fault, a scaled
//! airframe, sensor noise, Dryden turbulence), its log rows read back as samples, and the
//! figures the tests assert on them.
//!
//! The closed-loop tests include it as `mod common;` and the tuning-search example through
//! `#[path]`; not every includer uses every item, hence `dead_code` allowed. It carries no
//! tests of its own.
#![allow(dead_code)]

use autopilot::control::{ControllerKind, Tuning};
use autopilot::hal::ROTOR_COUNT;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use sitl_plant::harness::builtin::{builtin, chapter_wind};
use sitl_plant::harness::log::{Row, col};
use sitl_plant::harness::scenario::{
    Commands, FaultChoice, FaultConfig, SensorChoice, TurbulenceChoice,
};
use sitl_plant::harness::sweep::Case;
use sitl_plant::harness::{NoClock, RowSink, RunOptions, run};

/// Controller and plant step of the built-in scenarios, s.
pub const DT: f64 = 1e-3;

/// One logged step, as the harness's log row has it: the state at the step's start and
/// what the controller commanded on it.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Position, NED, m.
    pub position: Vector3<f64>,
    /// Ground velocity, NED, m/s.
    pub velocity: Vector3<f64>,
    /// Heading, rad.
    pub yaw: f64,
    /// Angle of the thrust axis from the vertical, rad.
    pub tilt: f64,
    /// Rotor speeds, rad/s.
    pub rotor_speed: [f64; ROTOR_COUNT],
    /// Commanded motor torques, N·m.
    pub torque_command: [f64; ROTOR_COUNT],
    /// The scenario's raw position command (`x_c`), m.
    pub command: Vector3<f64>,
    /// The controller's shaped position reference (`x_r`), m.
    pub reference: Vector3<f64>,
    /// The translation observer's estimate v̂ (≈ −disturbance), m/s².
    pub v_hat_translation: Vector3<f64>,
    /// The wind during the step, NED, m/s.
    pub wind: Vector3<f64>,
    /// Whether the vehicle rested on the ground.
    pub on_ground: bool,
}

impl Sample {
    /// The sample of one log row.
    fn of_row(r: &Row) -> Sample {
        let v3 = |name: &str| {
            let i = col(name);
            Vector3::new(r[i], r[i + 1], r[i + 2])
        };
        let four = |name: &str| {
            let i = col(name);
            [r[i], r[i + 1], r[i + 2], r[i + 3]]
        };
        let [qw, qx, qy, qz] = four("qw");
        // the attitude exactly as the plant held it: yaw from its rotation matrix
        let rot =
            UnitQuaternion::new_unchecked(Quaternion::new(qw, qx, qy, qz)).to_rotation_matrix();
        Sample {
            t: r[col("t")],
            position: v3("x"),
            velocity: v3("vx"),
            yaw: rot[(1, 0)].atan2(rot[(0, 0)]),
            // the log keeps degrees: back in radians to within an ulp
            tilt: r[col("tilt_deg")].to_radians(),
            rotor_speed: four("w1"),
            torque_command: four("tau_c1"),
            command: v3("x_c"),
            reference: v3("x_r"),
            v_hat_translation: v3("vhat_x"),
            wind: v3("wind_n"),
            on_ground: r[col("on_ground")] != 0.0,
        }
    }
}

/// Keeps every row of the one vehicle as a sample.
struct Samples(Vec<Sample>);

impl RowSink for Samples {
    fn row(&mut self, _vehicle: usize, row: &Row) -> std::io::Result<()> {
        self.0.push(Sample::of_row(row));
        Ok(())
    }
}

/// The built-in `hover` flown for `duration` s: take-off to 2 m in 2 s and hold, ideal
/// sensors, calm air, the nominal X-4, seed 0.
pub fn hover(duration: f64) -> Case {
    let mut scenario = builtin("hover", None).expect("the built-in hover");
    scenario.duration = duration;
    scenario.metric_window = [0.0, duration];
    Case {
        name: format!("hover {duration} s"),
        scenario,
        seed: 0,
    }
}

/// [`hover`] for `duration` s in the chapter's wind (section 7, as `paper` flies it: steady
/// 1 m/s, a 2 m/s east gust from 3 s, a 1 m/s down gust from 5.5 s).
pub fn gust_hover(duration: f64) -> Case {
    let mut c = hover(duration);
    c.scenario.wind = chapter_wind();
    c
}

/// [`hover`] for 15 s with PX4 rotor 1's torque halved from 6 s.
pub fn rotor1_fault_hover() -> Case {
    let mut c = hover(15.0);
    c.scenario.faults.push(half_torque_rotor1(6.0));
    c
}

/// The built-in `step`: take-off, then raw 1 m steps in x, y and up and a 90° yaw step at
/// [`STEP_TIMES`]; 25 s, seed 0.
pub fn steps() -> Case {
    let scenario = builtin("step", None).expect("the built-in step");
    if let Commands::Steps { steps, .. } = &scenario.commands {
        let at: Vec<f64> = steps.iter().map(|s| s.at).collect();
        assert_eq!(at, STEP_TIMES, "the built-in step's times");
    }
    Case {
        name: "step".into(),
        scenario,
        seed: 0,
    }
}

/// Flies `case` (as `x4 sim` would, at its seed) with a controller of `kind` and `tuning`:
/// the vehicle starts on the ground, level, rotors at hover speed, the controller running
/// from t = 0; every step's sample.
pub fn fly(kind: ControllerKind, tuning: &Tuning, case: &Case) -> Vec<Sample> {
    let mut scenario = case.scenario.clone();
    scenario.controller = *tuning;
    let opts = RunOptions {
        controller: kind,
        seed: case.seed,
        ..RunOptions::default()
    };
    let mut samples = Samples(Vec::with_capacity(
        (scenario.duration / scenario.dt).round() as usize + 1,
    ));
    run(&scenario, &opts, &mut samples, &NoClock).expect("a valid scenario");
    samples.0
}

/// The built-in `step`'s times: x at 5 s, y at 10 s, up at 15 s, yaw at 20 s.
pub const STEP_TIMES: [f64; 4] = [5.0, 10.0, 15.0, 20.0];

/// 50 % torque loss on PX4 rotor 1 from `start`.
pub fn half_torque_rotor1(start: f64) -> FaultConfig {
    FaultConfig {
        vehicle: 0,
        rotor: 1,
        start,
        end: None,
        kind: FaultChoice::TorqueEfficiency,
        factor: Some(0.5),
    }
}

/// Position error to the raw command.
pub fn error(s: &Sample) -> f64 {
    (s.position - s.command).norm()
}

/// Largest of `f` over samples with t in [t0, t1].
pub fn max_over(log: &[Sample], t0: f64, t1: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    log.iter()
        .filter(|s| s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9)
        .map(f)
        .fold(0.0, f64::max)
}

/// Mean of `f` over samples with t in [t0, t1).
pub fn mean_over(log: &[Sample], t0: f64, t1: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let v: Vec<f64> = log
        .iter()
        .filter(|s| s.t >= t0 - 1e-9 && s.t < t1 - 1e-9)
        .map(f)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The sample nearest to time `t`.
pub fn at(log: &[Sample], t: f64) -> &Sample {
    &log[((t / DT).round() as usize).min(log.len() - 1)]
}

/// Step response along `axis` (0 x, 1 y, 2 z) of a raw step of `size` at `t0`, judged until `t1`:
/// (2 % settling time after t0, overshoot as a fraction of the step).
pub fn step_response(log: &[Sample], axis: usize, t0: f64, t1: f64, size: f64) -> (f64, f64) {
    let w: Vec<&Sample> = log.iter().filter(|s| s.t >= t0 && s.t < t1).collect();
    let target = w.last().map_or(0.0, |s| s.command[axis]);
    let start = target - size;
    let mut last_out = t0;
    let mut over: f64 = 0.0;
    for s in &w {
        let x = s.position[axis];
        if (x - target).abs() > 0.02 * size.abs() {
            last_out = s.t;
        }
        over = over.max((x - target) / (target - start));
    }
    (last_out - t0, over.max(0.0))
}

/// Longest stretch any commanded motor torque sits at a limit (0 or τ_max), s.
pub fn longest_at_limit(log: &[Sample], t0: f64, torque_max: f64) -> f64 {
    let mut best: f64 = 0.0;
    let mut run = [0.0_f64; ROTOR_COUNT];
    for s in log.iter().filter(|s| s.t >= t0) {
        for (r, q) in run.iter_mut().zip(s.torque_command) {
            if q <= 1e-9 || q >= torque_max - 1e-9 {
                *r += DT;
            } else {
                *r = 0.0;
            }
            best = best.max(*r);
        }
    }
    best
}

/// (max − min)/mean of the rotor speeds, worst over [t0, t1].
pub fn rotor_spread(log: &[Sample], t0: f64, t1: f64) -> f64 {
    max_over(log, t0, t1, |s| {
        let w = s.rotor_speed;
        let mx = w.iter().copied().fold(f64::MIN, f64::max);
        let mn = w.iter().copied().fold(f64::MAX, f64::min);
        (mx - mn) / (w.iter().sum::<f64>() / ROTOR_COUNT as f64)
    })
}

/// One robustness case's figures: tumbled (tilt > 60°), touched the ground after take-off,
/// RMS distance to the tracked reference after take-off (t ≥ 2.5 s), m.
#[derive(Debug, Clone, Copy)]
pub struct Robustness {
    /// The tilt passed 60°.
    pub tumbled: bool,
    /// The vehicle rested on the ground after t = 2 s.
    pub ground_contact: bool,
    /// RMS distance to the tracked reference from t = 2.5 s, m.
    pub rms: f64,
    /// The largest tilt, rad.
    pub max_tilt: f64,
}

/// Figures of a run for the robustness matrix.
pub fn robustness(log: &[Sample]) -> Robustness {
    let after: Vec<&Sample> = log.iter().filter(|s| s.t >= 2.5).collect();
    let ms = after
        .iter()
        .map(|s| (s.position - s.reference).norm_squared())
        .sum::<f64>()
        / after.len().max(1) as f64;
    let max_tilt = log.iter().map(|s| s.tilt).fold(0.0, f64::max);
    Robustness {
        tumbled: max_tilt > 60f64.to_radians(),
        ground_contact: log.iter().any(|s| s.t >= 2.0 && s.on_ground),
        rms: ms.sqrt(),
        max_tilt,
    }
}

/// A case of the robustness matrix (`sweep::robustness_cases`, `x4 sim --sweep`) on its own:
/// `hover` (15 s) or `step` with typical sensor noise, the airframe's mass and inertia axes
/// scaled, and light Dryden turbulence seeded `dryden_seed` (None: calm air, seed 0).
pub fn robust_case(
    hover_case: bool,
    mass: f64,
    inertia: [f64; 3],
    dryden_seed: Option<u64>,
) -> Case {
    let mut c = if hover_case { hover(15.0) } else { steps() };
    let s = &mut c.scenario;
    s.sensors = SensorChoice::Typical;
    s.vehicle.mass *= mass;
    s.vehicle.inertia.ixx *= inertia[0];
    s.vehicle.inertia.iyy *= inertia[1];
    s.vehicle.inertia.izz *= inertia[2];
    if let Some(seed) = dryden_seed {
        s.wind.turbulence = Some(TurbulenceChoice::Light);
        c.seed = seed;
    }
    c
}
