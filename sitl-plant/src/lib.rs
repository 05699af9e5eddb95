//! The simulated world of the X-4 formation: the chapter's physics, wind, faults and
//! sensors ([`physics`]), and the harness that runs autopilots against it.
//!
//! The physics is pure and deterministic: every step takes the whole state explicitly and
//! returns the next one; randomness comes only from seeded generators.
//!
//! The harness flies autopilots in that world in lockstep: headless as fast as the CPU
//! allows ([`harness::run()`], what `x4 sim` runs), or paced behind the vehicles' MAVLink
//! endpoints with the formation leader beside them ([`harness::sitl::swarm::Swarm`], what
//! `x4 sitl` runs). The `x4` command itself, with its plots, is the `x4-cli` crate.
//!
//! Flying a built-in scenario headless and reading its log rows in memory:
//!
//! ```
//! use sitl_plant::harness::log::col;
//! use sitl_plant::harness::{MemorySink, NoClock, RunOptions, builtin, run};
//!
//! let scenario = builtin("hover", None).expect("a built-in scenario");
//! let mut rows = MemorySink { rows: Vec::new() };
//! let summary = run(&scenario, &RunOptions::default(), &mut rows, &NoClock).unwrap();
//! assert_eq!(summary.vehicles, 1);
//! // the X-4 took off and hovers 2 m up (NED: z is down) at the end
//! let last = rows.rows[0].last().unwrap();
//! assert!((last[col("z")] + 2.0).abs() < 0.05, "z = {}", last[col("z")]);
//! ```

pub mod console;
pub mod harness;
pub mod physics;
