//! A small lockstep loop (SimVehicle + Sensors + FlightController) and the metrics the
//! closed-loop tests assert. Included by the `closed_loop_*` tests and the tuning-search example
//! with `#[path]`; it carries no tests of its own.
#![allow(dead_code, missing_docs)]

use autopilot::control::AirframeModel;
use autopilot::control::{ControllerKind, FlightController, Setpoint, Tuning};
use autopilot::hal::{ROTOR_COUNT, TimeUs};
use nalgebra::Vector3;
use sitl_plant::physics::{
    Fault, FaultKind, FaultSchedule, GustPulse, SensorModel, Sensors, SimVehicle, Turbulence,
    TurbulenceIntensity, VehicleParams, WindCoupling, WindField,
};

/// Controller and plant step, s.
pub const DT: f64 = 1e-3;

/// One logged step.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t: f64,
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub yaw: f64,
    pub tilt: f64,
    pub rotor_speed: [f64; ROTOR_COUNT],
    pub torque_command: [f64; ROTOR_COUNT],
    pub setpoint: Setpoint,
    pub reference: Vector3<f64>,
    pub v_hat_translation: Vector3<f64>,
    pub wind: Vector3<f64>,
    pub on_ground: bool,
}

/// What a test flies.
pub struct Scenario {
    pub duration: f64,
    pub command: fn(f64) -> Setpoint,
    pub wind: WindField,
    pub faults: Vec<Fault>,
    pub params: VehicleParams,
    pub sensors: SensorModel,
    pub seed: u64,
}

impl Scenario {
    /// Ideal sensors, calm air, the nominal X-4.
    pub fn new(duration: f64, command: fn(f64) -> Setpoint) -> Self {
        Scenario {
            duration,
            command,
            wind: WindField::calm(),
            faults: Vec::new(),
            params: VehicleParams::default(),
            sensors: SensorModel::ideal(),
            seed: 0,
        }
    }
}

/// Flies `sc` with a controller of `kind` and `tuning`; the vehicle starts on the ground at the
/// origin, level, rotors at hover speed, the controller running from t = 0.
pub fn fly(kind: ControllerKind, tuning: &Tuning, sc: &Scenario) -> Vec<Sample> {
    let model = AirframeModel::x4();
    let mut fc = FlightController::new(kind, &model, tuning, DT);
    let mut v = SimVehicle::new(sc.params, Vector3::zeros(), sc.params.hover_rotor_speed());
    v.set_faults(FaultSchedule::new(sc.faults.clone()));
    let mut sensors = Sensors::new(sc.sensors, sc.seed, 0);
    let mut wind = sc.wind.clone();
    let steps = (sc.duration / DT).round() as u64;
    let mut log = Vec::with_capacity(steps as usize + 1);
    for k in 0..=steps {
        let time = TimeUs(k * 1000);
        let t = time.as_secs_f64();
        let frame = sensors.sample(time, &v);
        let sp = (sc.command)(t);
        let cmd = fc.update(&frame, &sp);
        let d = fc.diagnostics();
        let s = v.state();
        let r = s.attitude.to_rotation_matrix();
        let w = wind.step(time, DT, s);
        log.push(Sample {
            t,
            position: s.position,
            velocity: s.ground_velocity(),
            yaw: r[(1, 0)].atan2(r[(0, 0)]),
            tilt: s.tilt(),
            rotor_speed: s.rotor_speed,
            torque_command: d.torque_command,
            setpoint: sp,
            reference: d.reference.position,
            v_hat_translation: d.translation.v_hat,
            wind: w,
            on_ground: v.on_ground(),
        });
        v.step(&cmd, w, WindCoupling::VelocityOffset, time, DT);
    }
    log
}

/// Quintic smoothstep s(τ) on [0, 1] with its first two derivatives in t, over duration `d`.
pub fn quintic(t: f64, d: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if t >= d {
        return (1.0, 0.0, 0.0);
    }
    let x = t / d;
    let s = x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    let sd = 30.0 * x * x * (1.0 - x) * (1.0 - x) / d;
    let sdd = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (d * d);
    (s, sd, sdd)
}

/// The paper leader's take-off: z from 0 to −2 m by a quintic over 2 s, then hold.
pub fn takeoff(t: f64) -> Setpoint {
    let (s, sd, sdd) = quintic(t, 2.0);
    Setpoint {
        position: Vector3::new(0.0, 0.0, -2.0 * s),
        velocity: Vector3::new(0.0, 0.0, -2.0 * sd),
        acceleration: Vector3::new(0.0, 0.0, -2.0 * sdd),
        yaw: 0.0,
    }
}

