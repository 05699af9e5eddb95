//! Turns a scenario's command program into every vehicle's setpoint at each step.

use super::metrics::neighbour_pairs;
use super::scenario::{Commands, StepCommand};
use autopilot::formation::{
    Avoidance, Formation, FormationPlan, LeaderPath, Quintic, Reference, VehicleFix,
};
use nalgebra::Vector3;

/// A vehicle's position command with its heading.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Position, velocity and acceleration feed-forward, NED.
    pub reference: Reference,
    /// Heading, rad clockwise from north.
    pub yaw: f64,
}

/// The command generator of a run.
#[derive(Debug, Clone)]
pub enum CommandSource {
    /// A formation flight.
    Formation(Box<Formation>),
    /// Take-off, then raw steps about the hover point.
    Steps {
        /// Where the vehicle starts, on the ground.
        origin: Vector3<f64>,
        /// Take-off altitude, m.
        altitude: f64,
        /// Quintic climb duration, s.
        climb_time: f64,
        /// The steps in time order.
        steps: Vec<StepCommand>,
    },
}

impl CommandSource {
    /// The generator for a scenario's program and `n` vehicles; also returns where each
    /// vehicle starts.
    pub fn new(commands: &Commands, n: usize) -> (CommandSource, Vec<Vector3<f64>>) {
        match commands {
            Commands::Formation {
                geometry,
                path,
                schedule,
                events,
                transition_time,
                frame,
                avoidance,
            } => {
                let origin = match path {
                    LeaderPath::Sinusoid(p) => Vector3::from(p.origin),
                    LeaderPath::Hover { origin, .. } => Vector3::from(*origin),
                };
                let holds = FormationPlan::ground_starts(geometry, origin, n);
                let plan = FormationPlan {
                    geometry: *geometry,
                    path: *path,
                    schedule: *schedule,
                    holds: holds.clone(),
                    events: events.clone(),
                    transition_time: *transition_time,
                    frame: *frame,
                    avoidance: *avoidance,
                };
                (
                    CommandSource::Formation(Box::new(Formation::new(plan))),
                    holds,
                )
            }
            Commands::Steps {
                takeoff_altitude,
                climb_time,
                steps,
            } => {
                let origin = Vector3::zeros();
                let src = CommandSource::Steps {
                    origin,
                    altitude: *takeoff_altitude,
                    climb_time: *climb_time,
                    steps: steps.clone(),
                };
                (src, vec![origin; n])
            }
        }
    }

    /// A number that changes whenever the formation is rebuilt, so callers know when to
    /// ask for [`CommandSource::neighbour_pairs`] again.
    pub fn layout_version(&self) -> usize {
        match self {
            CommandSource::Formation(f) => f.layout_count(),
            CommandSource::Steps { .. } => 0,
        }
    }

    /// The neighbour pairs of the formation as it now stands, by vehicle, with their
    /// nominal distance (none for a single vehicle or the step program).
    pub fn neighbour_pairs(&self) -> Vec<(usize, usize, f64)> {
        match self {
            CommandSource::Formation(f) => {
                let layout = f.layout();
                neighbour_pairs(layout.members.len())
                    .into_iter()
                    .map(|(a, b)| {
                        (
                            layout.members[a],
                            layout.members[b],
                            layout.geometry.spacing,
                        )
                    })
                    .collect()
            }
            CommandSource::Steps { .. } => Vec::new(),
        }
    }

    /// Every vehicle's command at time `t` from the measured `fixes`, before the
    /// formation's repulsion layer: returns that layer's settings (none for the step
    /// program), for the caller to prepare once ([`Avoidance::prepare`]) and apply to each vehicle's command
    /// ([`Avoidance::repel`]) on whichever thread flies that vehicle.
    pub fn commands_before_repulsion(
        &mut self,
        t: f64,
        fixes: &[VehicleFix],
        scratch: &mut Vec<Reference>,
        out: &mut Vec<Command>,
    ) -> Option<Avoidance> {
        out.clear();
        match self {
            CommandSource::Formation(formation) => {
                formation.commands_before_repulsion(t, fixes, scratch);
                out.extend(scratch.iter().map(|&reference| Command {
                    reference,
                    yaw: 0.0,
                }));
                Some(formation.plan().avoidance)
            }
            CommandSource::Steps {
                origin,
                altitude,
                climb_time,
                steps,
            } => {
                let (origin, altitude) = (*origin, *altitude);
                let q = Quintic::at(t, *climb_time);
                let mut c = Command {
                    reference: Reference {
                        position: origin + Vector3::new(0.0, 0.0, -altitude * q.value),
                        velocity: Vector3::new(0.0, 0.0, -altitude * q.rate),
                        acceleration: Vector3::new(0.0, 0.0, -altitude * q.accel),
                    },
                    yaw: 0.0,
                };
                if let Some(s) = steps.iter().rev().find(|s| t >= s.at) {
                    c.reference = Reference::hold(
                        origin + Vector3::new(0.0, 0.0, -altitude) + Vector3::from(s.offset),
                    );
                    c.yaw = s.yaw_deg.to_radians();
                }
                out.extend(std::iter::repeat_n(c, fixes.len()));
                None
            }
        }
    }
}
