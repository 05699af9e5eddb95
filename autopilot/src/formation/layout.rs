//! Who flies which slot, and the formation commands of one layout.

use super::{
    FormationGeometry, LeaderPath, Quintic, Reference, SlotIndex, StartSchedule, VehicleFix,
    anti_collision, placement,
};
use nalgebra::{Rotation3, Vector3};
use serde::{Deserialize, Serialize};

/// How slot offsets are oriented.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameAlign {
    /// Offsets in the world frame (the chapter's: the triangle points north).
    #[default]
    World,
    /// Offsets turned with the leader's commanded horizontal heading, so the triangle
    /// points along the track (held while the leader is slower than 0.3 m/s).
    PathTangent,
}

/// Which strategy a slot flies (the chapter's three).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// The leader: follows the path.
    Tracking,
    /// Slot relative to the leader only (the right-hand edge of the triangle).
    Placement,
    /// Slot from the lateral neighbour and the vehicle ahead.
    AntiCollision,
}

impl Role {
    /// The strategy of slot number `slot` (slots numbered row by row, right to left).
    pub fn of_slot(slot: usize) -> Role {
        let s = SlotIndex::of_vehicle(slot);
        match (s.row, s.col) {
            (0, _) => Role::Tracking,
            (_, 0) => Role::Placement,
            _ => Role::AntiCollision,
        }
    }
}

/// A formation as flown at one time: its shape and the vehicle in each slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The slot lattice.
    pub geometry: FormationGeometry,
    /// `members[slot]` is the vehicle flying that slot; slot 0 is the leader.
    pub members: Vec<usize>,
    /// Where the leader flies the path relative to the path as planned: zero for the first
    /// leader; a new leader takes over the path from where it is, so nobody has to fly
    /// through the vehicle it replaces.
    pub path_offset: Vector3<f64>,
}

/// Everything a layout's commands depend on besides the layout itself.
pub struct LayoutInputs<'a> {
    /// Time since the start, s.
    pub t: f64,
    /// Measured fixes of every vehicle, by vehicle index.
    pub fixes: &'a [VehicleFix],
    /// The leader's path.
    pub path: &'a LeaderPath,
    /// The initial staggered start.
    pub schedule: &'a StartSchedule,
    /// Where each vehicle waited before it first joined.
    pub holds: &'a [Vector3<f64>],
    /// Heading of the formation frame, rad (0 for world-aligned).
    pub heading: f64,
    /// Whether Anti-Collision slots follow a neighbour that is off its command: in steady
    /// flight, not during a transition, when every neighbour is on its way to a slot it is
    /// not yet commanded to be in (its blended command is somewhere between).
    pub follow_neighbours: bool,
}

impl Layout {
    /// Writes the command of every member into `out[vehicle]` (others are left alone).
    ///
    /// Each Anti-Collision slot uses the commands of the vehicle ahead and of its lateral
    /// neighbour, both in the column to its right: a DAG, one pass, column by column. The
    /// slots of one column do not depend on each other, so their chains of square roots and
    /// divisions overlap in the CPU; row by row, each slot waited for the one beside it. The
    /// arithmetic of every slot is the same either way.
    pub fn commands(&self, inp: &LayoutInputs, out: &mut [Reference]) {
        let Some(&leader_vehicle) = self.members.first() else {
            return;
        };
        let mut leader_cmd = inp.path.sample(inp.t);
        leader_cmd.position += self.path_offset;
        let leader = &inp.fixes[leader_vehicle];
        out[leader_vehicle] = leader_cmd;
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), inp.heading);
        let steps = self.geometry.steps();
        let left_step = turn * steps.left;
        let cruise = inp.path.cruise_altitude();
        let n = self.members.len();
        let last_row = SlotIndex::of_vehicle(n - 1).row;
        for col in 0..=last_row {
            for row in col.max(1)..=last_row {
                let slot = SlotIndex { row, col };
                let Some(&v) = self.members.get(slot.vehicle()) else {
                    break; // the last row, not full
                };
                let base = steps.slot_offset(slot);
                let offset = turn * base;
                let (slot_ref, wait, entry) = if col == 0 {
                    (
                        placement(leader, leader_cmd.acceleration, offset),
                        inp.schedule.placement_hold,
                        inp.schedule.placement_blend,
                    )
                } else {
                    let front = self.members[SlotIndex {
                        row: row - 1,
                        col: col - 1,
                    }
                    .vehicle()];
                    let lateral = self.members[slot.vehicle() - 1];
                    let mut r = anti_collision(
                        &settled_fix(&inp.fixes[front], &out[front], inp.follow_neighbours),
                        &settled_fix(&inp.fixes[lateral], &out[lateral], inp.follow_neighbours),
                        left_step,
                        self.geometry.spacing,
                        leader,
                        leader_cmd.acceleration,
                    );
                    // Each Anti-Collision slot follows vehicles that follow others: down a
                    // long row their errors would add up (string instability). The slot is
                    // kept within ANTI_COLLISION_REACH of where the leader alone puts it.
                    let nominal = leader.position + offset;
                    let away = r.position - nominal;
                    if away.norm() > ANTI_COLLISION_REACH {
                        r.position = nominal + away * (ANTI_COLLISION_REACH / away.norm());
                    }
                    (
                        r,
                        inp.schedule.anti_collision_hold,
                        inp.schedule.anti_collision_blend,
                    )
                };
                // Deep rows of a large triangle climb far: their entry lasts long enough
                // that the quintic's peak climb rate stays under ENTRY_CLIMB_SPEED.
                let entry = entry.max(entry_for(base.z, cruise));
                out[v] = blend(
                    &Reference::hold(inp.holds[v]),
                    &slot_ref,
                    Quintic::at(inp.t - wait, entry),
                );
            }
        }
    }
}

