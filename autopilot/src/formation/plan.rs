//! A whole formation flight: the initial staggered start, then changes in flight (a new
//! leader, a new shape, vehicles joining and leaving) with smooth transitions, and the
//! collision-avoidance layer on top.

use super::layout::{FrameAlign, Layout, LayoutInputs, blend};
use super::{
    Avoidance, FormationGeometry, LeaderPath, Quintic, Reference, SlotIndex, SpatialGrid,
    VehicleFix, least_cost_assignment,
};
use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// The chapter's staggered start: followers hold their start position, then blend into
/// their slot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSchedule {
    /// Time Placement followers wait at their start position, s (the chapter: 1).
    pub placement_hold: f64,
    /// Time Anti-Collision followers wait, s (the chapter: 2).
    pub anti_collision_hold: f64,
    /// Duration of the Placement followers' blend into the slot, s.
    pub placement_blend: f64,
    /// Duration of the Anti-Collision followers' blend into the slot, s.
    pub anti_collision_blend: f64,
}

impl Default for StartSchedule {
    /// The chapter's holds; blend durations from the tuning recipe (§8.2).
    fn default() -> Self {
        StartSchedule {
            placement_hold: 1.0,
            anti_collision_hold: 2.0,
            placement_blend: 2.93,
            anti_collision_blend: 3.82,
        }
    }
}

/// A change of the formation in flight (the chapter's "possible extensions").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FormationChange {
    /// `vehicle` becomes the leader and takes over the path; the others are reassigned to
    /// the slots around it with the least total travel.
    Leader {
        /// The new leader.
        vehicle: usize,
    },
    /// The shape changes (spacing, vertical separation).
    Geometry {
        /// The new shape.
        geometry: FormationGeometry,
    },
    /// `vehicle` joins (it must be flying or ready to); slots are reassigned with least travel.
    Join {
        /// The vehicle.
        vehicle: usize,
    },
    /// `vehicle` leaves and holds where it is; the rest close up with least travel.
    Leave {
        /// The vehicle.
        vehicle: usize,
    },
}

/// A change at a time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationEvent {
    /// When, s.
    pub at: f64,
    /// What, e.g. `change = { kind = "leader", vehicle = 2 }` in a scenario file.
    pub change: FormationChange,
}

/// The fastest a vehicle is asked to fly while it moves to a new slot in a transition, m/s.
const CATCH_UP_SPEED: f64 = 6.0;

/// A whole formation flight, as data.
#[derive(Debug, Clone, PartialEq)]
pub struct FormationPlan {
    /// The initial slot lattice.
    pub geometry: FormationGeometry,
    /// The leader's Tracking command.
    pub path: LeaderPath,
    /// Holds and blends of the followers at the start.
    pub schedule: StartSchedule,
    /// Where each vehicle waits before joining (its start position), NED, m.
    pub holds: Vec<Vector3<f64>>,
    /// Changes in flight, in time order.
    pub events: Vec<FormationEvent>,
    /// Shortest duration of the smooth transition after each change, s (longer when a
    /// vehicle has far to go).
    pub transition_time: f64,
    /// Orientation of the slots.
    pub frame: FrameAlign,
    /// The repulsion layer.
    pub avoidance: Avoidance,
}

impl FormationPlan {
    /// The chapter's kind of flight: all `holds.len()` vehicles in the initial triangle,
    /// no changes, world-aligned, no repulsion.
    pub fn simple(
        geometry: FormationGeometry,
        path: LeaderPath,
        schedule: StartSchedule,
        holds: Vec<Vector3<f64>>,
    ) -> Self {
        FormationPlan {
            geometry,
            path,
            schedule,
            holds,
            events: Vec::new(),
            transition_time: 3.0,
            frame: FrameAlign::World,
            avoidance: Avoidance::off(),
        }
    }

