//! `x4 sim`: one scenario headless, as fast as the CPU allows.

use crate::CliError;
use crate::figures::{
    NominalPair, big_formation_figures, formation_animation, formation_figures, vehicle_figures,
};
use anyhow::Context;
use autopilot::control::ControllerKind;
use autopilot::formation::FormationChange;
use indicatif::ProgressBar;
use sitl_plant::harness::log::{LogFormat, LogSet, Row};
use sitl_plant::harness::metrics::neighbour_pairs;
use sitl_plant::harness::scenario::Commands;
use sitl_plant::harness::{BUILTIN, CpuClock, RowSink, RunOptions, Scenario, builtin, run};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::{Duration, Instant};

/// The signal that asked the run to stop (0: none yet).
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Catches SIGINT and SIGTERM on a thread of its own, so a run ends at the next step
/// boundary with every CSV complete and flushed instead of dying mid-line; the process then
/// exits 128 + the signal's number (130 for SIGINT, 143 for SIGTERM), as a shell expects.
fn catch_signals() {
    let catcher = std::thread::Builder::new()
        .name("x4-sim-signals".into())
        .spawn(|| {
            let Ok(rt) = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
            else {
                return;
            };
            rt.block_on(async {
                #[cfg(unix)]
                {
                    use tokio::signal::unix::{SignalKind, signal};
                    let (Ok(mut int), Ok(mut term)) = (
                        signal(SignalKind::interrupt()),
                        signal(SignalKind::terminate()),
                    ) else {
                        return;
                    };
                    let n = tokio::select! {
                        _ = int.recv() => 2,
                        _ = term.recv() => 15,
                    };
                    STOP_SIGNAL.store(n, Ordering::Relaxed);
                }
                #[cfg(not(unix))]
                if tokio::signal::ctrl_c().await.is_ok() {
                    STOP_SIGNAL.store(2, Ordering::Relaxed);
                }
            });
        });
    if let Err(e) = catcher {
        tracing::warn!("SIGINT and SIGTERM not caught ({e}): a signal ends the run at once");
    }
}

/// Arguments of `x4 sim`.
#[derive(clap::Args, Debug)]
pub struct SimArgs {
    /// A built-in scenario name (see --list) or a scenario TOML file.
    #[arg(default_value = "paper")]
    scenario: String,
    /// Number of vehicles (the `formation` scenario).
    #[arg(long)]
    vehicles: Option<usize>,
    /// Flight controller of every vehicle.
    #[arg(long, value_enum, default_value_t = Controller::Smdo)]
    controller: Controller,
    /// Output folder (default out/<scenario>-<controller>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of turbulence and sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Log every K-th step.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    log_every: u64,
    /// Format of the per-vehicle logs: `csv` (vehicle-<i>.csv, its columns listed in
    /// docs/architecture.md) or `ulog` (vehicle-<i>.ulg, PX4's binary log: the same columns
    /// as floats, for every step of a swarm).
    #[arg(long, value_enum, default_value_t = LogFormat::Csv)]
    log_format: LogFormat,
    /// Step the vehicles on N threads within each step (1: serial; results are bit-for-bit
    /// the same). Pays for large swarms only.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    threads: u64,
    /// Skip drawing figures.
    #[arg(long)]
    no_figures: bool,
    /// Draw figures/formation.gif, the flight top-down, whatever the number of vehicles
    /// (drawn by default beyond ten, where it is the formation's main view; for a few
    /// vehicles it costs several times the flight).
    #[arg(long)]
    gif: bool,
    /// Times of the top-down snapshots drawn for more than ten vehicles, s, comma-separated
    /// (default: the start, a third, two thirds and the end of the flight).
    #[arg(long, value_delimiter = ',', value_name = "T")]
    snapshots: Vec<f64>,
    /// List the built-in scenarios and exit.
    #[arg(long)]
    list: bool,
    /// Run the robustness matrix (hover and step, mass and inertia ±20 %, 10 Dryden seeds,
    /// sensor noise) in parallel and print its table, instead of one scenario.
    #[arg(long, conflicts_with_all = ["seeds", "list"])]
    sweep: bool,
    /// Run this many seeds of the scenario with Dryden light turbulence added, in parallel;
    /// print mean, median, 95th percentile and worst of every figure; write every run's
    /// summary (monte-carlo.json), what the runs are (shard.json) and the figures' distributions
    /// across seeds (figures/*-ecdf.png|svg), but no logs.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: Option<u64>,
    /// The first seed of --seeds: runs seeds K … K+N−1, one shard of a larger run (a job
    /// array's task) that --merge puts together with the others.
    #[arg(long, value_name = "K", default_value_t = 0, requires = "seeds")]
    first_seed: u64,
    /// Put the output folders of --seeds runs (shards) together into the table, monte-carlo.json
    /// and figures of one run of all their seeds, byte for byte; the shards must be one
    /// scenario and controller flown by this version of x4, with every seed from the first to
    /// the last exactly once. Writes into --out (default out/<scenario>-<controller>-seeds/).
    #[arg(long, value_name = "SHARD_DIR", num_args = 1.., conflicts_with_all = [
        "scenario", "vehicles", "controller", "seed", "log_every", "log_format", "threads",
        "list", "sweep", "seeds",
    ])]
    merge: Vec<PathBuf>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum Controller {
    /// The chapter's sliding-mode controllers with disturbance observers.
    Smdo,
    /// The PX4-style cascaded PID baseline.
    Pid,
}

