//! The PX4-style PID baseline: P position, PID velocity, quaternion attitude P, PID rate.
//!
//! It flies on the same references, allocation and rotor-speed loop as the SMDO cascade (see
//! [`super::chain`]), so a comparison measures only the middle of the cascade. The structure and
//! anti-windup follow PX4's PositionControl, AttitudeControl and RateControl. An attitude
//! command enters at the attitude P (an attitude) or the rate PID (body rates), as PX4's
//! offboard attitude and rate setpoints do.

use super::Setpoint;
use super::chain::{Actuation, Shaping};
use super::diagnostics::{ControllerDiagnostics, ObserverRotors};
use super::geometry::{thrust_axis, yaw_of};
use super::model::AirframeModel;
pub use super::pid_tuning::{PidTuning, RateOutput};
use super::shaping::JerkLimitedAxis;
use super::target::{ControlTarget, Orientation, collective_max};
use super::tuning::Tuning;
use crate::hal::{MotorCommand, SensorFrame};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// State carried between ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    shaping: Shaping,
    actuation: Actuation,
    velocity_integral: Vector3<f64>,
    velocity_prev: Vector3<f64>,
    velocity_dot: Vector3<f64>,
    rate_integral: Vector3<f64>,
    gyro_prev: Vector3<f64>,
    gyro_dot: Vector3<f64>,
    saturated: [bool; 2],
    /// The position and velocity loops were bypassed at the last tick (an attitude command).
    bypassed: bool,
}

/// The PID flight controller.
#[derive(Debug, Clone, PartialEq)]
pub struct PidController {
    model: AirframeModel,
    tuning: Tuning,
    dt: f64,
    authority: Vector3<f64>,
    state: Option<State>,
    diagnostics: ControllerDiagnostics,
}

/// Low-pass step with time constant `tau`.
fn low_pass(y: &mut Vector3<f64>, x: Vector3<f64>, tau: f64, dt: f64) {
    let a = if tau > 0.0 {
        1.0 - (-dt / tau).exp()
    } else {
        1.0
    };
    *y += (x - *y) * a;
}

/// PX4's attitude from a thrust direction and a heading (ControlMath::bodyzToAttitude).
fn attitude_from_thrust(up: &Vector3<f64>, yaw: f64) -> UnitQuaternion<f64> {
    let body_z = -up.normalize();
    let y_c = Vector3::new(-yaw.sin(), yaw.cos(), 0.0);
    let mut body_x = y_c.cross(&body_z);
    if body_x.norm() < 1e-9 {
        body_x = Vector3::x();
    }
    let body_x = body_x.normalize();
    let body_y = body_z.cross(&body_x);
    let r = Matrix3::from_columns(&[body_x, body_y, body_z]);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r))
}

/// PX4's attitude P: the reduced attitude error towards `qd` from `q` with the yaw weight,
/// the yaw rate feed-forward `yaw_rate`, and the rate setpoint within MC_*RATE_MAX.
fn attitude_rate(
    p: &PidTuning,
    q: &UnitQuaternion<f64>,
    qd: &UnitQuaternion<f64>,
    yaw_rate: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let (q, qd) = (*q, *qd);
    let e_z = q * Vector3::z();
    let e_z_d = qd * Vector3::z();
    let qd_red = UnitQuaternion::rotation_between(&e_z, &e_z_d).map_or(qd, |qr| qr * q);
    let mut q_mix = qd_red.inverse() * qd;
    if q_mix.w < 0.0 {
        q_mix = UnitQuaternion::new_unchecked(-q_mix.into_inner());
    }
    let (w0, w3) = (q_mix.w.clamp(-1.0, 1.0), q_mix.k.clamp(-1.0, 1.0));
    let mix = nalgebra::Quaternion::new(
        (p.yaw_weight * w0.acos()).cos(),
        0.0,
        0.0,
        (p.yaw_weight * w3.asin()).sin(),
    );
    let qd = qd_red * UnitQuaternion::new_normalize(mix);
    let mut qe = (q.inverse() * qd).into_inner();
    if qe.w < 0.0 {
        qe = -qe;
    }
    let eq = 2.0 * qe.imag();
    let mut rate_sp = Vector3::from(p.attitude_p).component_mul(&eq);
    rate_sp += (q.inverse() * Vector3::z()) * yaw_rate;
    for i in 0..3 {
        rate_sp[i] = rate_sp[i].clamp(-p.rate_max[i], p.rate_max[i]);
    }
    (eq, rate_sp)
}