    /// Start positions for `n` vehicles: each on the ground (at `origin`'s height) below
    /// its slot as seen from the leader at `origin`.
    pub fn ground_starts(
        geometry: &FormationGeometry,
        origin: Vector3<f64>,
        n: usize,
    ) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                let mut p = origin + geometry.slot_offset(SlotIndex::of_vehicle(i));
                p.z = origin.z;
                p
            })
            .collect()
    }
}

/// A formation flight in progress: the plan plus what it has become (layouts, who left
/// where), stepped once per control step.
#[derive(Debug, Clone)]
pub struct Formation {
    plan: FormationPlan,
    /// Layouts since the last completed transition, with the time each began and how long
    /// its transition lasts; the command blends from each into the next.
    layouts: Vec<(Layout, f64, f64)>,
    next_event: usize,
    layout_changes: usize,
    /// Where each vehicle that left the formation holds.
    parked: Vec<Option<Vector3<f64>>>,
    heading: f64,
    grid: SpatialGrid,
    scratch: Vec<Reference>,
    positions: Vec<Vector3<f64>>,
}

impl Formation {
    /// Starts `plan` with every vehicle in the slot of its own index.
    pub fn new(plan: FormationPlan) -> Self {
        let n = plan.holds.len();
        let layout = Layout {
            geometry: plan.geometry,
            members: (0..n).collect(),
        };
        Formation {
            plan,
            layouts: vec![(layout, f64::NEG_INFINITY, 0.0)],
            next_event: 0,
            layout_changes: 0,
            parked: vec![None; n],
            heading: 0.0,
            grid: SpatialGrid::default(),
            scratch: Vec::new(),
            positions: Vec::new(),
        }
    }

    /// The plan being flown.
    pub fn plan(&self) -> &FormationPlan {
        &self.plan
    }

    /// How many layouts the flight has had so far (1 until the first change in flight).
    pub fn layout_count(&self) -> usize {
        self.layout_changes + 1
    }

    /// The layout in force (the newest one).
    pub fn layout(&self) -> &Layout {
        &self
            .layouts
            .last()
            .expect("a formation always has a layout")
            .0
    }

    /// Every vehicle's command at time `t` from the measured `fixes` (index order).
    pub fn commands(&mut self, t: f64, fixes: &[VehicleFix], out: &mut Vec<Reference>) {
        out.clear();
        if fixes.is_empty() {
            return;
        }
        while let Some(ev) = self
            .plan
            .events
            .get(self.next_event)
            .copied()
            .filter(|e| t >= e.at)
        {
            self.apply(ev.change, t, fixes);
            self.next_event += 1;
        }
        self.update_heading(t);
        let n = fixes.len();
        out.resize(n, Reference::default());
        for (v, o) in out.iter_mut().enumerate() {
            *o = Reference::hold(
                self.parked
                    .get(v)
                    .copied()
                    .flatten()
                    .unwrap_or(fixes[v].position),
            );
        }
        let inputs = LayoutInputs {
            t,
            fixes,
            path: &self.plan.path,
            schedule: &self.plan.schedule,
            holds: &self.plan.holds,
            heading: self.heading,
        };
        // Oldest layout first, then blend each newer one in over the transition time.
        self.layouts[0].0.commands(&inputs, out);
        for (layout, start, duration) in self.layouts.iter().skip(1) {
            self.scratch.clear();
            self.scratch.extend_from_slice(out);
            for (v, (s, fix)) in self.scratch.iter_mut().zip(fixes).enumerate() {
                if !layout.members.contains(&v) {
                    *s = Reference::hold(self.parked[v].unwrap_or(fix.position));
                }
            }
            layout.commands(&inputs, &mut self.scratch);
            let s = Quintic::at(t - start, *duration);
            for (o, new) in out.iter_mut().zip(&self.scratch) {
                *o = blend(o, new, s);
            }
        }
        // Transitions that are over no longer need their predecessors.
        while self.layouts.len() > 1 && t - self.layouts[1].1 >= self.layouts[1].2 {
            self.layouts.remove(0);
        }
        self.positions.clear();
        self.positions.extend(fixes.iter().map(|f| f.position));
        self.plan
            .avoidance
            .apply(&self.positions, &mut self.grid, out);
    }

