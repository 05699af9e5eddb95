//! The rigid part of a transition: the formation turned as one body about a pivot vehicle.
//!
//! Blending every vehicle on a straight line from its old place to its new one shrinks the
//! formation on the way whenever the new arrangement is the old one turned (a leader
//! handover in a triangle is a 120° turn about the new leader): halfway, the chapter's 3 m
//! triangle of `reconfigure` was 1.4 m across. Turning the old offsets about the pivot while
//! blending in only what is left over keeps every separation at d throughout.

use super::{Quintic, Reference};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// A turn about an axis, blended in with the transition's quintic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnBlend {
    /// Unit axis of the turn (world NED).
    axis: Unit<Vector3<f64>>,
    /// Angle of the whole turn, rad (0 to π).
    angle: f64,
}

impl TurnBlend {
    /// No turn: the transition is the plain straight-line blend.
    pub fn none() -> Self {
        TurnBlend {
            axis: Vector3::z_axis(),
            angle: 0.0,
        }
    }

    /// The proper rotation that best carries the offsets `from[i]` onto `to[i]` (both
    /// relative to the pivot), by least squares (Kabsch): exact when the new arrangement is
    /// the old one turned, the identity when it is the old one scaled (a new spacing).
    /// With fewer than two independent offsets the smallest turn between them is taken.
    pub fn fit(from: &[Vector3<f64>], to: &[Vector3<f64>]) -> Self {
        let h: Matrix3<f64> = from.iter().zip(to).map(|(a, b)| a * b.transpose()).sum();
        let svd = h.svd(true, true);
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return TurnBlend::none();
        };
        let sigma = svd.singular_values;
        let (largest, second) = (sigma.max(), second_largest(&sigma));
        if largest <= 1e-12 {
            return TurnBlend::none();
        }
        let rotation = if second <= 1e-9 * largest {
            // One direction only (two vehicles, or all in a line): turn it, nothing else.
            let k = sigma.imax();
            Rotation3::rotation_between(&u.column(k).into_owned(), &v_t.row(k).transpose())
        } else {
            let v = v_t.transpose();
            let flip = (v * u.transpose()).determinant().signum();
            let d = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, flip));
            Some(Rotation3::from_matrix_unchecked(v * d * u.transpose()))
        };
        match rotation.and_then(|r| r.axis_angle()) {
            Some((axis, angle)) => TurnBlend { axis, angle },
            None => TurnBlend::none(),
        }
    }

    /// Angle of the whole turn, rad.
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// The turn at fraction `s` of the transition, with the pivot's own transition running
    /// from `pivot_from` to `pivot_to`: what every vehicle's command shares at that step,
    /// worked out once for all of them.
    pub fn at(&self, s: Quintic, pivot_from: &Reference, pivot_to: &Reference) -> TurnStep {
        let k = self.axis.cross_matrix();
        let turned = Rotation3::from_axis_angle(&self.axis, s.value * self.angle).into_inner();
        let full = Rotation3::from_axis_angle(&self.axis, self.angle).into_inner();
        // p = P_from + s·(P_to − P_from) + A(s)·φ + s·τ, with A(s) = R(s) − s·R(1).
        TurnStep {
            a0: turned - full * s.value,
            a1: k * turned * self.angle - full,
            a2: k * k * turned * (self.angle * self.angle),
            s,
            pivot_from: *pivot_from,
            pivot_to: *pivot_to,
            pivot: super::blend(pivot_from, pivot_to, s),
        }
    }
}

/// A [`TurnBlend`] at one step: A(s) = R(s) − s·R(1) and its first two derivatives in s,
/// and the pivot's straight blend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnStep {
    a0: Matrix3<f64>,
    a1: Matrix3<f64>,
    a2: Matrix3<f64>,
    s: Quintic,
    pivot_from: Reference,
    pivot_to: Reference,
    pivot: Reference,
}

impl TurnStep {
    /// The command of a vehicle whose transition runs from `from` to `to`: the pivot's own
    /// straight blend, plus the vehicle's old offset from the pivot turned by `s` of the
    /// turn, plus `s` of what the full turn leaves over. Exact first and second derivatives;
    /// with no turn it is the straight blend of [`super::blend`].
    pub fn blend(&self, from: &Reference, to: &Reference) -> Reference {
        let (a0, a1, a2, s) = (self.a0, self.a1, self.a2, self.s);
        let (phi, dphi, ddphi) = (
            from.position - self.pivot_from.position,
            from.velocity - self.pivot_from.velocity,
            from.acceleration - self.pivot_from.acceleration,
        );
        let (tau, dtau, ddtau) = (
            to.position - self.pivot_to.position,
            to.velocity - self.pivot_to.velocity,
            to.acceleration - self.pivot_to.acceleration,
        );
        let pivot = &self.pivot;
        Reference {
            position: pivot.position + a0 * phi + tau * s.value,
            velocity: pivot.velocity
                + a0 * dphi
                + a1 * phi * s.rate
                + dtau * s.value
                + tau * s.rate,
            acceleration: pivot.acceleration
                + a0 * ddphi
                + a1 * dphi * (2.0 * s.rate)
                + (a2 * (s.rate * s.rate) + a1 * s.accel) * phi
                + ddtau * s.value
                + dtau * (2.0 * s.rate)
                + tau * s.accel,
        }
    }
}