impl PidController {
    /// A controller for `model` with `tuning` (its `pid` part), called every `dt` seconds.
    pub fn new(model: &AirframeModel, tuning: &Tuning, dt: f64) -> Self {
        let a = &tuning.allocation;
        let df = model.thrust_coefficient * (a.speed_max.powi(2) - a.speed_min.powi(2));
        let c = model.arm * std::f64::consts::FRAC_1_SQRT_2;
        let kappa = model.drag_torque_coefficient / model.thrust_coefficient;
        let authority = match tuning.pid.rate_output {
            RateOutput::MixerAuthority => {
                Vector3::new(2.0 * c * df, 2.0 * c * df, 2.0 * kappa * df)
            }
            RateOutput::AngularAcceleration => model.inertia.diagonal(),
        };
        PidController {
            model: *model,
            tuning: *tuning,
            dt,
            authority,
            state: None,
            diagnostics: ControllerDiagnostics::default(),
        }
    }

    /// What the last tick did inside.
    pub fn diagnostics(&self) -> &ControllerDiagnostics {
        &self.diagnostics
    }

    /// One control tick on a trajectory setpoint.
    pub fn update(&mut self, frame: &SensorFrame, sp: &Setpoint) -> MotorCommand {
        self.track(frame, &ControlTarget::Trajectory(*sp))
    }

