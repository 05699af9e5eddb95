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
//! With [`RunOptions::threads`] above one, the per-vehicle part of a step (the repulsion
//! layer's push on its command, controller, wind, plant, the next sensor sample, the row)
//! is flown by a crew of threads that claim small chunks of vehicles (`stepping`). Every
//! vehicle's work reads only its own state, its own command and what the step prepared
//! serially before it (the formation's layout commands, the measured fixes and the
//! repulsion layer's grid over them), and rows and metric samples are handed on in vehicle
//! order afterwards, so a parallel run is bit-for-bit the serial one. The serial run flies
//! the same job on one thread, vehicle after vehicle. The metrics observe a step's samples
//! on the stepping thread while the crew flies the next step.

use super::log::{COLUMNS, LogSettings, Row};
use super::metrics::{
    ClosestApproach, LayoutChange, MetricSample, MetricsRecorder, PairMetrics, VehicleMetrics,
};
use super::scenario::Scenario;
use super::setpoint_program::{Command, CommandSource};
use super::world::SimAgent;
use agent::{Agent, Report};
use autopilot::control::{AirframeModel, ControllerKind, FlightController};
use autopilot::formation::{Avoidance, Reference, SpatialGrid, VehicleFix};
use autopilot::hal::TimeUs;
use console::{Look, RunConsole};
use serde::Serialize;
use std::time::Duration;
use stepping::Crew;

mod agent;
mod claims;
mod console;
mod stepping;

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
    /// The per-vehicle logs: their format (null when none were written) and decimation.
    pub log: LogSettings,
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
    /// CPU time of the simulation itself (physics, control, formation), without output, s:
    /// the stepping thread's own on one thread, the whole process's during the loop on
    /// several.
    pub cpu_time_s: f64,
    /// CPU time of the whole process over the whole command, user + system, every thread
    /// (the stepping thread, the crew's workers, the log writer, start-up, figures), s: what
    /// `getrusage(RUSAGE_SELF)` gives as `ru_utime + ru_stime`, read through
    /// `CLOCK_PROCESS_CPUTIME_ID`. Never less than `cpu_time_s` + `output_cpu_time_s`; the
    /// difference is what the simulation's figures leave out (mostly the writer thread's
    /// formatting and writing when every step is logged). Filled in by the caller at the end, like
    /// `wall_time_s` (0 if it does not).
    pub process_cpu_time_s: f64,
    /// CPU time the stepping thread spent handing rows to the output, s. With `x4 sim`'s
    /// CSV logs that is a copy of each row, plus formatting whatever the writer thread
    /// could not keep up with; with its ULog logs, encoding each record into the writer's
    /// chunk. The writer thread's own time is in neither figure (the whole command's
    /// `wall_time_s` and `process_cpu_time_s` show it).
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

/// What every vehicle's part of a step reads besides its own state.
struct StepData {
    /// The measured fixes the step's commands come from.
    fixes: Vec<VehicleFix>,
    /// Every vehicle's command before the repulsion layer.
    commands: Vec<Command>,
    /// The repulsion layer, prepared over `fixes` in `grid`, while it is on: each vehicle's
    /// part of the step applies it to its own command (it reads only `fixes` and `grid`).
    repulsion: Option<Avoidance>,
    grid: SpatialGrid,
    time: TimeUs,
    log_now: bool,
    next: Option<TimeUs>,
}

/// Runs `scenario` to its end, handing rows to `sink`, and returns the summary.
///
/// # Panics
/// If `opts.threads` > 1 and the OS refuses the stepping threads.
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    sink: &mut dyn RowSink,
    clock: &dyn CpuClock,
) -> Result<Summary, RunError> {
    scenario.validate("scenario")?;
    run_loop(scenario, opts, sink, clock)
}

fn run_loop(
    scenario: &Scenario,
    opts: &RunOptions,
    sink: &mut dyn RowSink,
    clock: &dyn CpuClock,
) -> Result<Summary, RunError> {
    let n = scenario.vehicles;
    let dt = scenario.dt;
    let (source, starts) = CommandSource::new(&scenario.commands, n);
    let model = AirframeModel::x4();
    let tuning = scenario.controller;
    let agents: Vec<Agent> = starts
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
    let step = StepData {
        fixes: Vec::with_capacity(n),
        commands: Vec::with_capacity(n),
        repulsion: None,
        grid: SpatialGrid::default(),
        time: TimeUs::ZERO,
        log_now: false,
        next: None,
    };
    let job = |a: &mut Agent, i: usize, s: &StepData| {
        if let Some(&(mut c)) = s.commands.get(i) {
            if let Some(r) = &s.repulsion {
                r.repel(i, &s.fixes, &s.grid, &mut c.reference);
            }
            a.advance(&c, s.time, dt, s.log_now, s.next);
        }
        a.report()
    };
    let reports = agents.iter().map(Agent::report).collect();
    Crew::run(agents, reports, step, opts.threads, &job, |crew| {
        fly(scenario, opts, source, crew, sink, clock)
    })
}

