//! The SITL loop on its own thread: step, pace, report, until told to stop.

use super::sitl::SitlWorld;
use super::sitl_pacing::Pacer;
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
    },
    /// What the host did with a simulation request.
    Note(String),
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
    let mut last = std::time::Instant::now();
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
            report(SitlReport::Rate {
                sim,
                rtf,
                target: speed,
                slips: pacer.slips(),
            });
        }
    }
    world
}
