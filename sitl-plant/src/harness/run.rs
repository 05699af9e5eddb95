//! The lockstep loop: N autopilots against the plant, one step at a time, as fast as the
//! CPU allows.
//!
//! Each step, in order: every vehicle's sensors are sampled; the command program (the
//! formation's reference graph) turns the measured fixes into setpoints; every flight
//! controller computes its motor torques; the row of the step is logged; the wind is
//! sampled and the plant integrates one RK4 step. Nothing here reads a clock except the
//! injected [`CpuClock`], which only measures, so the same scenario and seed give the same
//! trajectory bit for bit.
//!
//! With [`RunOptions::threads`] above one, the per-vehicle part of a step (controller,
//! wind, plant, the next sensor sample, the row) runs on a rayon pool. Every vehicle's
//! work reads only its own state and its own command (the formation's commands are
//! computed once per step, serially, before it), and rows and metrics are handed on in
//! vehicle order afterwards, so a parallel run is bit-for-bit the serial one.

use super::commands::{Command, CommandSource};
use super::log::{COLUMNS, Row, col};
use super::metrics::{
    ClosestApproach, LayoutChange, MetricSample, MetricsRecorder, PairMetrics, VehicleMetrics,
};
use super::scenario::Scenario;
use super::world::{SimAgent, StepOutcome};
use autopilot::control::{
    AirframeModel, ControllerDiagnostics, ControllerKind, FlightController, Setpoint,
};
use autopilot::formation::{Reference, VehicleFix};
use autopilot::hal::{SensorFrame, TimeUs};
use serde::Serialize;
use std::time::Duration;

/// Measures the CPU time the loop spends, so output writing can be told apart from
/// simulation. Injected so the loop itself stays free of clocks.
pub trait CpuClock {
    /// CPU time used so far (by the calling thread, or by the process when the run
    /// steps vehicles on several threads).
    fn now(&self) -> Duration;

    /// Wall-clock time since some fixed instant, so a parallel run's speed-up can be told
    /// from its CPU cost; zero for clocks that do not keep it.
    fn wall(&self) -> Duration {
        Duration::ZERO
    }
}

/// A clock that never moves: for tests and callers that do not time.
pub struct NoClock;

impl CpuClock for NoClock {
    fn now(&self) -> Duration {
        Duration::ZERO
    }
}

/// Where the loop puts each logged row; writing may fail (a full disk), which ends the run.
pub trait RowSink {
    /// Takes vehicle `vehicle`'s row of this step.
    fn row(&mut self, vehicle: usize, row: &Row) -> std::io::Result<()>;

    /// Told every 100 steps how far the run is (`done` of `total` steps), e.g. for a
    /// progress bar.
    fn progress(&mut self, _done: u64, _total: u64) {}
}

/// Keeps rows in memory, every `every`-th step, for figures and tests.
pub struct MemorySink {
    /// Rows per vehicle.
    pub rows: Vec<Vec<Row>>,
}

impl RowSink for MemorySink {
    fn row(&mut self, vehicle: usize, row: &Row) -> std::io::Result<()> {
        if self.rows.len() <= vehicle {
            self.rows.resize_with(vehicle + 1, Vec::new);
        }
        self.rows[vehicle].push(*row);
        Ok(())
    }
}

/// How to run a scenario.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Which flight controller every vehicle flies.
    pub controller: ControllerKind,
    /// Seed of every random stream (turbulence, sensor noise).
    pub seed: u64,
    /// Log every `log_every`-th step (1 logs all).
    pub log_every: usize,
    /// Threads that step the vehicles within each step (0 or 1: serial, on the calling
    /// thread). Opt-in because a large swarm is the only case where it pays: the results
    /// are bit-for-bit the serial ones either way.
    pub threads: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            controller: ControllerKind::Smdo,
            seed: 0,
            log_every: 1,
            threads: 1,
        }
    }
}

