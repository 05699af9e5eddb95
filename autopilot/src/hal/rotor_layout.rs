//! Where the rotors are and which way they spin: PX4's quad X.

use nalgebra::Vector3;

/// Number of rotors of an X-4.
pub const ROTOR_COUNT: usize = 4;

/// One rotor's place on the airframe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorGeometry {
    /// Hub position relative to the centre of mass, body FRD, m.
    pub position: Vector3<f64>,
    /// Direction of the rotor's angular velocity along body z (FRD, pointing down): the rotor
    /// spins at `spin · Ω · ẑ_FRD`. A rotor turning counter-clockwise seen from above has
    /// its angular velocity pointing up, so `spin = −1`; clockwise seen from above, `+1`.
    pub spin: f64,
}

/// PX4 quad-X layout with arm length `arm` (CoM to hub, m) and hub height `hub_z` (FRD z, m).
///
/// Rotor 1 front-right, 2 rear-left, 3 front-left, 4 rear-right; 1 and 2 spin
/// counter-clockwise seen from above, 3 and 4 clockwise, as PX4 numbers them. The airframe feels
/// the reaction `−spin · τ · ẑ` of each motor torque, so rotors 1 and 2 yaw it to the right.
pub fn px4_quad_x(arm: f64, hub_z: f64) -> [RotorGeometry; ROTOR_COUNT] {
    let c = arm * std::f64::consts::FRAC_1_SQRT_2;
    [
        RotorGeometry {
            position: Vector3::new(c, c, hub_z),
            spin: -1.0,
        },
        RotorGeometry {
            position: Vector3::new(-c, -c, hub_z),
            spin: -1.0,
        },
        RotorGeometry {
            position: Vector3::new(c, -c, hub_z),
            spin: 1.0,
        },
        RotorGeometry {
            position: Vector3::new(-c, c, hub_z),
            spin: 1.0,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotors_sit_at_the_px4_quad_x_corners() {
        let r = px4_quad_x(0.315, 0.0);
        for g in &r {
            assert!((g.position.norm() - 0.315).abs() < 1e-12);
        }
        // front-right, rear-left, front-left, rear-right
        assert!(r[0].position.x > 0.0 && r[0].position.y > 0.0);
        assert!(r[1].position.x < 0.0 && r[1].position.y < 0.0);
        assert!(r[2].position.x > 0.0 && r[2].position.y < 0.0);
        assert!(r[3].position.x < 0.0 && r[3].position.y > 0.0);
        // the spins cancel pairwise, so equal speeds give zero net rotor momentum
        assert_eq!(r.iter().map(|g| g.spin).sum::<f64>(), 0.0);
    }
}
