//! Pacing the lockstep loop at K × real time: the only code of the simulator that sleeps.
//!
//! Sleep-debt accounting: the pacer compares simulated time with the wall clock and sleeps
//! only once the simulation is ahead by more than [`LEAD`] plus a millisecond (so a 1 kHz
//! loop does not call `sleep` every step), and wakes while still [`LEAD`] ahead; when it
//! falls behind it does not sleep at all, and if it falls more than [`MAX_DEBT`] behind (a
//! stall) it forgives the debt instead of sprinting to catch up. The achieved real-time
//! factor is measured over windows of wall time.
//!
//! A step is *late* when it ends more than one step period (its simulated length over the
//! speed) behind its wall-clock schedule: the lockstep promise is that every step is done
//! within its own period, and the late count measures how often it was not.

use std::time::{Duration, Instant};

/// How far ahead of its wall-clock schedule the simulation is kept: the pacer wakes this
/// early, so the scheduler's wake-up latency on a busy machine does not make steps late.
pub const LEAD: Duration = Duration::from_millis(4);

/// The largest lag the pacer tries to catch up; beyond it the schedule is re-based.
pub const MAX_DEBT: Duration = Duration::from_millis(250);

/// Paces simulated time against the wall clock.
#[derive(Debug, Clone)]
pub struct Pacer {
    speed: f64,
    origin: Instant,
    sim_origin: f64,
    window_start: (Instant, f64),
    slips: u64,
    last_sim: f64,
    steps: u64,
    late: u64,
}

impl Pacer {
    /// A pacer running `speed` simulated seconds per wall second from simulated time `sim`.
    pub fn new(speed: f64, sim: f64) -> Self {
        let now = Instant::now();
        Pacer {
            speed: speed.max(1e-3),
            origin: now,
            sim_origin: sim,
            window_start: (now, sim),
            slips: 0,
            last_sim: sim,
            steps: 0,
            late: 0,
        }
    }

    /// Call after each step with the simulated time reached: sleeps while ahead of schedule.
    pub fn pace(&mut self, sim: f64) {
        self.steps += 1;
        if self.speed.is_infinite() {
            // `--speed max`: never sleep, never count slips or late steps.
            return;
        }
        let target = Duration::from_secs_f64(((sim - self.sim_origin) / self.speed).max(0.0));
        let elapsed = self.origin.elapsed();
        let period = Duration::from_secs_f64(((sim - self.last_sim) / self.speed).max(0.0));
        self.last_sim = sim;
        if elapsed > target + period {
            self.late += 1;
        }
        if target > elapsed {
            // sleep only what exceeds the lead, so a late wake-up (another thread had the
            // core) eats into the lead instead of making the next steps late
            let ahead = target - elapsed;
            if ahead > LEAD + Duration::from_millis(1) {
                std::thread::sleep(ahead - LEAD);
            }
        } else if elapsed - target > MAX_DEBT {
            self.origin = Instant::now() - target;
            self.slips += 1;
        }
    }

    /// The real-time factor achieved since the last call (simulated s per wall s), with the
    /// wall time it covers.
    pub fn window(&mut self, sim: f64) -> (f64, Duration) {
        let now = Instant::now();
        let wall = now - self.window_start.0;
        let rtf = (sim - self.window_start.1) / wall.as_secs_f64().max(1e-9);
        self.window_start = (now, sim);
        (rtf, wall)
    }

    /// How often the schedule was re-based because the simulation fell too far behind.
    pub fn slips(&self) -> u64 {
        self.slips
    }

    /// Steps run so far, and how many of them ended more than a step period late.
    pub fn late_steps(&self) -> (u64, u64) {
        (self.steps, self.late)
    }
}

#[cfg(test)]
mod tests {
    use super::Pacer;

    #[test]
    fn at_speed_max_every_step_is_counted_and_none_is_late() {
        // `x4 sitl --speed max` prints "physics: N steps" at exit: the steps it ran.
        let mut p = Pacer::new(f64::INFINITY, 0.0);
        for k in 1..=2_000 {
            p.pace(k as f64 * 1e-3);
        }
        assert_eq!(p.late_steps(), (2_000, 0));
        assert_eq!(p.slips(), 0);
    }
}