/// The figures of merit and timing of a run (written as `summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Controller flown.
    pub controller: String,
    /// Seed.
    pub seed: u64,
    /// Step, s.
    pub dt: f64,
    /// Simulated duration, s.
    pub duration: f64,
    /// Number of vehicles.
    pub vehicles: usize,
    /// Metric window, s.
    pub metric_window: [f64; 2],
    /// Per-vehicle figures.
    pub per_vehicle: Vec<VehicleMetrics>,
    /// Separation errors of neighbour pairs.
    pub separations: Vec<PairMetrics>,
    /// Changes of the formation in flight and how the separations settled after each.
    pub layout_changes: Vec<LayoutChange>,
    /// The closest any two vehicles came (within 2.5 m; none if never), checked every 10 ms.
    pub closest_approach: Option<ClosestApproach>,
    /// Vehicles that crashed on the ground, with time (s), speed (m/s) and tilt (deg).
    pub crashes: Vec<(usize, f64, f64, f64)>,
    /// CPU time of the simulation itself (physics, control, formation), without output, s.
    pub cpu_time_s: f64,
    /// CPU time spent handing rows to the output, s.
    pub output_cpu_time_s: f64,
    /// Simulated vehicle-seconds per CPU-second of simulation.
    pub vehicle_seconds_per_cpu_second: f64,
    /// Threads that stepped the vehicles (1: serial).
    pub threads: usize,
    /// Wall-clock time of the simulation itself, without output, s (0 if the clock keeps
    /// no wall time): with `cpu_time_s`, what the parallel stepping bought.
    pub sim_wall_time_s: f64,
    /// Simulated vehicle-seconds per wall-clock second of simulation (0 without a wall clock).
    pub vehicle_seconds_per_wall_second: f64,
    /// Wall-clock time of the whole command, s (filled in by the caller).
    pub wall_time_s: f64,
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scenario does not validate.
    #[error(transparent)]
    Scenario(#[from] super::scenario::ScenarioError),
    /// Writing a row failed.
    #[error("writing the log: {0}")]
    Output(#[from] std::io::Error),
}

/// One vehicle of the run with everything its part of a step reads and writes, so that
/// part touches nothing shared and can run on any thread.
struct Agent {
    world: SimAgent,
    controller: FlightController,
    /// The sensor frame of the coming step (sampled at the end of the previous one).
    frame: SensorFrame,
    /// What the metrics take of this step.
    sample: MetricSample,
    /// This step's log row (filled only on logged steps).
    row: Row,
}

impl Agent {
    /// The vehicle's part of step `time`: control on the frame sampled before, wind and
    /// plant, the metric sample, the log row if `log_now`, and the frame of the next step
    /// at `next` (none after the last step).
    fn advance(&mut self, c: &Command, time: TimeUs, dt: f64, log_now: bool, next: Option<TimeUs>) {
        let setpoint = Setpoint {
            position: c.reference.position,
            velocity: c.reference.velocity,
            acceleration: c.reference.acceleration,
            yaw: c.yaw,
        };
        let motor = self.controller.update(&self.frame, &setpoint);
        let step = self.world.step(&motor, time, dt);
        let p = self.world.body.params();
        self.sample = MetricSample {
            position: step.state.position,
            command: c.reference.position,
            reference: self.controller.diagnostics().reference.position,
            on_ground: step.grounded,
            tilt: step.state.tilt(),
            torque_at_limit: step.applied.iter().zip(&motor.torque).any(|(&ta, &tc)| {
                tc >= p.torque_max - 1e-12 || tc <= p.torque_min + 1e-12 || ta.is_nan()
            }),
        };
        if log_now {
            fill_row(
                &mut self.row,
                &StepView {
                    t: time.as_secs_f64(),
                    step: &step,
                    setpoint: &setpoint,
                },
                self.controller.diagnostics(),
            );
        }
        if let Some(next) = next {
            self.frame = self.world.sense(next);
        }
    }
}

/// Below this many vehicles per share a thread's hand-over costs more than the work.
const MIN_VEHICLES_PER_TASK: usize = 8;

/// Runs `scenario` to its end, handing rows to `sink`, and returns the summary.
///
/// # Panics
/// If `opts.threads` > 1 and the thread pool cannot be built (the OS refuses threads).
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    sink: &mut dyn RowSink,
    clock: &dyn CpuClock,
) -> Result<Summary, RunError> {
    scenario.validate("scenario")?;
    let pool = (opts.threads > 1).then(|| {
        // The calling thread flies a share too, so the pool has one thread fewer.
        rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads - 1)
            .build()
            .expect("building the stepping thread pool")
    });
    run_loop(scenario, opts, sink, clock, pool.as_ref())
}