impl From<Controller> for ControllerKind {
    fn from(c: Controller) -> Self {
        match c {
            Controller::Smdo => ControllerKind::Smdo,
            Controller::Pid => ControllerKind::Pid,
        }
    }
}

/// CPU time of the calling thread (a serial run) or of the whole process (a run stepping
/// vehicles on a pool: the workers' time counts too), so `summary.json` reports the
/// simulation's own cost; and wall time, so the pool's speed-up shows.
struct RunClock {
    process: bool,
    origin: Instant,
}

impl CpuClock for RunClock {
    fn now(&self) -> Duration {
        if self.process {
            cpu_time::ProcessTime::now().as_duration()
        } else {
            cpu_time::ThreadTime::now().as_duration()
        }
    }

    fn wall(&self) -> Duration {
        self.origin.elapsed()
    }
}

/// Writes the logs, keeps a decimated copy for figures, and drives the progress bar.
struct OutputSink {
    logs: LogSet,
    trace: Vec<Vec<Row>>,
    trace_every: usize,
    seen: Vec<usize>,
    bar: Option<ProgressBar>,
}

impl RowSink for OutputSink {
    fn row(&mut self, vehicle: usize, row: &Row) -> std::io::Result<()> {
        // stop between steps (vehicle 0 comes first), so every log ends on the same step
        if vehicle == 0 && STOP_SIGNAL.load(Ordering::Relaxed) != 0 {
            return Err(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                "stopped by a signal",
            ));
        }
        self.logs.write(vehicle, row)?;
        if self.seen[vehicle].is_multiple_of(self.trace_every) {
            self.trace[vehicle].push(*row);
        }
        self.seen[vehicle] += 1;
        Ok(())
    }

    fn progress(&mut self, done: u64, total: u64) {
        if let Some(b) = &self.bar {
            b.set_length(total);
            b.set_position(done);
        }
    }
}

fn load(args: &SimArgs) -> Result<Scenario, CliError> {
    if let Some(s) = builtin(&args.scenario, args.vehicles) {
        return Ok(s);
    }
    let path = Path::new(&args.scenario);
    if path.extension().is_some_and(|e| e == "toml") || path.exists() {
        let mut s = Scenario::from_toml_file(path).map_err(CliError::usage)?;
        if let Some(n) = args.vehicles {
            s.vehicles = n;
            s.validate(&args.scenario).map_err(CliError::usage)?;
        }
        return Ok(s);
    }
    let names: Vec<&str> = BUILTIN.iter().map(|b| b.0).collect();
    Err(CliError::usage(anyhow::anyhow!(
        "unknown scenario `{}`: not a built-in ({}) and not a file",
        args.scenario,
        names.join(", ")
    )))
}

