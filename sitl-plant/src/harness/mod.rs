//! The harness: runs autopilots against the plant in lockstep, logs every step, computes
//! the figures of merit and draws the chapter's figures.

pub mod figures;
pub mod log;
pub mod metrics;