fn run_loop(
    scenario: &Scenario,
    opts: &RunOptions,
    sink: &mut dyn RowSink,
    clock: &dyn CpuClock,
    pool: Option<&rayon::ThreadPool>,
) -> Result<Summary, RunError> {
    let n = scenario.vehicles;
    let dt = scenario.dt;
    let dt_us = TimeUs::from_secs_f64(dt);
    let steps = (scenario.duration / dt).round() as u64;
    let (mut source, starts) = CommandSource::new(&scenario.commands, n);
    let model = AirframeModel::x4();
    let tuning = scenario.controller;
    let mut agents: Vec<Agent> = starts
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut world = SimAgent::new(scenario, i, p, opts.seed);
            let frame = world.sense(TimeUs::ZERO);
            Agent {
                world,
                controller: FlightController::new(opts.controller, &model, &tuning, dt),
                frame,
                sample: MetricSample {
                    position: p,
                    command: p,
                    reference: p,
                    on_ground: true,
                    tilt: 0.0,
                    torque_at_limit: false,
                },
                row: [0.0; COLUMNS.len()],
            }
        })
        .collect();
    let faults: Vec<(usize, f64)> = scenario
        .faults
        .iter()
        .map(|f| (f.vehicle, f.start))
        .collect();
    let window = (
        scenario.metric_window[0],
        scenario.metric_window[1].min(scenario.duration),
    );
    let mut metrics = MetricsRecorder::new(n, window, dt, &faults);
    let mut layout_version = usize::MAX;
    let (mut fixes, mut scratch, mut cmds) = (
        Vec::with_capacity(n),
        Vec::<Reference>::with_capacity(n),
        Vec::<Command>::with_capacity(n),
    );
    let mut samples = Vec::with_capacity(n);
    let every = opts.log_every.max(1) as u64;
    let (start, start_wall, mut output) = (clock.now(), clock.wall(), Duration::ZERO);
    let mut output_wall = Duration::ZERO;
    for k in 0..=steps {
        let time = TimeUs(k * dt_us.0);
        let t = time.as_secs_f64();
        fixes.clear();
        fixes.extend(agents.iter().map(|a| VehicleFix {
            position: a.frame.position,
            velocity: a.frame.velocity,
        }));
        source.commands(t, &fixes, &mut scratch, &mut cmds);
        let log_now = k.is_multiple_of(every);
        let next = (k < steps).then(|| TimeUs((k + 1) * dt_us.0));
        if let Some(pool) = pool {
            // One contiguous share per thread: this thread flies the first share itself
            // while the pool's workers fly the others, so no thread only waits.
            let share = n.div_ceil(opts.threads.max(1)).max(MIN_VEHICLES_PER_TASK);
            pool.in_place_scope(|scope| {
                let mut parts = agents.chunks_mut(share).zip(cmds.chunks(share));
                let first = parts.next();
                for (a, c) in parts {
                    scope.spawn(move |_| {
                        for (a, c) in a.iter_mut().zip(c) {
                            a.advance(c, time, dt, log_now, next);
                        }
                    });
                }
                if let Some((a, c)) = first {
                    for (a, c) in a.iter_mut().zip(c) {
                        a.advance(c, time, dt, log_now, next);
                    }
                }
            });
        } else {
            for (a, c) in agents.iter_mut().zip(&cmds) {
                a.advance(c, time, dt, log_now, next);
            }
        }
        if log_now {
            let (before, before_wall) = (clock.now(), clock.wall());
            for (i, a) in agents.iter().enumerate() {
                sink.row(i, &a.row)?;
            }
            output += clock.now() - before;
            output_wall += clock.wall() - before_wall;
        }
        samples.clear();
        samples.extend(agents.iter().map(|a| a.sample));
        if source.layout_version() != layout_version {
            layout_version = source.layout_version();
            metrics.set_pairs(t, source.neighbour_pairs().into_iter());
        }
        metrics.observe(t, &samples);
        if k.is_multiple_of(100) {
            sink.progress(k, steps);
        }
    }
    let total = clock.now() - start;
    let cpu = total.saturating_sub(output).as_secs_f64();
    let wall = (clock.wall() - start_wall)
        .saturating_sub(output_wall)
        .as_secs_f64();
    let per = |secs: f64| {
        if secs > 0.0 {
            n as f64 * scenario.duration / secs
        } else {
            0.0
        }
    };
    Ok(Summary {
        scenario: scenario.name.clone(),
        controller: format!("{:?}", opts.controller).to_lowercase(),
        seed: opts.seed,
        dt,
        duration: scenario.duration,
        vehicles: n,
        metric_window: [window.0, window.1],
        separations: metrics.scored_pairs(),
        layout_changes: metrics.changes.clone(),
        closest_approach: metrics.closest,
        per_vehicle: metrics.vehicles,
        crashes: agents
            .iter()
            .enumerate()
            .filter_map(|(i, a)| {
                a.world
                    .body
                    .crash()
                    .map(|c| (i, c.time.as_secs_f64(), c.speed, c.tilt.to_degrees()))
            })
            .collect(),
        cpu_time_s: cpu,
        output_cpu_time_s: output.as_secs_f64(),
        vehicle_seconds_per_cpu_second: per(cpu),
        threads: opts.threads.max(1),
        sim_wall_time_s: wall,
        vehicle_seconds_per_wall_second: per(wall),
        wall_time_s: 0.0,
    })
}

