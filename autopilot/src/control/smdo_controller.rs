//! The chapter's cascade: three nested sliding-mode loops, each driven by its SMDO.
//!
//! One tick: shape the references → loop 1 (γ) → thrust-direction reference → loop 2 and inverse
//! dynamics (τ_d) → allocation → loop 3 (motor torques) → close every observer with the control
//! actually realised (measured rotor speeds, the torque actually commanded).
//!
//! An attitude command skips loop 1: its attitude (or the attitude its body rates integrate
//! to) becomes the thrust-direction and yaw references, its thrust the collective.

use super::Setpoint;
use super::attitude::AttitudeLoop;
use super::attitude_reference::{AttitudeReference, rate_feed_forward};
use super::chain::{Actuation, Shaping, realised_specific_thrust};
use super::diagnostics::{ControllerDiagnostics, ObserverRotors, ObserverVector};
use super::geometry::{thrust_axis, yaw_of};
use super::memo::{Memo, low_pass_gain};
use super::model::AirframeModel;
use super::position_reference::PositionReference;
use super::rate_reference::RateReference;
use super::shaping::JerkLimitedAxis;
use super::target::{AttitudeCommand, ControlTarget, Orientation, collective_max};
use super::translation::TranslationLoop;
use super::tuning::Tuning;
use crate::hal::{MotorCommand, SensorFrame};
use nalgebra::Vector3;

/// Everything the SMDO cascade carries from tick to tick.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    shaping: Shaping,
    translation: TranslationLoop,
    reference: AttitudeReference,
    attitude: AttitudeLoop,
    actuation: Actuation,
    /// The translation observer's v̂ at the last tick and its low-passed rate (world, m/s³).
    disturbance: DisturbanceRate,
    /// Loop 1 was bypassed at the last tick (an attitude command): a trajectory restarts it.
    bypassed: bool,
    /// The body-rate reference while body rates are commanded.
    rates: Option<RateReference>,
}

/// The rate of the translation observer's estimate v̂, low-passed: the part of γ̇ that the
/// reference's feed-forward would otherwise miss.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct DisturbanceRate {
    last: Option<nalgebra::Vector3<f64>>,
    rate: nalgebra::Vector3<f64>,
    gain: Memo,
}

impl DisturbanceRate {
    fn update(
        &mut self,
        v_hat: nalgebra::Vector3<f64>,
        tau: f64,
        dt: f64,
    ) -> nalgebra::Vector3<f64> {
        let raw = self
            .last
            .map_or_else(nalgebra::Vector3::zeros, |l| (v_hat - l) / dt);
        self.last = Some(v_hat);
        let c = self.gain.get(dt, tau, low_pass_gain);
        self.rate += (raw - self.rate) * c;
        self.rate
    }
}

/// The SMDO flight controller.
#[derive(Debug, Clone, PartialEq)]
pub struct SmdoController {
    model: AirframeModel,
    tuning: Tuning,
    dt: f64,
    state: Option<State>,
    diagnostics: ControllerDiagnostics,
}