/// Where an Anti-Collision follower takes a neighbour to be: its command, moved (if `follow`)
/// by how far the neighbour actually is from it beyond [`ANTI_COLLISION_DEADBAND`].
///
/// Trilaterating from the bare measured positions makes every row inherit the tracking error
/// of the rows ahead and add its own, so down a deep triangle the errors add up (string
/// instability). Small tracking errors are left to each vehicle's own loop; a neighbour that
/// is really off its slot (a fault, a gust it cannot hold) still moves the follower's slot.
fn settled_fix(measured: &VehicleFix, command: &Reference, follow: bool) -> VehicleFix {
    let off = measured.position - command.position;
    let n = off.norm();
    let beyond = if follow && n > ANTI_COLLISION_DEADBAND {
        off * ((n - ANTI_COLLISION_DEADBAND) / n)
    } else {
        Vector3::zeros()
    };
    VehicleFix {
        position: command.position + beyond,
        velocity: measured.velocity,
    }
}

/// A neighbour's tracking error an Anti-Collision follower ignores, m.
pub const ANTI_COLLISION_DEADBAND: f64 = 0.25;

/// How far an Anti-Collision slot may move from its leader-relative place to keep its
/// distance from the neighbours it follows, m.
pub const ANTI_COLLISION_REACH: f64 = 0.75;

/// The fastest climb a follower's slot entry asks for, m/s (the chapter's followers, 3 m up,
/// are under it with their own blend times).
pub const ENTRY_CLIMB_SPEED: f64 = 2.5;

/// How long the entry of slot `slot` into a formation on `path` lasts at least, s (see
/// [`ENTRY_CLIMB_SPEED`]).
pub fn entry_time(geometry: &FormationGeometry, path: &LeaderPath, slot: SlotIndex) -> f64 {
    entry_for(geometry.slot_offset(slot).z, path.cruise_altitude())
}

/// [`entry_time`] of a slot `height` m off the leader's altitude (NED z of its offset) in a
/// formation cruising at `cruise` m.
fn entry_for(height: f64, cruise: f64) -> f64 {
    1.875 * (height.abs() + cruise) / ENTRY_CLIMB_SPEED
}

/// Convex blend from reference `a` into reference `b` as `s` goes from 0 to 1, with exact
/// derivatives: p = (1−s)·a + s·b.
///
/// A convex blend never commands a point outside the segment between the two, so a
/// follower waiting on the ground is never driven below it while the leader climbs (a
/// blend towards the slot extrapolated along the leader's velocity did that: 0.4 m below
/// ground).
pub fn blend(a: &Reference, b: &Reference, s: Quintic) -> Reference {
    let gap = b.position - a.position;
    let dgap = b.velocity - a.velocity;
    Reference {
        position: a.position + s.value * gap,
        velocity: a.velocity + s.value * dgap + s.rate * gap,
        acceleration: a.acceleration
            + s.value * (b.acceleration - a.acceleration)
            + 2.0 * s.rate * dgap
            + s.accel * gap,
    }
}