/// The steps of a run on `crew`'s vehicles, and the summary.
fn fly(
    scenario: &Scenario,
    opts: &RunOptions,
    mut source: CommandSource,
    crew: &Crew<'_, Agent, StepData, Report>,
    sink: &mut dyn RowSink,
    clock: &dyn CpuClock,
) -> Result<Summary, RunError> {
    let n = scenario.vehicles;
    let dt = scenario.dt;
    let dt_us = TimeUs::from_secs_f64(dt);
    let steps = (scenario.duration / dt).round() as u64;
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
    let mut scratch = Vec::<Reference>::with_capacity(n);
    let mut samples = Vec::with_capacity(n);
    let mut looks = Vec::<Look>::with_capacity(n);
    let mut events = RunConsole::new(scenario);
    // The time of the step whose samples the metrics have yet to observe.
    let mut observed = None;
    let every = opts.log_every.max(1) as u64;
    let (start, start_wall, mut output) = (clock.now(), clock.wall(), Duration::ZERO);
    let mut output_wall = Duration::ZERO;
    for k in 0..=steps {
        let time = TimeUs(k * dt_us.0);
        let t = time.as_secs_f64();
        let log_now = k.is_multiple_of(every);
        {
            let mut guard = crew.step_mut();
            let s = &mut *guard;
            s.fixes.clear();
            crew.each_report(|r| s.fixes.push(r.fix));
            s.repulsion = source
                .commands_before_repulsion(t, &s.fixes, &mut scratch, &mut s.commands)
                .filter(|r| r.prepare(&s.fixes, &mut s.grid));
            s.time = time;
            s.log_now = log_now;
            s.next = (k < steps).then(|| TimeUs((k + 1) * dt_us.0));
        }
        // The metrics of the step before are taken while the other threads fly this one:
        // they read only that step's samples, in the same order as ever (gathered here
        // too: the crew writes this step's beside them).
        crew.step_with(|| {
            if let Some(before) = observed.take() {
                samples.clear();
                looks.clear();
                crew.each_report_before(|r| {
                    samples.push(r.sample);
                    looks.push(Look {
                        on_ground: r.sample.on_ground,
                        crash: r.crash,
                    });
                });
                metrics.observe(before, &samples);
                events.observe(TimeUs::from_secs_f64(before), &looks);
            }
        });
        if log_now {
            let (before, before_wall) = (clock.now(), clock.wall());
            crew.try_each(|i, a| sink.row(i, &a.row))?;
            output += clock.now() - before;
            output_wall += clock.wall() - before_wall;
        }
        if source.layout_version() != layout_version {
            layout_version = source.layout_version();
            let pairs = source.neighbour_pairs();
            events.layout(time, pairs.len());
            metrics.set_pairs(t, pairs.into_iter());
        }
        observed = Some(t);
        if k.is_multiple_of(100) {
            sink.progress(k, steps);
        }
    }
    if let Some(last) = observed {
        samples.clear();
        looks.clear();
        crew.each_report(|r| {
            samples.push(r.sample);
            looks.push(Look {
                on_ground: r.sample.on_ground,
                crash: r.crash,
            });
        });
        metrics.observe(last, &samples);
        events.observe(TimeUs::from_secs_f64(last), &looks);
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
    let mut crashes = Vec::new();
    crew.each(|i, a| {
        if let Some(c) = a.world.body.crash() {
            crashes.push((i, c.time.as_secs_f64(), c.speed, c.tilt.to_degrees()));
        }
    });
    Ok(Summary {
        scenario: scenario.name.clone(),
        controller: format!("{:?}", opts.controller).to_lowercase(),
        seed: opts.seed,
        dt,
        duration: scenario.duration,
        vehicles: n,
        metric_window: [window.0, window.1],
        log: LogSettings {
            format: None,
            every: opts.log_every.max(1),
        },
        separations: metrics.scored_pairs(),
        layout_changes: metrics.changes.clone(),
        closest_approach: metrics.closest,
        per_vehicle: metrics.vehicles,
        crashes,
        cpu_time_s: cpu,
        process_cpu_time_s: 0.0,
        output_cpu_time_s: output.as_secs_f64(),
        vehicle_seconds_per_cpu_second: per(cpu),
        threads: opts.threads.max(1),
        sim_wall_time_s: wall,
        vehicle_seconds_per_wall_second: per(wall),
        wall_time_s: 0.0,
    })
}
