//! The followers' strategies: "Placement" (relative to the leader only) and
//! "Anti-Collision" (relative to the lateral neighbour and the vehicle ahead).

use super::{Reference, VehicleFix};
use nalgebra::{Vector2, Vector3};

/// "Placement": the slot at `offset` from the leader's measured position.
///
/// The velocity feed-forward is the leader's measured velocity and the acceleration its
/// *commanded* acceleration, which is smooth (a measured one would carry sensor noise).
pub fn placement(
    leader: &VehicleFix,
    leader_accel: Vector3<f64>,
    offset: Vector3<f64>,
) -> Reference {
    Reference {
        position: leader.position + offset,
        velocity: leader.velocity,
        acceleration: leader_accel,
    }
}

/// "Anti-Collision": the point at distance `spacing` from both the vehicle ahead (`front`)
/// and the lateral neighbour (`lateral`), at the slot's vertical offset from `front`.
///
/// This keeps the follower at the safety distance from the vehicles it can collide with,
/// wherever they actually are, instead of at a nominal slot. `nominal` is the slot's offset
/// from `front` when everyone is in place (Δ₂ for the chapter's follower 2); of the two
/// trilateration solutions the one nearer to it is taken. When the neighbours are too close
/// in plan (< 0.1 m) or too far apart for a solution, the strategy falls back to Placement
/// at `front + nominal`. Velocity and acceleration feed-forward come from the leader.
pub fn anti_collision(
    front: &VehicleFix,
    lateral: &VehicleFix,
    nominal: Vector3<f64>,
    spacing: f64,
    leader: &VehicleFix,
    leader_accel: Vector3<f64>,
) -> Reference {
    let offset =
        trilaterate(lateral.position - front.position, nominal, spacing).unwrap_or(nominal);
    Reference {
        position: front.position + offset,
        velocity: leader.velocity,
        acceleration: leader_accel,
    }
}

/// The offset r from the front vehicle with |r| = d, |r − c| = d and r_z = nominal_z, the
/// solution nearer to `nominal`; `None` in the degenerate cases.
fn trilaterate(c: Vector3<f64>, nominal: Vector3<f64>, d: f64) -> Option<Vector3<f64>> {
    let rz = nominal.z;
    let ch = Vector2::new(c.x, c.y);
    let kappa2 = ch.norm_squared();
    if kappa2 < 0.01 {
        return None;
    }
    let beta = 0.5 * c.norm_squared() - rz * c.z;
    let disc = d * d - rz * rz - beta * beta / kappa2;
    if disc < 0.0 {
        return None;
    }
    let base = ch * (beta / kappa2);
    let perp = Vector2::new(-c.y, c.x) * (disc.sqrt() / kappa2.sqrt());
    let nominal_h = Vector2::new(nominal.x, nominal.y);
    let (a, b) = (base + perp, base - perp);
    let r = if (a - nominal_h).norm_squared() <= (b - nominal_h).norm_squared() {
        a
    } else {
        b
    };
    Some(Vector3::new(r.x, r.y, rz))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::FormationGeometry;

    fn fix(p: Vector3<f64>) -> VehicleFix {
        VehicleFix {
            position: p,
            velocity: Vector3::new(2.0, 0.1, 0.0),
        }
    }

    #[test]
    fn with_follower_1_in_its_slot_anti_collision_is_the_nominal_slot() {
        let g = FormationGeometry::default();
        let leader = fix(Vector3::new(5.0, 1.0, -2.0));
        let f1 = fix(leader.position + g.right_step());
        let r = anti_collision(&leader, &f1, g.left_step(), 3.0, &leader, Vector3::zeros());
        assert!((r.position - (leader.position + g.left_step())).norm() < 1e-12);
        assert_eq!(r.velocity, leader.velocity);
    }

    #[test]
    fn the_solution_keeps_distance_d_from_both_neighbours() {
        let g = FormationGeometry::default();
        let leader = fix(Vector3::new(0.0, 0.0, -2.0));
        let f1 = fix(leader.position + g.right_step() + Vector3::new(0.4, -0.3, 0.2));
        let r = anti_collision(&leader, &f1, g.left_step(), 3.0, &leader, Vector3::zeros());
        assert!(((r.position - leader.position).norm() - 3.0).abs() < 1e-12);
        assert!(((r.position - f1.position).norm() - 3.0).abs() < 1e-12);
        assert!((r.position.z - leader.position.z - g.left_step().z).abs() < 1e-12);
        // on the other side of the track from follower 1
        assert!(r.position.y > leader.position.y);
    }

    #[test]
    fn it_is_continuous_near_the_slot() {
        let g = FormationGeometry::default();
        let leader = fix(Vector3::zeros());
        let mut prev: Option<Vector3<f64>> = None;
        for i in 0..200 {
            let e = Vector3::new(1e-3 * i as f64, 0.0, 0.0);
            let f1 = fix(g.right_step() + e);
            let p = anti_collision(&leader, &f1, g.left_step(), 3.0, &leader, Vector3::zeros())
                .position;
            if let Some(q) = prev {
                assert!((p - q).norm() < 5e-3, "jump of {} m", (p - q).norm());
            }
            prev = Some(p);
        }
    }

    #[test]
    fn degenerate_neighbours_fall_back_to_placement() {
        let g = FormationGeometry::default();
        let leader = fix(Vector3::zeros());
        let far = fix(Vector3::new(-20.0, 0.0, 0.0));
        let r = anti_collision(&leader, &far, g.left_step(), 3.0, &leader, Vector3::zeros());
        assert_eq!(r.position, g.left_step());
        let on_top = fix(Vector3::new(0.0, 0.0, -1.0));
        let r = anti_collision(
            &leader,
            &on_top,
            g.left_step(),
            3.0,
            &leader,
            Vector3::zeros(),
        );
        assert_eq!(r.position, g.left_step());
    }
}
