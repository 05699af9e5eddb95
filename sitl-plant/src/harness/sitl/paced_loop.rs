//! The SITL loop on its own thread: step, pace, report, until told to stop.

use super::SitlWorld;
use super::cpu::{CpuMeter, CpuUse};
use super::pacer::Pacer;
use autopilot::link::host::HostBus;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// What the loop reports now and then.
#[derive(Debug, Clone)]
pub enum SitlReport {
    /// The achieved real-time factor over the last window.
    Rate {
        /// Simulated time, s.
        sim: f64,
        /// Achieved real-time factor.
        rtf: f64,
        /// Requested factor.
        target: f64,
        /// Times the pacer had to forgive a lag.
        slips: u64,
        /// Steps so far that ended more than one step period behind schedule.
        late: u64,
        /// Steps so far.
        steps: u64,
        /// CPU use over the window: the physics thread's and the whole process's.
        cpu: Option<CpuUse>,
    },
    /// The loop has stopped: its totals.
    Stopped(LoopStats),
    /// What the host did with a simulation request.
    Note(String),
}

/// What the paced loop did, reported when it stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopStats {
    /// Steps run.
    pub steps: u64,
    /// Steps that ended more than one step period behind schedule (never at `--speed max`).
    pub late: u64,
    /// Times the schedule was re-based after a lag beyond the pacer's debt limit.
    pub slips: u64,
    /// Simulated time reached, s.
    pub sim: f64,
    /// Wall time of the whole run, s.
    pub wall: f64,
    /// CPU use over the whole run: the physics thread's and the whole process's.
    pub cpu: Option<CpuUse>,
}

impl LoopStats {
    /// Late steps as a share of all steps.
    pub fn late_fraction(&self) -> f64 {
        self.late as f64 / self.steps.max(1) as f64
    }
}

/// Runs `world` at `speed` × real time until `stop` is set or the link side closes,
/// reporting every `every` of wall time.
pub fn run_paced(
    mut world: SitlWorld,
    mut bus: HostBus,
    speed: f64,
    stop: Arc<AtomicBool>,
    every: Duration,
    mut report: impl FnMut(SitlReport),
) -> SitlWorld {
    let mut pacer = Pacer::new(speed, world.time().as_secs_f64());
    let start = std::time::Instant::now();
    let sim0 = world.time().as_secs_f64();
    let mut last = start;
    let mut meter = CpuMeter::start();
    while !stop.load(Ordering::Relaxed) && !bus.closed() {
        world.step(&mut bus);
        for n in world.drain_notes() {
            report(SitlReport::Note(n));
        }
        let sim = world.time().as_secs_f64();
        pacer.pace(sim);
        if last.elapsed() >= every {
            last = std::time::Instant::now();
            let (rtf, _) = pacer.window(sim);
            let (steps, late) = pacer.late_steps();
            report(SitlReport::Rate {
                sim,
                rtf,
                target: speed,
                slips: pacer.slips(),
                late,
                steps,
                cpu: meter.lap(),
            });
        }
    }
    let (steps, late) = pacer.late_steps();
    report(SitlReport::Stopped(LoopStats {
        steps,
        late,
        slips: pacer.slips(),
        sim: world.time().as_secs_f64() - sim0,
        wall: start.elapsed().as_secs_f64(),
        cpu: meter.total(),
    }));
    world
}