fn second_largest(v: &Vector3<f64>) -> f64 {
    let mut s = [v.x, v.y, v.z];
    s.sort_by(|a, b| b.total_cmp(a));
    s[1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::FormationGeometry;

    fn at(position: Vector3<f64>, velocity: Vector3<f64>) -> Reference {
        Reference {
            position,
            velocity,
            acceleration: Vector3::new(0.1, -0.2, 0.05),
        }
    }

    #[test]
    fn a_turned_triangle_is_fitted_exactly_and_keeps_its_size_on_the_way() {
        // The chapter's triangle with follower 2 as pivot: the old leader and follower 1
        // before the handover, and the two rear slots after it (reconfigure's 6 s change).
        let g = FormationGeometry::default();
        let from = [-g.left_step(), g.right_step() - g.left_step()];
        let to = [g.right_step(), g.left_step()];
        let turn = TurnBlend::fit(&from, &to);
        assert!(
            (turn.angle().to_degrees() - 120.0).abs() < 1e-9,
            "{}",
            turn.angle()
        );
        let v = Vector3::new(2.0, 0.3, 0.0);
        let pivot = at(Vector3::new(5.0, 1.0, -3.0), v);
        for k in 0..=20 {
            let s = Quintic::at(k as f64 * 0.1, 2.0);
            let step = turn.at(s, &pivot, &pivot);
            let p: Vec<_> = from
                .iter()
                .zip(&to)
                .map(|(f, t)| step.blend(&at(pivot.position + f, v), &at(pivot.position + t, v)))
                .collect();
            for (a, b) in [(&pivot, &p[0]), (&pivot, &p[1]), (&p[0], &p[1])] {
                let d = (a.position - b.position).norm();
                assert!((d - g.spacing).abs() < 1e-9, "s = {}: {d} m", s.value);
            }
        }
    }

    #[test]
    fn a_scaled_arrangement_needs_no_turn() {
        let from = [
            Vector3::new(-2.0, -1.5, -1.0),
            Vector3::new(-2.0, 1.5, -1.0),
        ];
        let to: Vec<_> = from.iter().map(|f| f * (4.0 / 3.0)).collect();
        assert!(TurnBlend::fit(&from, &to).angle() < 1e-9);
        assert!(TurnBlend::fit(&from[..1], &to[..1]).angle() < 1e-9);
    }

    #[test]
    fn the_blend_starts_and_ends_on_the_references_with_consistent_derivatives() {
        let from_off = [Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.0, 3.0, -1.0)];
        let to_off = [Vector3::new(-2.5, 0.4, 1.0), Vector3::new(2.0, 2.0, 0.0)];
        let turn = TurnBlend::fit(&from_off, &to_off);
        assert!(turn.angle() > 0.5);
        let duration = 2.0;
        // Moving references: straight lines at constant velocity, as the path carries them.
        let reference = |p0: Vector3<f64>, v: Vector3<f64>, t: f64| Reference {
            position: p0 + v * t,
            velocity: v,
            acceleration: Vector3::zeros(),
        };
        let (vp, vf, vt) = (
            Vector3::new(2.0, 0.0, 0.0),
            Vector3::new(1.5, 0.5, 0.0),
            Vector3::new(2.5, -0.5, 0.2),
        );
        let p0 = Vector3::new(0.0, 0.0, -2.0);
        let cmd = |t: f64| {
            let s = Quintic::at(t, duration);
            turn.at(
                s,
                &reference(p0, vp, t),
                &reference(p0 + Vector3::new(0.5, 0.0, 0.0), vp, t),
            )
            .blend(
                &reference(p0 + from_off[0], vf, t),
                &reference(p0 + Vector3::new(0.5, 0.0, 0.0) + to_off[0], vt, t),
            )
        };
        let start = cmd(0.0);
        assert!((start.position - (p0 + from_off[0])).norm() < 1e-12);
        assert!((start.velocity - vf).norm() < 1e-12);
        let end = cmd(duration);
        let expected = p0 + Vector3::new(0.5, 0.0, 0.0) + to_off[0] + vt * duration;
        assert!((end.position - expected).norm() < 1e-12);
        // central differences of position and velocity agree with the derivatives given
        let h = 1e-5;
        for t in [0.3, 0.9, 1.4, 1.8] {
            let (a, b, c) = (cmd(t - h), cmd(t), cmd(t + h));
            let v = (c.position - a.position) / (2.0 * h);
            let acc = (c.velocity - a.velocity) / (2.0 * h);
            assert!(
                (v - b.velocity).norm() < 1e-6,
                "t {t}: {v} vs {}",
                b.velocity
            );
            assert!(
                (acc - b.acceleration).norm() < 1e-5,
                "t {t}: {acc} vs {}",
                b.acceleration
            );
        }
    }
}
