//! Property tests of the derivative: finite everywhere admissible, and mirror-symmetric.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use sitl_plant::physics::{
    Inertia, Inputs, PlantDerivative, PlantState, VehicleParams, WindCoupling, derivative,
};

fn vec3(r: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn attitude() -> impl Strategy<Value = UnitQuaternion<f64>> {
    (-1.0..1.0, -1.0..1.0, -1.0..1.0, -1.0..1.0)
        .prop_filter("not near zero", |(w, x, y, z): &(f64, f64, f64, f64)| {
            w * w + x * x + y * y + z * z > 1e-3
        })
        .prop_map(|(w, x, y, z)| UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)))
}

/// Admissible: anywhere aloft, up to 30 m/s and 20 rad/s, rotors 0–1500 rad/s (beyond the
/// 1420 rad/s the torque limit allows), torques within the limits, faults, any wind.
fn state() -> impl Strategy<Value = PlantState> {
    (
        vec3(100.0),
        vec3(30.0),
        attitude(),
        vec3(20.0),
        prop::array::uniform4(0.0..1500.0),
    )
        .prop_map(|(p, v, q, w, r)| PlantState {
            position: Vector3::new(p.x, p.y, -p.z.abs()),
            velocity: v,
            attitude: q,
            body_rate: w,
            rotor_speed: r,
            velocity_offset: Vector3::zeros(),
        })
}

fn inputs() -> impl Strategy<Value = Inputs> {
    (
        prop::array::uniform4(0.0..0.22),
        prop::array::uniform4(0.0..=1.0),
        vec3(20.0),
        any::<bool>(),
    )
        .prop_map(|(torque, thrust_scale, wind, air)| Inputs {
            torque,
            thrust_scale,
            wind,
            coupling: if air {
                WindCoupling::AirRelative
            } else {
                WindCoupling::VelocityOffset
            },
        })
}

/// A vehicle symmetric about its x–z plane (I_xy = I_yz = 0), with a random I_xz.
fn params() -> impl Strategy<Value = VehicleParams> {
    (-0.005..0.005).prop_map(|ixz| VehicleParams {
        inertia: Inertia {
            ixz,
            ..Inertia::default()
        },
        ..VehicleParams::default()
    })
}

fn finite(d: &PlantDerivative) -> bool {
    d.position.iter().all(|x| x.is_finite())
        && d.velocity.iter().all(|x| x.is_finite())
        && d.attitude.coords.iter().all(|x| x.is_finite())
        && d.body_rate.iter().all(|x| x.is_finite())
        && d.rotor_speed.iter().all(|x| x.is_finite())
        && d.specific_force.iter().all(|x| x.is_finite())
}

/// Reflection y → −y of world and body. Polar vectors flip y; axial ones (body rate, the
/// quaternion's vector part) flip x and z; the mirror image of PX4 rotor 1 (front-right,
/// CCW) is rotor 3 (front-left, CW) and of rotor 2 is rotor 4, so rotors swap 0↔2, 1↔3.
fn polar(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, v.z)
}
fn axial(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-v.x, v.y, -v.z)
}
fn quat(q: &Quaternion<f64>) -> Quaternion<f64> {
    Quaternion::new(q.w, -q.i, q.j, -q.k)
}
fn rotors(r: &[f64; 4]) -> [f64; 4] {
    [r[2], r[3], r[0], r[1]]
}

fn close(a: &[f64], b: &[f64]) -> bool {
    let scale = a.iter().chain(b).fold(1.0_f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * scale)
}

proptest! {
    #[test]
    fn admissible_states_give_finite_derivatives(s in state(), u in inputs(), p in params()) {
        let d = derivative(&s, &u, &p);
        prop_assert!(finite(&d), "{d:?}");
    }

    #[test]
    fn a_mirrored_state_gives_the_mirrored_derivative(s in state(), u in inputs(), p in params()) {
        let d = derivative(&s, &u, &p);
        let ms = PlantState {
            position: polar(&s.position),
            velocity: polar(&s.velocity),
            attitude: UnitQuaternion::new_unchecked(quat(s.attitude.quaternion())),
            body_rate: axial(&s.body_rate),
            rotor_speed: rotors(&s.rotor_speed),
            velocity_offset: polar(&s.velocity_offset),
        };
        let mu = Inputs {
            torque: rotors(&u.torque),
            thrust_scale: rotors(&u.thrust_scale),
            wind: polar(&u.wind),
            coupling: u.coupling,
        };
        let md = derivative(&ms, &mu, &p);
        prop_assert!(close(md.position.as_slice(), polar(&d.position).as_slice()));
        prop_assert!(close(md.velocity.as_slice(), polar(&d.velocity).as_slice()));
        prop_assert!(close(md.attitude.coords.as_slice(), quat(&d.attitude).coords.as_slice()));
        prop_assert!(close(md.body_rate.as_slice(), axial(&d.body_rate).as_slice()),
            "{} vs {}", md.body_rate, axial(&d.body_rate));
        prop_assert!(close(&md.rotor_speed, &rotors(&d.rotor_speed)));
        prop_assert!(close(md.specific_force.as_slice(), polar(&d.specific_force).as_slice()));
    }
}
