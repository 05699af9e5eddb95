//! The simulated world of the X-4 formation: the chapter's physics, wind, faults and
//! sensors ([`physics`]), and the harness that runs autopilots against it.
//!
//! The physics is pure and deterministic: every step takes the whole state explicitly and
//! returns the next one; randomness comes only from seeded generators.

pub mod harness;
pub mod physics;