    /// One control tick on whatever `target` asks the loops to close on: a trajectory
    /// through position and velocity, an attitude through the attitude P, body rates
    /// straight to the rate PID (PX4's offboard attitude and rate setpoints).
    pub fn track(&mut self, frame: &SensorFrame, target: &ControlTarget) -> MotorCommand {
        let (t, m, dt) = (&self.tuning, &self.model, self.dt);
        let p = &t.pid;
        let st = self.state.get_or_insert_with(|| State {
            shaping: Shaping::new(frame),
            actuation: Actuation::new(t, m, frame),
            velocity_integral: Vector3::zeros(),
            velocity_prev: frame.velocity,
            velocity_dot: Vector3::zeros(),
            rate_integral: Vector3::zeros(),
            gyro_prev: frame.gyro,
            gyro_dot: Vector3::zeros(),
            saturated: [false; 2],
            bypassed: false,
        });
        let q = frame.attitude;
        let (r, yaw, f, thrust, up, eq, rate_sp) = match target {
            ControlTarget::Trajectory(sp) => {
                if st.bypassed {
                    // back from an attitude command: the position reference restarts at
                    // the measured state, the velocity derivative from here
                    st.shaping.restart_position();
                    st.velocity_prev = frame.velocity;
                    st.velocity_dot = Vector3::zeros();
                    st.bypassed = false;
                }
                let (r, yaw) = st.shaping.update(t, frame, sp, dt);
                let g = m.gravity;

                // position P → velocity setpoint
                let kp = Vector3::new(p.position_p_xy, p.position_p_xy, p.position_p_z);
                let v_sp = kp.component_mul(&(r.position - frame.position)) + r.velocity;
                // velocity PID → acceleration setpoint
                low_pass(
                    &mut st.velocity_dot,
                    (frame.velocity - st.velocity_prev) / dt,
                    p.velocity_derivative_tau,
                    dt,
                );
                st.velocity_prev = frame.velocity;
                let [pxy, ixy, dxy] = p.velocity_pid_xy;
                let [pz, iz, dz] = p.velocity_pid_z;
                let (kvp, kvi, kvd) = (
                    Vector3::new(pxy, pxy, pz),
                    Vector3::new(ixy, ixy, iz),
                    Vector3::new(dxy, dxy, dz),
                );
                let mut e_v = v_sp - frame.velocity;
                let a_sp = kvp.component_mul(&e_v) + st.velocity_integral
                    - kvd.component_mul(&st.velocity_dot)
                    + r.acceleration;

                // thrust vector: direction (a_x, a_y, −g) tilt-limited, magnitude (g − a_z)/cos(tilt)
                let mut up = Vector3::new(a_sp.x, a_sp.y, -g).normalize();
                let tilt = up.xy().norm().atan2(-up.z);
                if tilt > p.tilt_max {
                    let h = up.xy().normalize() * p.tilt_max.sin();
                    up = Vector3::new(h.x, h.y, -p.tilt_max.cos());
                }
                let f_max = t.translation.specific_thrust_max;
                let raw_mag = (g - a_sp.z) / (-up.z);
                let mag = raw_mag.clamp(p.thrust_min, f_max);
                let f = up * mag;
                // PX4 anti-windup: vertical stop, horizontal tracking with gain 2/P
                if (raw_mag <= p.thrust_min && e_v.z >= 0.0) || (raw_mag >= f_max && e_v.z <= 0.0) {
                    e_v.z = 0.0;
                }
                let a_xy = a_sp.xy();
                let produced = f.xy();
                let limited = if a_xy.norm_squared() > produced.norm_squared() {
                    produced
                } else {
                    a_xy
                };
                let arw = 2.0 / pxy.max(1e-6);
                e_v.x -= arw * (a_xy.x - limited.x);
                e_v.y -= arw * (a_xy.y - limited.y);
                st.velocity_integral += kvi.component_mul(&e_v) * dt;
                st.velocity_integral.z = st.velocity_integral.z.clamp(-g, g);
                let thrust = m.mass * mag;

                // attitude: PX4's reduced attitude error with yaw weight
                let qd = attitude_from_thrust(&up, yaw.pos);
                let (eq, rate_sp) = attitude_rate(p, &q, &qd, yaw.vel);
                (r, yaw, f, thrust, up, eq, rate_sp)
            }
            ControlTarget::Attitude(cmd) => {
                st.bypassed = true;
                let heading = JerkLimitedAxis::at(yaw_of(&q));
                st.shaping.set_yaw(heading);
                let thrust = cmd.thrust.clamp(0.0, 1.0) * collective_max(m, t);
                let up = thrust_axis(&q);
                let f = up * (thrust / m.mass);
                let (eq, rate_sp) = match cmd.orientation {
                    Orientation::Attitude(qd) => attitude_rate(p, &q, &qd, 0.0),
                    Orientation::Rates(w) => {
                        // PX4: body rates go to the rate PID as they are
                        let rate_max = Vector3::from(p.rate_max);
                        (
                            Vector3::zeros(),
                            w.zip_map(&rate_max, |w, l| w.clamp(-l, l)),
                        )
                    }
                };
                (
                    Shaping::measured(frame),
                    heading,
                    f,
                    thrust,
                    up,
                    eq,
                    rate_sp,
                )
            }
        };

        // rate PID → torque
        low_pass(
            &mut st.gyro_dot,
            (frame.gyro - st.gyro_prev) / dt,
            p.rate_derivative_tau,
            dt,
        );
        st.gyro_prev = frame.gyro;
        let e_w = rate_sp - frame.gyro;
        let u = Vector3::from(p.rate_p).component_mul(&e_w) + st.rate_integral
            - Vector3::from(p.rate_d).component_mul(&st.gyro_dot);
        for i in 0..3 {
            let frozen = if i < 2 {
                st.saturated[0]
            } else {
                st.saturated[1]
            };
            if !frozen {
                let i_factor = (1.0 - (e_w[i] / 400_f64.to_radians()).powi(2)).clamp(0.0, 1.0);
                st.rate_integral[i] = (st.rate_integral[i] + i_factor * p.rate_i[i] * e_w[i] * dt)
                    .clamp(-p.rate_i_limit[i], p.rate_i_limit[i]);
            }
        }
        let tau = u.component_mul(&self.authority);

        let (alloc, cmd) = st
            .actuation
            .actuate(t, m, thrust, &tau, &frame.rotor_speed, dt);
        st.saturated = [alloc.tilt_scale < 1.0, (alloc.yaw_scale - 1.0).abs() > 1e-9];
        let rotor = &st.actuation.rotor;
        self.diagnostics = ControllerDiagnostics {
            torque_command: cmd.torque,
            rotor_speed_command: alloc.speed,
            rotor: ObserverRotors {
                s: rotor.s(),
                v_hat: rotor.v_hat(),
            },
            specific_thrust: f,
            thrust,
            torque_demand: tau,
            thrust_direction_reference: up,
            attitude_error: eq,
            rotor_effectiveness: rotor.effectiveness(),
            reference: r,
            yaw_reference: yaw.pos,
            allocation_scale: [alloc.tilt_scale, alloc.yaw_scale],
            slew_limited: rotor.slew_limited(),
            ..Default::default()
        };
        cmd
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::geometry::{thrust_axis, yaw_of};
    use approx::assert_relative_eq;

    #[test]
    fn attitude_from_thrust_keeps_heading_and_thrust_axis() {
        let up = Vector3::new(0.2, -0.1, -1.0).normalize();
        let q = attitude_from_thrust(&up, 0.8);
        assert_relative_eq!(thrust_axis(&q), up, epsilon = 1e-12);
        let level = attitude_from_thrust(&Vector3::new(0.0, 0.0, -1.0), 0.8);
        assert_relative_eq!(yaw_of(&level), 0.8, epsilon = 1e-12);
    }
}