impl SimArgs {
    /// Whether this is many runs at once (`--seeds`, `--sweep`, `--merge`) rather than one.
    pub fn is_batch(&self) -> bool {
        self.seeds.is_some() || self.sweep || !self.merge.is_empty()
    }
}

/// Runs `x4 sim`.
pub fn main(args: SimArgs) -> Result<(), CliError> {
    if args.list {
        for (name, about) in BUILTIN {
            say!("{name:<15} {about}");
        }
        return Ok(());
    }
    let wall = Instant::now();
    let controller: ControllerKind = args.controller.into();
    let lower = format!("{controller:?}").to_lowercase();
    if !args.merge.is_empty() {
        return crate::batch::merge(&args.merge, args.out.clone(), !args.no_figures);
    }
    if args.sweep {
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{lower}")));
        let opts = RunOptions {
            controller,
            seed: args.seed,
            log_every: 1,
            threads: 1,
        };
        return crate::batch::sweep(&opts, &out);
    }
    let scenario = load(&args)?;
    let snapshots = snapshot_times(&args.snapshots, scenario.duration)?;
    if let Some(n) = args.seeds {
        let out = args.out.clone().unwrap_or_else(|| {
            PathBuf::from("out").join(format!("{}-{lower}-seeds", scenario.name))
        });
        let opts = RunOptions {
            controller,
            seed: 0,
            log_every: 1,
            threads: 1,
        };
        return crate::batch::seeds(&scenario, args.first_seed, n, &opts, &out, !args.no_figures);
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(format!(
            "{}-{}",
            scenario.name,
            format!("{controller:?}").to_lowercase()
        ))
    });
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let n = scenario.vehicles;
    let logs = LogSet::create(&out, n, args.log_format).context("creating the logs")?;
    let steps_logged = (scenario.duration / scenario.dt / args.log_every as f64) as usize + 1;
    // Figures need about 1000 points per vehicle; large swarms keep fewer in memory.
    let trace_every = (steps_logged / 1000).max(1) * (n / 100).max(1);
    let bar = crate::progress::on_terminal(
        0,
        crate::progress::STEPS,
        format!("{} ({n} vehicles)", scenario.name),
    );
    let mut sink = OutputSink {
        logs,
        trace: vec![Vec::new(); n],
        trace_every,
        seen: vec![0; n],
        bar,
    };
    let opts = RunOptions {
        controller,
        seed: args.seed,
        log_every: args.log_every as usize,
        threads: args.threads as usize,
    };
    let clock = RunClock {
        process: opts.threads > 1,
        origin: Instant::now(),
    };
    catch_signals();
    let events = std::fs::File::create(out.join("events.jsonl"))
        .with_context(|| format!("creating {}", out.join("events.jsonl").display()))?;
    let result = crate::console::with_events_file(events, "warn", || {
        run(&scenario, &opts, &mut sink, &clock)
    });
    let OutputSink {
        logs,
        trace,
        seen,
        bar,
        ..
    } = sink;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    logs.finish().context("writing the logs")?;
    let signal = STOP_SIGNAL.load(Ordering::Relaxed);
    if result.is_err() && signal != 0 {
        let rows = seen.first().copied().unwrap_or(0);
        eprintln!(
            "x4 sim: stopped by signal {signal} after {rows} logged steps; the logs in {} are complete and flushed (no summary or figures)",
            out.display()
        );
        std::process::exit(128 + signal);
    }
    let mut summary = result?;
    if !args.no_figures {
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir)?;
        for (i, rows) in trace.iter().enumerate().take(if n <= 10 { n } else { 0 }) {
            let name = if i == 0 {
                "leader".to_string()
            } else {
                format!("follower {i}")
            };
            vehicle_figures(&dir, i, &name, rows).map_err(|e| anyhow::anyhow!("figures: {e}"))?;
        }
        let spacing = summary
            .separations
            .first()
            .map(|p| p.nominal)
            .unwrap_or(0.0);
        formation_figures(&dir, &trace, &neighbour_pairs(n), spacing)
            .map_err(|e| anyhow::anyhow!("figures: {e}"))?;
        let leader_at = leader_timeline(&scenario);
        if n > 10 {
            let pairs: Vec<NominalPair> = summary
                .separations
                .iter()
                .map(|p| NominalPair {
                    pair: p.pair,
                    nominal: p.nominal,
                })
                .collect();
            big_formation_figures(&dir, &trace, &pairs, &snapshots, &leader_at)
                .map_err(|e| anyhow::anyhow!("figures: {e}"))?;
        }
        if n > 10 || args.gif {
            formation_animation(&dir, &trace, &leader_at)
                .map_err(|e| anyhow::anyhow!("figures: {e}"))?;
        }
    }
    summary.log.format = Some(args.log_format);
    summary.wall_time_s = wall.elapsed().as_secs_f64();
    summary.process_cpu_time_s = cpu_time::ProcessTime::now().as_duration().as_secs_f64();
    let json = serde_json::to_string_pretty(&summary)?;
    std::fs::write(out.join("summary.json"), &json)?;
    print_summary(&summary, &out);
    Ok(())
}