impl SmdoController {
    /// A controller for `model` with `tuning`, called every `dt` seconds. Its loops start from the
    /// first sensor frame (observers at s = 0, references at the measured state).
    pub fn new(model: &AirframeModel, tuning: &Tuning, dt: f64) -> Self {
        SmdoController {
            model: *model,
            tuning: *tuning,
            dt,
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

    /// One control tick on whatever `target` asks the cascade to close its loops on.
    pub fn track(&mut self, frame: &SensorFrame, target: &ControlTarget) -> MotorCommand {
        let (t, m, dt) = (&self.tuning, &self.model, self.dt);
        let st = self.state.get_or_insert_with(|| State {
            shaping: Shaping::new(frame),
            translation: TranslationLoop::new(&t.translation, &frame.velocity),
            reference: AttitudeReference::at(thrust_axis(&frame.attitude)),
            attitude: AttitudeLoop::new(&t.attitude, m, &frame.gyro),
            actuation: Actuation::new(t, m, frame),
            disturbance: DisturbanceRate::default(),
            bypassed: false,
            rates: None,
        });
        let (r, yaw, gamma, thrust) = match target {
            ControlTarget::Trajectory(sp) => {
                if st.bypassed {
                    st.resume(t, frame);
                }
                st.trajectory(t, m, frame, sp, dt)
            }
            ControlTarget::Attitude(cmd) => st.attitude_command(t, m, frame, cmd, dt),
        };

        // loop 2 and inverse dynamics
        let att = st.attitude.command(
            &t.attitude,
            m,
            &st.reference,
            &yaw,
            &frame.attitude,
            &frame.gyro,
            &frame.rotor_speed,
            dt,
        );

        // allocation and loop 3
        let (alloc, cmd) = st
            .actuation
            .actuate(t, m, thrust, &att.torque, &frame.rotor_speed, dt);

        // close the outer observers with what the measured rotor speeds realise
        let f_real = realised_specific_thrust(m, frame);
        if !st.bypassed {
            st.translation.advance(&f_real, m.gravity, dt);
        }
        st.attitude.advance(m, &frame.gyro, &frame.rotor_speed, dt);

        let rotor = &st.actuation.rotor;
        self.diagnostics = ControllerDiagnostics {
            torque_command: cmd.torque,
            rotor_speed_command: alloc.speed,
            translation: ObserverVector {
                s: st.translation.observer().s(),
                v_hat: st.translation.observer().v_hat(),
            },
            attitude: ObserverVector {
                s: st.attitude.observer().s(),
                v_hat: st.attitude.observer().v_hat(),
            },
            rotor: ObserverRotors {
                s: rotor.s(),
                v_hat: rotor.v_hat(),
            },
            specific_thrust: gamma,
            thrust,
            torque_demand: att.torque,
            thrust_direction_reference: st.reference.direction,
            attitude_error: att.error,
            rotor_effectiveness: rotor.effectiveness(),
            reference: r,
            yaw_reference: yaw.pos,
            allocation_scale: [alloc.tilt_scale, alloc.yaw_scale],
            slew_limited: rotor.slew_limited(),
        };
        cmd
    }
}

impl State {
    /// Loop 1 on the shaped trajectory: the position and yaw references, γ and the
    /// collective thrust on the current thrust axis; the thrust-direction reference steps
    /// towards γ with the rate of its feed-forward part.
    fn trajectory(
        &mut self,
        t: &Tuning,
        m: &AirframeModel,
        frame: &SensorFrame,
        sp: &Setpoint,
        dt: f64,
    ) -> (PositionReference, JerkLimitedAxis, Vector3<f64>, f64) {
        let (r, yaw) = self.shaping.update(t, frame, sp, dt);
        let out = self.translation.command(
            &t.translation,
            &r,
            &frame.position,
            &frame.velocity,
            m.gravity,
            dt,
        );
        let gamma = out.gamma;
        let n_cur = thrust_axis(&frame.attitude);
        let thrust = m.mass * gamma.dot(&n_cur).max(t.translation.thrust_floor);

        let ar = &t.attitude_reference;
        let jerk_ff = if ar.disturbance_feed_forward > 0.0 {
            let v_hat = self.translation.observer().v_hat();
            r.jerk
                + self
                    .disturbance
                    .update(v_hat, ar.disturbance_feed_forward_tau, dt)
                    * ar.disturbance_feed_forward
        } else {
            r.jerk
        };
        let w_ff = rate_feed_forward(&gamma, &jerk_ff);
        self.reference
            .step(&t.attitude_reference, &gamma.normalize(), &w_ff, dt);
        (r, yaw, gamma, thrust)
    }

    /// An attitude command in place of loop 1: an attitude steers the thrust-direction and
    /// yaw references towards it; body rates drive the rate reference, which sets both.
    /// The collective is the commanded share of full thrust.
    fn attitude_command(
        &mut self,
        t: &Tuning,
        m: &AirframeModel,
        frame: &SensorFrame,
        cmd: &AttitudeCommand,
        dt: f64,
    ) -> (PositionReference, JerkLimitedAxis, Vector3<f64>, f64) {
        self.bypassed = true;
        let yaw = match cmd.orientation {
            Orientation::Attitude(q) => {
                self.rates = None;
                self.reference.step(
                    &t.attitude_reference,
                    &thrust_axis(&q),
                    &Vector3::zeros(),
                    dt,
                );
                self.shaping.steer_yaw(t, yaw_of(&q), dt)
            }
            Orientation::Rates(w) => {
                let rates = self
                    .rates
                    .get_or_insert_with(|| RateReference::at(&frame.attitude, &frame.gyro));
                rates.step(
                    &t.attitude_reference,
                    &t.yaw_reference,
                    &w,
                    &frame.attitude,
                    dt,
                );
                let (tilt, heading) = rates.as_references();
                self.reference = tilt;
                self.shaping.set_yaw(heading);
                heading
            }
        };
        let thrust = cmd.thrust.clamp(0.0, 1.0) * collective_max(m, t);
        let gamma = thrust_axis(&frame.attitude) * (thrust / m.mass);
        (Shaping::measured(frame), yaw, gamma, thrust)
    }

    /// Back from an attitude command to a trajectory: loop 1 and the position reference
    /// start again from the measured state, as at the first tick.
    fn resume(&mut self, t: &Tuning, frame: &SensorFrame) {
        self.translation = TranslationLoop::new(&t.translation, &frame.velocity);
        self.disturbance = DisturbanceRate::default();
        self.shaping.restart_position();
        self.bypassed = false;
        self.rates = None;
    }
}

#[cfg(test)]
mod disturbance_rate_tests {
    use super::DisturbanceRate;
    use nalgebra::Vector3;

    /// A v̂ that ramps at 4 m/s³ (a 2 m/s gust over 1.5 s, near its steepest) is reported at
    /// that rate once the low-pass has settled, and the first tick reports no rate at all.
    #[test]
    fn the_rate_of_a_ramp_is_its_slope() {
        let mut d = DisturbanceRate::default();
        let slope = Vector3::new(0.0, 4.0, -1.0);
        let dt = 1e-3;
        assert_eq!(d.update(Vector3::zeros(), 0.03, dt), Vector3::zeros());
        let mut rate = Vector3::zeros();
        for k in 1..=500 {
            rate = d.update(slope * (k as f64 * dt), 0.03, dt);
        }
        assert!((rate - slope).norm() < 1e-3, "rate {rate}");
    }
}