/// What one vehicle's log row shows of a step: the state at the step's start and what was
/// applied during it.
struct StepView<'a> {
    t: f64,
    step: &'a StepOutcome,
    setpoint: &'a Setpoint,
}

fn fill_row(row: &mut Row, v: &StepView, d: &ControllerDiagnostics) {
    let s = &v.step.state;
    let q = s.attitude.quaternion();
    row[0] = v.t;
    row[1..4].copy_from_slice(s.position.as_slice());
    row[4..7].copy_from_slice(s.ground_velocity().as_slice());
    row[7..11].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    row[11..14].copy_from_slice(s.body_rate.as_slice());
    row[14..18].copy_from_slice(&s.rotor_speed);
    row[18..22].copy_from_slice(&v.step.applied);
    row[22..25].copy_from_slice(v.setpoint.position.as_slice());
    row[col("tau_c1")..col("tau_c1") + 4].copy_from_slice(&d.torque_command);
    row[col("x_r")..col("x_r") + 3].copy_from_slice(d.reference.position.as_slice());
    row[col("s_x")..col("s_x") + 3].copy_from_slice(d.translation.s.as_slice());
    row[col("vhat_x")..col("vhat_x") + 3].copy_from_slice(d.translation.v_hat.as_slice());
    row[col("eta1")..col("eta1") + 4].copy_from_slice(&d.rotor_effectiveness);
    row[col("wind_n")..col("wind_n") + 3].copy_from_slice(v.step.wind.as_slice());
    row[col("tilt_deg")] = s.tilt().to_degrees();
    row[col("on_ground")] = if v.step.grounded { 1.0 } else { 0.0 };
}
