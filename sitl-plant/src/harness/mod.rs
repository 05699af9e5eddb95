//! The harness: runs autopilots against the plant in lockstep, logs every step, computes
//! the figures of merit (the `x4` binary draws the chapter's figures from them).

pub mod builtin;
pub mod log;
pub mod metrics;
pub mod run;
pub mod scenario;
pub mod setpoint_program;
pub mod sitl;
pub mod sweep;
pub mod world;

pub use builtin::{BUILTIN, builtin};
pub use run::{CpuClock, MemorySink, NoClock, RowSink, RunOptions, Summary, run};
pub use scenario::{Commands, Scenario, ScenarioError};
