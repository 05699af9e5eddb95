//! Small geometric helpers shared by the loops: axis-angle errors, yaw, angle wrapping.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Down axis of the world frame (NED z): gravity points along it.
pub const DOWN: Vector3<f64> = Vector3::new(0.0, 0.0, 1.0);

/// Wraps an angle into (−π, π], so a yaw error always takes the short way round.
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// Heading of an FRD body in the NED world: the angle of the body x axis about world z.
pub fn yaw_of(attitude: &UnitQuaternion<f64>) -> f64 {
    let r: Matrix3<f64> = attitude.to_rotation_matrix().into_inner();
    r[(1, 0)].atan2(r[(0, 0)])
}

/// Thrust axis of the body in the world frame: body −z (FRD), i.e. "up" through the rotor discs.
pub fn thrust_axis(attitude: &UnitQuaternion<f64>) -> Vector3<f64> {
    -(attitude * Vector3::z())
}

/// Rotation vector (axis × angle) that turns unit vector `from` onto unit vector `to`.
///
/// The angle is `atan2(‖from × to‖, from · to)` (the chapter's eq. 59 corrected: never the acos of
/// a cross product), so it is accurate near 0 and near π. For (anti)parallel vectors the axis is
/// undefined; the error is then zero (parallel) or a half-turn about an axis ⟂ `from`.
pub fn rotation_between(from: &Vector3<f64>, to: &Vector3<f64>) -> Vector3<f64> {
    let c = from.cross(to);
    let sn = c.norm();
    let cs = from.dot(to);
    let angle = sn.atan2(cs);
    if sn < 1e-12 {
        if cs > 0.0 {
            return Vector3::zeros();
        }
        // anti-parallel: any axis perpendicular to `from`
        let helper = if from.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        return from.cross(&helper).normalize() * angle;
    }
    c * (angle / sn)
}

/// Rotates `v` by the rotation vector `phi` (Rodrigues' formula).
pub fn rotate_by(v: &Vector3<f64>, phi: &Vector3<f64>) -> Vector3<f64> {
    UnitQuaternion::from_scaled_axis(*phi) * v
}

/// Component of `v` perpendicular to the unit vector `n`.
pub fn perpendicular(v: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    v - n * n.dot(v)
}

/// Scales `v` down so that its norm is at most `limit` (direction kept).
pub fn clamp_norm(v: &Vector3<f64>, limit: f64) -> Vector3<f64> {
    let n = v.norm();
    if n > limit && n > 0.0 {
        v * (limit / n)
    } else {
        *v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn wrap_takes_the_short_way() {
        assert_relative_eq!(
            wrap_pi(3.0 * std::f64::consts::PI / 2.0),
            -std::f64::consts::FRAC_PI_2,
            epsilon = 1e-12
        );
        assert_relative_eq!(wrap_pi(-0.1), -0.1, epsilon = 1e-12);
        assert_relative_eq!(
            wrap_pi(std::f64::consts::PI),
            std::f64::consts::PI,
            epsilon = 1e-12
        );
    }

    #[test]
    fn yaw_and_thrust_axis_of_known_rotations() {
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7);
        assert_relative_eq!(yaw_of(&q), 0.7, epsilon = 1e-12);
        assert_relative_eq!(
            thrust_axis(&UnitQuaternion::identity()),
            -DOWN,
            epsilon = 1e-12
        );
        // rolling right (positive roll in FRD) tilts the thrust towards +y (east)
        let roll = UnitQuaternion::from_euler_angles(0.2, 0.0, 0.0);
        assert!(thrust_axis(&roll).y > 0.0);
    }

    #[test]
    fn rotation_between_turns_from_onto_to() {
        let a = Vector3::new(0.0, 0.0, -1.0);
        let b = Vector3::new(0.3, -0.2, -0.9).normalize();
        let phi = rotation_between(&a, &b);
        assert_relative_eq!(rotate_by(&a, &phi), b, epsilon = 1e-12);
        assert_relative_eq!(rotation_between(&a, &a), Vector3::zeros());
        assert_relative_eq!(
            rotation_between(&a, &(-a)).norm(),
            std::f64::consts::PI,
            epsilon = 1e-12
        );
    }
}
