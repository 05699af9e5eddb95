//! CPU use of the SITL loop over a window of wall time: the physics thread's own and the whole
//! process's (every thread: physics, the link's runtime, the formation leader).
//!
//! The clocks belong to the shell around the simulation, as the pacer's wall clock does: the
//! flight code never reads them.

use cpu_time::{ProcessTime, ThreadTime};
use std::time::{Duration, Instant};

/// CPU time used over a window, as a percentage of one core (100 = one core busy all along;
/// the process can reach 100 × the number of cores).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CpuUse {
    /// The thread that took the readings (the physics thread), % of one core.
    pub thread: f64,
    /// The whole process, user + system time of all its threads, % of one core.
    pub process: f64,
}

impl CpuUse {
    /// "CPU physics 4.2 %, process 5.7 % of one core", or why there is no figure (one
    /// decimal: a small swarm's physics takes a few per cent).
    pub fn describe(use_: Option<Self>) -> String {
        match use_ {
            Some(c) => format!(
                "CPU physics {:.1} %, process {:.1} % of one core",
                c.thread, c.process
            ),
            None => "CPU use unavailable (no CPU clock)".to_string(),
        }
    }
}

/// One reading of the three clocks.
#[derive(Debug, Clone, Copy)]
struct Reading {
    wall: Instant,
    thread: Duration,
    process: Duration,
}

impl Reading {
    fn now() -> Option<Self> {
        Some(Self {
            thread: ThreadTime::try_now().ok()?.as_duration(),
            process: ProcessTime::try_now().ok()?.as_duration(),
            wall: Instant::now(),
        })
    }

    fn since(&self, earlier: &Self) -> Option<CpuUse> {
        let wall = self.wall.duration_since(earlier.wall).as_secs_f64();
        let share =
            |now: Duration, then: Duration| 100.0 * now.saturating_sub(then).as_secs_f64() / wall;
        (wall > 0.0).then(|| CpuUse {
            thread: share(self.thread, earlier.thread),
            process: share(self.process, earlier.process),
        })
    }
}

/// CPU use since the start and since the last lap, read on the thread to be measured.
#[derive(Debug, Clone, Copy)]
pub struct CpuMeter {
    start: Option<Reading>,
    last: Option<Reading>,
}

impl CpuMeter {
    /// Starts measuring the calling thread and its process.
    pub fn start() -> Self {
        let r = Reading::now();
        Self { start: r, last: r }
    }

    /// CPU use since the last lap (or the start); starts the next window. `None` if a clock
    /// cannot be read or no wall time has passed.
    pub fn lap(&mut self) -> Option<CpuUse> {
        let now = Reading::now();
        let used = now.zip(self.last).and_then(|(n, l)| n.since(&l));
        self.last = now;
        used
    }

    /// CPU use since the start. Call it on the thread that started the meter.
    pub fn total(&self) -> Option<CpuUse> {
        Reading::now()
            .zip(self.start)
            .and_then(|(n, s)| n.since(&s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_busy_thread_uses_about_one_core_and_the_process_at_least_as_much() {
        let mut m = CpuMeter::start();
        let t0 = Instant::now();
        let mut x = 0u64;
        while t0.elapsed() < Duration::from_millis(200) {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let c = m.lap().expect("CPU clocks on this platform");
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
        // A spinning thread is on a core for the whole window unless the machine is
        // oversubscribed; it cannot be on more than one.
        assert!(c.thread > 0.0 && c.thread <= 101.0, "{c:?}");
        assert!(
            c.process >= c.thread - 1.0 && c.process <= 100.0 * cores + 1.0,
            "{c:?}"
        );
        assert!(m.total().is_some());
    }

    #[test]
    fn a_sleeping_thread_uses_almost_nothing() {
        let mut m = CpuMeter::start();
        std::thread::sleep(Duration::from_millis(100));
        let c = m.lap().expect("CPU clocks on this platform");
        assert!(c.thread < 20.0, "{c:?}");
    }
}
