//! The formation's reference graph: every vehicle's command, in one pass per step.

use super::{
    FormationGeometry, LeaderPath, Quintic, Reference, SlotIndex, VehicleFix, anti_collision,
    placement,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which strategy a vehicle flies (the chapter's three).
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

/// The chapter's staggered start: followers hold their start position, then blend into
/// their slot.
///
/// The blend is a convex quintic p = (1−s)·p_hold + s·p_slot(t): it never commands a point
/// outside the segment between where the follower waits and where its slot is, so it never
/// drives the command below the ground while the leader climbs (recipe §6, P7).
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

/// A whole formation flight: shape, the leader's path, the start schedule and where every
/// vehicle waits before it joins.
#[derive(Debug, Clone, PartialEq)]
pub struct FormationPlan {
    /// The slot lattice.
    pub geometry: FormationGeometry,
    /// The leader's Tracking command.
    pub path: LeaderPath,
    /// Holds and blends of the followers.
    pub schedule: StartSchedule,
    /// Where each vehicle waits before joining (its start position), NED, m.
    pub holds: Vec<Vector3<f64>>,
}

impl FormationPlan {
    /// Start positions for `n` vehicles: each on the ground (z = `ground_z`) below its slot
    /// as seen from the leader at `origin`.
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

    /// The strategy of vehicle `index`.
    pub fn role(index: usize) -> Role {
        let slot = SlotIndex::of_vehicle(index);
        match (slot.row, slot.col) {
            (0, _) => Role::Tracking,
            (_, 0) => Role::Placement,
            _ => Role::AntiCollision,
        }
    }

    /// Every vehicle's command at time `t`, from the fixes of all vehicles (index order).
    ///
    /// Computed row by row, so each Anti-Collision vehicle uses the measured positions of
    /// vehicles whose commands came before it: a DAG, one pass.
    pub fn commands(&self, t: f64, fixes: &[VehicleFix], out: &mut Vec<Reference>) {
        out.clear();
        let leader_cmd = self.path.sample(t);
        let Some(leader) = fixes.first() else { return };
        for (i, hold) in self.holds.iter().enumerate().take(fixes.len()) {
            let slot = SlotIndex::of_vehicle(i);
            let (slot_ref, wait, blend) = match Self::role(i) {
                Role::Tracking => {
                    out.push(leader_cmd);
                    continue;
                }
                Role::Placement => (
                    placement(
                        leader,
                        leader_cmd.acceleration,
                        self.geometry.slot_offset(slot),
                    ),
                    self.schedule.placement_hold,
                    self.schedule.placement_blend,
                ),
                Role::AntiCollision => {
                    let front = SlotIndex {
                        row: slot.row - 1,
                        col: slot.col - 1,
                    }
                    .vehicle();
                    let lateral = SlotIndex {
                        row: slot.row,
                        col: slot.col - 1,
                    }
                    .vehicle();
                    (
                        anti_collision(
                            &fixes[front],
                            &fixes[lateral],
                            self.geometry.left_step(),
                            self.geometry.spacing,
                            leader,
                            leader_cmd.acceleration,
                        ),
                        self.schedule.anti_collision_hold,
                        self.schedule.anti_collision_blend,
                    )
                }
            };
            out.push(blend_in(*hold, &slot_ref, Quintic::at(t - wait, blend)));
        }
    }
}

/// Convex blend from a hold point into a moving slot, with exact derivatives.
fn blend_in(hold: Vector3<f64>, slot: &Reference, s: Quintic) -> Reference {
    let gap = slot.position - hold;
    Reference {
        position: hold + s.value * gap,
        velocity: s.value * slot.velocity + s.rate * gap,
        acceleration: s.value * slot.acceleration + 2.0 * s.rate * slot.velocity + s.accel * gap,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::SinusoidPath;

    fn plan(n: usize) -> FormationPlan {
        let g = FormationGeometry::default();
        FormationPlan {
            geometry: g,
            path: LeaderPath::Sinusoid(SinusoidPath::default()),
            schedule: StartSchedule::default(),
            holds: FormationPlan::ground_starts(&g, Vector3::zeros(), n),
        }
    }

    #[test]
    fn vehicles_in_their_slots_are_commanded_where_they_are() {
        let p = plan(10);
        let t = 9.0;
        let leader = p.path.sample(t);
        let fixes: Vec<_> = (0..10)
            .map(|i| VehicleFix {
                position: leader.position + p.geometry.slot_offset(SlotIndex::of_vehicle(i)),
                velocity: leader.velocity,
            })
            .collect();
        let mut out = Vec::new();
        p.commands(t, &fixes, &mut out);
        for (f, c) in fixes.iter().zip(&out) {
            assert!((f.position - c.position).norm() < 1e-9);
        }
    }

    #[test]
    fn followers_wait_then_join_smoothly() {
        let p = plan(3);
        let fixes: Vec<_> = p
            .holds
            .iter()
            .map(|&h| VehicleFix {
                position: h,
                velocity: Vector3::zeros(),
            })
            .collect();
        let mut out = Vec::new();
        p.commands(0.5, &fixes, &mut out);
        assert_eq!(out[1].position, p.holds[1]);
        assert_eq!(out[2].position, p.holds[2]);
        p.commands(1.5, &fixes, &mut out);
        assert_ne!(out[1].position, p.holds[1]);
        assert_eq!(out[2].position, p.holds[2]);
        // the blend never goes below the ground (z > 0 in NED)
        for k in 0..1000 {
            p.commands(k as f64 * 0.01, &fixes, &mut out);
            assert!(out.iter().all(|r| r.position.z <= 1e-12));
        }
    }

    #[test]
    fn roles_follow_the_triangle() {
        assert_eq!(FormationPlan::role(0), Role::Tracking);
        assert_eq!(FormationPlan::role(1), Role::Placement);
        assert_eq!(FormationPlan::role(2), Role::AntiCollision);
        assert_eq!(FormationPlan::role(3), Role::Placement);
        assert_eq!(FormationPlan::role(5), Role::AntiCollision);
    }
}