    /// The largest distance between a member and its command in `layout` right now.
    fn largest_gap(&self, layout: &Layout, t: f64, fixes: &[VehicleFix]) -> f64 {
        let mut cmds: Vec<Reference> = fixes.iter().map(|f| Reference::hold(f.position)).collect();
        let inputs = LayoutInputs {
            t,
            fixes,
            path: &self.plan.path,
            schedule: &self.plan.schedule,
            holds: &self.plan.holds,
            heading: self.heading,
        };
        layout.commands(&inputs, &mut cmds);
        layout
            .members
            .iter()
            .map(|&v| (cmds[v].position - fixes[v].position).norm())
            .fold(0.0, f64::max)
    }

    fn update_heading(&mut self, t: f64) {
        if self.plan.frame == FrameAlign::PathTangent {
            let v = self.plan.path.sample(t).velocity;
            if v.x.hypot(v.y) > 0.3 {
                self.heading = v.y.atan2(v.x);
            }
        }
    }

    fn apply(&mut self, change: FormationChange, t: f64, fixes: &[VehicleFix]) {
        let current = self.layout().clone();
        let mut geometry = current.geometry;
        let mut members = current.members.clone();
        let valid = |v: usize| v < fixes.len();
        match change {
            FormationChange::Geometry { geometry: g } => geometry = g,
            FormationChange::Leader { vehicle } if valid(vehicle) && members.contains(&vehicle) => {
                members.retain(|&m| m != vehicle);
                members.insert(0, vehicle);
            }
            FormationChange::Join { vehicle } if valid(vehicle) && !members.contains(&vehicle) => {
                // It keeps its parked point as the start of its blend into the new slot.
                members.push(vehicle);
            }
            FormationChange::Leave { vehicle }
                if members.contains(&vehicle) && members.len() > 1 =>
            {
                members.retain(|&m| m != vehicle);
                self.parked[vehicle] = Some(fixes[vehicle].position);
            }
            // A change that names no valid vehicle leaves the formation as it is.
            _ => return,
        }
        let members = reassign(&geometry, members, fixes, self.heading);
        let layout = Layout { geometry, members };
        // A vehicle far from its new slot gets longer. The quintic's peak rate is 1.875 ×
        // its mean, and the slot keeps moving at the leader's speed V while the vehicle
        // closes in, so the peak command speed is about 1.875·(gap + V·T)/T; keep it under
        // CATCH_UP_SPEED.
        let gap = self.largest_gap(&layout, t, fixes);
        let v = self.plan.path.sample(t).velocity.norm();
        let margin = (CATCH_UP_SPEED - 1.875 * v).max(0.5);
        let duration = self.plan.transition_time.max(1.875 * gap / margin);
        self.layouts.push((layout, t, duration));
        self.layout_changes += 1;
    }
}

/// Keeps `members[0]` as leader and gives the followers the slots around it with the least
/// total travel from where they are measured.
fn reassign(
    geometry: &FormationGeometry,
    members: Vec<usize>,
    fixes: &[VehicleFix],
    heading: f64,
) -> Vec<usize> {
    let leader = members[0];
    let followers = &members[1..];
    let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), heading);
    let base = fixes[leader].position;
    let cost: Vec<Vec<f64>> = followers
        .iter()
        .map(|&v| {
            (1..members.len())
                .map(|slot| {
                    (base + turn * geometry.slot_offset(SlotIndex::of_vehicle(slot))
                        - fixes[v].position)
                        .norm()
                })
                .collect()
        })
        .collect();
    let pick = least_cost_assignment(&cost);
    let mut out = vec![leader; members.len()];
    for (k, &v) in followers.iter().enumerate() {
        out[1 + pick[k]] = v;
    }
    out
}