/// Step-scenario timeline (as the harness's built-in `step`): take-off, then raw 1 m steps
/// in x at 5 s, y at 10 s, up at 15 s, and a 90° yaw step at 20 s; 25 s in all.
pub const STEP_TIMES: [f64; 4] = [5.0, 10.0, 15.0, 20.0];

/// The step scenario's raw command.
pub fn steps(t: f64) -> Setpoint {
    let mut sp = takeoff(t);
    if t >= STEP_TIMES[0] {
        sp.position.x += 1.0;
    }
    if t >= STEP_TIMES[1] {
        sp.position.y += 1.0;
    }
    if t >= STEP_TIMES[2] {
        sp.position.z -= 1.0;
    }
    if t >= STEP_TIMES[3] {
        sp.yaw = std::f64::consts::FRAC_PI_2;
    }
    sp
}

/// The chapter's wind (section 7), surface layer on.
pub fn chapter_wind() -> WindField {
    WindField::steady(Vector3::new(-1.0, 0.0, 0.0))
        .with_gust(GustPulse {
            start: TimeUs::from_secs_f64(3.0),
            duration: 1.5,
            amplitude: Vector3::new(0.0, 2.0, 0.0),
        })
        .with_gust(GustPulse {
            start: TimeUs::from_secs_f64(5.5),
            duration: 1.0,
            amplitude: Vector3::new(0.0, 0.0, 1.0),
        })
}

/// Dryden light turbulence seeded `seed`, on top of calm air.
pub fn dryden(seed: u64) -> WindField {
    WindField::calm().with_turbulence(Turbulence::new(TurbulenceIntensity::Light, seed, 0, 0.0))
}

/// 50 % torque loss on PX4 rotor 1 (index 0) from `start`.
pub fn half_torque_rotor1(start: f64) -> Fault {
    Fault {
        start: TimeUs::from_secs_f64(start),
        end: None,
        rotor: 0,
        kind: FaultKind::TorqueEfficiency(0.5),
    }
}

/// Position error to the raw setpoint.
pub fn error(s: &Sample) -> f64 {
    (s.position - s.setpoint.position).norm()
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
    let target = w.last().map_or(0.0, |s| s.setpoint.position[axis]);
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

/// Scales the plant's mass and inertia axes (the robustness matrix).
pub fn scaled_params(mass: f64, inertia: [f64; 3]) -> VehicleParams {
    let mut p = VehicleParams::default();
    p.mass *= mass;
    p.inertia.ixx *= inertia[0];
    p.inertia.iyy *= inertia[1];
    p.inertia.izz *= inertia[2];
    p
}

/// One robustness case's figures: tumbled (tilt > 60°), touched the ground after take-off,
/// RMS distance to the tracked reference after take-off (t ≥ 2.5 s), m.
#[derive(Debug, Clone, Copy)]
pub struct Robustness {
    pub tumbled: bool,
    pub ground_contact: bool,
    pub rms: f64,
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

/// A robustness case: plant scales, turbulence seed (None: calm), typical sensor noise.
pub fn robust_case(
    hover: bool,
    mass: f64,
    inertia: [f64; 3],
    dryden_seed: Option<u64>,
) -> Scenario {
    let mut sc = if hover {
        Scenario::new(15.0, takeoff)
    } else {
        Scenario::new(25.0, steps)
    };
    sc.params = scaled_params(mass, inertia);
    sc.sensors = SensorModel::typical();
    sc.seed = dryden_seed.unwrap_or(0);
    if let Some(seed) = dryden_seed {
        sc.wind = dryden(seed);
    }
    sc
}

/// Every case of the single-vehicle robustness matrix: mass and each inertia axis at 0.8, 1.0, 1.2
/// (81), and 10 Dryden seeds; each for hover and step, all with typical sensor noise.
pub fn robustness_matrix() -> Vec<(String, Scenario)> {
    let mut out = Vec::new();
    let s = [0.8, 1.0, 1.2];
    for hover in [true, false] {
        let name = if hover { "hover" } else { "step" };
        for m in s {
            for ix in s {
                for iy in s {
                    for iz in s {
                        out.push((
                            format!("{name} m{m} I({ix},{iy},{iz})"),
                            robust_case(hover, m, [ix, iy, iz], None),
                        ));
                    }
                }
            }
        }
        for seed in 0..10 {
            out.push((
                format!("{name} dryden seed {seed}"),
                robust_case(hover, 1.0, [1.0; 3], Some(seed)),
            ));
        }
    }
    out
}