/// `--snapshots`, checked against the flight's `duration`; when none are given, the start,
/// a third, two thirds and the end.
fn snapshot_times(asked: &[f64], duration: f64) -> Result<Vec<f64>, CliError> {
    if asked.is_empty() {
        return Ok((0..4).map(|k| duration * k as f64 / 3.0).collect());
    }
    if let Some(bad) = asked
        .iter()
        .find(|t| !(t.is_finite() && (0.0..=duration).contains(*t)))
    {
        return Err(CliError::usage(anyhow::anyhow!(
            "--snapshots {bad}: a snapshot time must be within the flight, 0 to {duration} s"
        )));
    }
    Ok(asked.to_vec())
}

/// Which vehicle leads at a time: vehicle 0, then each new leader the scenario's formation
/// changes name, from the change on.
fn leader_timeline(scenario: &Scenario) -> impl Fn(f64) -> usize + use<> {
    let changes: Vec<(f64, usize)> = match &scenario.commands {
        Commands::Formation { events, .. } => events
            .iter()
            .filter_map(|e| match e.change {
                FormationChange::Leader { vehicle } => Some((e.at, vehicle)),
                _ => None,
            })
            .collect(),
        Commands::Steps { .. } => Vec::new(),
    };
    move |t| {
        changes
            .iter()
            .take_while(|(at, _)| *at <= t)
            .last()
            .map_or(0, |&(_, v)| v)
    }
}

fn print_summary(s: &sitl_plant::harness::Summary, out: &Path) {
    say!(
        "{} with {} — {} vehicles, {} s at dt {} s",
        s.scenario,
        s.controller,
        s.vehicles,
        s.duration,
        s.dt
    );
    say!(
        "position error over t ∈ [{}, {}] s:",
        s.metric_window[0],
        s.metric_window[1]
    );
    for v in s.per_vehicle.iter().take(12) {
        let tumble = v
            .tumbled_at
            .map(|t| format!("  TUMBLED at {t:.2} s"))
            .unwrap_or_default();
        say!(
            "  vehicle {:>3}: RMS {:.4} m, max {:.4} m, torque at limit {:.2} s{}",
            v.vehicle,
            v.position_error.rms,
            v.position_error.max,
            v.torque_saturation_time,
            tumble
        );
    }
    for p in s.separations.iter().take(12) {
        say!(
            "  separation {}–{}: RMS error {:.4} m, max {:.4} m",
            p.pair.0,
            p.pair.1,
            p.error.rms,
            p.error.max
        );
    }
    say!(
        "simulation CPU {:.3} s ({:.0} vehicle-s per CPU-s) and wall {:.3} s on {} thread(s); \
         whole command {:.2} s, process CPU {:.2} s; output in {}",
        s.cpu_time_s,
        s.vehicle_seconds_per_cpu_second,
        s.sim_wall_time_s,
        s.threads,
        s.wall_time_s,
        s.process_cpu_time_s,
        out.display()
    );
}
