//! Formation flight: the chapter's triangular patterns and its three strategies.
//!
//! - [`FormationGeometry`] places slots on an equilateral lattice in 3-D (every nearest
//!   neighbour at distance d, rows stepping by h vertically), for any number of vehicles.
//! - [`LeaderPath`] is the leader's "Tracking" command: the chapter's sinusoid with a smooth
//!   take-off and speed ramp, or a hold.
//! - [`placement`] and [`anti_collision`] are the followers' strategies; [`FormationPlan`]
//!   describes a flight (staggered start, leader reassignment, reconfiguration, joins and
//!   leaves, the repulsion layer) and [`Formation`] flies it: the whole reference graph in
//!   one pass per step.
//!
//! Everything here is pure: commands are functions of time and of the measured positions
//! and velocities passed in.

mod assignment;
mod avoidance;
mod lattice;
mod layout;
mod path;
mod plan;
mod smoothstep;
mod strategy;
mod transition;
mod turn;

#[cfg(test)]
mod plan_tests;
#[cfg(test)]
mod runtime_tests;

pub use assignment::least_cost_assignment;
pub use avoidance::{Avoidance, SpatialGrid};
pub use lattice::{FormationGeometry, SlotIndex};
pub use layout::{ENTRY_CLIMB_SPEED, FrameAlign, Layout, LayoutInputs, Role, blend, entry_time};
pub use path::{LeaderPath, SinusoidPath};
pub use plan::{
    Formation, FormationChange, FormationEvent, FormationPlan, StartSchedule, reassign,
};
pub use smoothstep::Quintic;
pub use strategy::{anti_collision, placement};
pub use turn::{TurnBlend, TurnStep};

use nalgebra::Vector3;

/// A kinematic reference: where a vehicle should be, how fast it should move and the
/// acceleration to feed forward, in the world frame (NED).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// Commanded position, m.
    pub position: Vector3<f64>,
    /// Commanded velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Commanded acceleration (feed-forward), m/s².
    pub acceleration: Vector3<f64>,
}

impl Reference {
    /// Stand still at `position`.
    pub fn hold(position: Vector3<f64>) -> Self {
        Reference {
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        }
    }
}

/// What the formation knows of one vehicle at this step (from its own telemetry).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleFix {
    /// Measured position, world NED, m.
    pub position: Vector3<f64>,
    /// Measured ground velocity, world NED, m/s.
    pub velocity: Vector3<f64>,
}
