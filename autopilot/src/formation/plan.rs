//! A whole formation flight: the initial staggered start, then changes in flight (a new
//! leader, a new shape, vehicles joining and leaving) with smooth transitions, and the
//! collision-avoidance layer on top.

use super::layout::{FrameAlign, Layout, LayoutInputs};
use super::transition::{Origin, StageInputs, Transition, fly};
use super::{
    Avoidance, FormationGeometry, LeaderPath, Reference, SlotIndex, SpatialGrid, VehicleFix,
    least_cost_assignment,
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
    /// The chapter's holds. Placement's blend was searched with the default tuning
    /// (`Tuning::default()`; its climb is then stretched to keep under ENTRY_CLIMB_SPEED);
    /// Anti-Collision's stays at the prototype's 3.82 s: a search's shorter one had follower 2 catch up at 5.7 m/s,
    /// more than a vehicle accepts in OFFBOARD (5 m/s).
    fn default() -> Self {
        StartSchedule {
            placement_hold: 1.0,
            anti_collision_hold: 2.0,
            placement_blend: 1.70773,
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

/// A formation flight in progress: the plan plus what it has become (layout, who left
/// where), stepped once per control step.
#[derive(Debug, Clone)]
pub struct Formation {
    plan: FormationPlan,
    layout: Layout,
    transition: Option<Transition>,
    next_event: usize,
    layout_changes: usize,
    /// Where each vehicle that left the formation holds.
    parked: Vec<Option<Vector3<f64>>>,
    heading: f64,
    grid: SpatialGrid,
}

impl Formation {
    /// Starts `plan` with every vehicle in the slot of its own index.
    pub fn new(plan: FormationPlan) -> Self {
        let n = plan.holds.len();
        let layout = Layout {
            geometry: plan.geometry,
            members: (0..n).collect(),
            path_offset: Vector3::zeros(),
        };
        Formation {
            plan,
            layout,
            transition: None,
            next_event: 0,
            layout_changes: 0,
            parked: vec![None; n],
            heading: 0.0,
            grid: SpatialGrid::default(),
        }
    }

    /// Starts `plan` with only `members` in the slots, in slot order (`members[0]` leads);
    /// every other vehicle waits parked at its hold until a [`FormationChange::Join`]. A
    /// formation engaged from a ground station starts this way, with the vehicles it was
    /// told to leave out. Members that are not vehicles of the plan are dropped; with none
    /// left, vehicle 0 leads alone.
    pub fn with_members(plan: FormationPlan, members: &[usize]) -> Self {
        let mut f = Formation::new(plan);
        let n = f.plan.holds.len();
        let mut chosen: Vec<usize> = Vec::with_capacity(members.len());
        for &m in members {
            if m < n && !chosen.contains(&m) {
                chosen.push(m);
            }
        }
        if chosen.is_empty() {
            chosen.push(0);
        }
        for (v, parked) in f.parked.iter_mut().enumerate() {
            if !chosen.contains(&v) {
                *parked = f.plan.holds.get(v).copied();
            }
        }
        f.layout.members = chosen;
        f
    }

    /// Schedules `event` among the changes still to come (in time order, after those at
    /// the same time): how a change commanded in flight reaches the formation. An event
    /// earlier than the last step fires at the next one.
    pub fn schedule(&mut self, event: FormationEvent) {
        let pending = self.plan.events.get(self.next_event..).unwrap_or(&[]);
        let at = self.next_event + pending.iter().take_while(|e| e.at <= event.at).count();
        self.plan.events.insert(at, event);
    }

    /// Moves where `vehicle`, not a member, waits (say it took off since it was parked): a
    /// later [`FormationChange::Join`] starts from there. `false` if it is a member.
    pub fn park(&mut self, vehicle: usize, at: Vector3<f64>) -> bool {
        if self.layout.members.contains(&vehicle) {
            return false;
        }
        match self.parked.get_mut(vehicle) {
            Some(p) => {
                *p = Some(at);
                true
            }
            None => false,
        }
    }

    /// Replaces the repulsion layer's settings (a ground station's minimum separation).
    pub fn set_avoidance(&mut self, avoidance: Avoidance) {
        self.plan.avoidance = avoidance;
    }

    /// The plan being flown.
    pub fn plan(&self) -> &FormationPlan {
        &self.plan
    }

    /// How many layouts the flight has had so far (1 until the first change in flight).
    pub fn layout_count(&self) -> usize {
        self.layout_changes + 1
    }

    /// The layout in force.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Every vehicle's command at time `t` from the measured `fixes` (index order).
    pub fn commands(&mut self, t: f64, fixes: &[VehicleFix], out: &mut Vec<Reference>) {
        self.commands_before_repulsion(t, fixes, out);
        self.plan.avoidance.apply(fixes, &mut self.grid, out);
    }

    /// [`Formation::commands`] without the repulsion layer, for a caller that applies
    /// `plan().avoidance` itself vehicle by vehicle ([`Avoidance::prepare`], then
    /// [`Avoidance::repel`]), e.g. spread over threads: the same commands bit for bit.
    pub fn commands_before_repulsion(
        &mut self,
        t: f64,
        fixes: &[VehicleFix],
        out: &mut Vec<Reference>,
    ) {
        out.clear();
        if fixes.is_empty() {
            return;
        }
        self.update_heading(t);
        while let Some(ev) = self
            .plan
            .events
            .get(self.next_event)
            .copied()
            .filter(|e| t >= e.at)
        {
            self.formation_commands(t, fixes, out);
            self.apply(ev.change, t, fixes, out);
            self.next_event += 1;
        }
        self.formation_commands(t, fixes, out);
        if self.transition.as_ref().is_some_and(|tr| tr.done(t)) {
            self.transition = None;
        }
    }

    /// The commands of the layout, blended in from the transition under way if any;
    /// without the repulsion layer.
    fn formation_commands(&mut self, t: f64, fixes: &[VehicleFix], out: &mut Vec<Reference>) {
        let inputs = stage_inputs(&self.plan, &self.parked, self.heading, t, fixes, true);
        fly(&self.layout, self.transition.as_mut(), &inputs, out);
    }

    fn update_heading(&mut self, t: f64) {
        if self.plan.frame == FrameAlign::PathTangent {
            let v = self.plan.path.sample(t).velocity;
            if v.x.hypot(v.y) > 0.3 {
                self.heading = v.y.atan2(v.x);
            }
        }
    }

    /// Applies `change` at `t`; `current` holds everyone's command just before it.
    fn apply(
        &mut self,
        change: FormationChange,
        t: f64,
        fixes: &[VehicleFix],
        current: &[Reference],
    ) {
        // Where a transition under way leads (the layout's own commands now): it goes on
        // underneath the new one, and the vehicles are reassigned from there, not from where
        // they are on the way.
        let settled = self.transition.is_some().then(|| {
            let mut settled = Vec::with_capacity(fixes.len());
            let inputs = stage_inputs(&self.plan, &self.parked, self.heading, t, fixes, false);
            fly(&self.layout, None, &inputs, &mut settled);
            settled
        });
        let mut geometry = self.layout.geometry;
        let mut members = self.layout.members.clone();
        let mut path_offset = self.layout.path_offset;
        let valid = |v: usize| v < fixes.len();
        let path_now = self.plan.path.sample(t).position;
        match change {
            FormationChange::Geometry { geometry: g } => geometry = g,
            FormationChange::Leader { vehicle } if valid(vehicle) && members.contains(&vehicle) => {
                // The new leader flies on from where it is commanded: the path is re-anchored.
                path_offset = current[vehicle].position - path_now;
                members.retain(|&m| m != vehicle);
                members.insert(0, vehicle);
            }
            FormationChange::Join { vehicle } if valid(vehicle) && !members.contains(&vehicle) => {
                members.push(vehicle);
            }
            FormationChange::Leave { vehicle }
                if members.contains(&vehicle) && members.len() > 1 =>
            {
                members.retain(|&m| m != vehicle);
                self.parked[vehicle] = Some(current[vehicle].position);
            }
            // A change that names no valid vehicle leaves the formation as it is.
            _ => return,
        }
        let origins: Vec<Origin> = current
            .iter()
            .enumerate()
            .map(|(v, c)| match self.parked[v] {
                Some(p) if !members.contains(&v) || !self.layout.members.contains(&v) => {
                    Origin::Fixed(p)
                }
                _ => Origin::Moving(c.position - path_now),
            })
            .collect();
        let members = match &settled {
            Some(settled) => {
                let destinations: Vec<VehicleFix> = settled
                    .iter()
                    .zip(fixes)
                    .map(|(c, f)| VehicleFix {
                        position: c.position,
                        velocity: f.velocity,
                    })
                    .collect();
                reassign(&geometry, members, &destinations, self.heading)
            }
            None => reassign(&geometry, members, fixes, self.heading),
        };
        let before = std::mem::replace(
            &mut self.layout,
            Layout {
                geometry,
                members,
                path_offset,
            },
        );
        if let FormationChange::Join { vehicle } = change {
            self.parked[vehicle] = None;
        }
        // A transition under way goes on underneath; the turn starts from where it leads.
        let interrupted = self
            .transition
            .take()
            .zip(settled)
            .map(|(tr, settled)| (before, tr, settled));
        // The new layout's commands as its transition will fly them (see `fly`).
        let mut target = Vec::with_capacity(fixes.len());
        let inputs = stage_inputs(&self.plan, &self.parked, self.heading, t, fixes, false);
        fly(&self.layout, None, &inputs, &mut target);
        // The vehicles flying on turn as one body about the new leader, if it flies on too.
        let pivot = self
            .layout
            .members
            .first()
            .copied()
            .filter(|&p| matches!(origins[p], Origin::Moving(_)));
        self.transition = Some(Transition::plan(
            t,
            origins,
            pivot,
            current,
            &target,
            self.plan.path.sample(t).velocity.norm(),
            self.plan.transition_time,
            interrupted,
        ));
        self.layout_changes += 1;
    }
}

/// What flying a stage of `plan` at `t` needs besides the layout (`follow_neighbours`: see
/// [`LayoutInputs`]).
fn stage_inputs<'a>(
    plan: &'a FormationPlan,
    parked: &'a [Option<Vector3<f64>>],
    heading: f64,
    t: f64,
    fixes: &'a [VehicleFix],
    follow_neighbours: bool,
) -> StageInputs<'a> {
    StageInputs {
        layout: LayoutInputs {
            t,
            fixes,
            path: &plan.path,
            schedule: &plan.schedule,
            holds: &plan.holds,
            heading,
            follow_neighbours,
        },
        parked,
    }
}

/// Distance from `p` to the segment from `a` to `b`.
fn segment_distance(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let u = if ab.norm_squared() > 0.0 {
        ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * u - p).norm()
}

/// How close to the leader a follower's straight move to its new slot may pass, m.
const LEADER_CLEARANCE: f64 = 1.2;

/// Keeps `members[0]` as leader and gives the followers the slots around it with the least
/// total travel from where they are measured, among moves that do not pass through the
/// leader. Public for a formation (re)started around a leader vehicle flown elsewhere.
pub fn reassign(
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
                    let target = base + turn * geometry.slot_offset(SlotIndex::of_vehicle(slot));
                    let from = fixes[v].position;
                    let travel = (target - from).norm();
                    // A move whose straight line passes through the leader is not taken
                    // while another assignment exists.
                    if segment_distance(&base, &from, &target) < LEADER_CLEARANCE {
                        travel + 1e3
                    } else {
                        travel
                    }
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
