//! The chapter's cascade: three nested sliding-mode loops, each driven by its SMDO.
//!
//! One tick (recipe §2): shape the references → loop 1 (γ) → thrust-direction reference →
//! loop 2 and inverse dynamics (τ_d) → allocation → loop 3 (motor torques) → close every observer
//! with the control actually realised (measured rotor speeds, the torque actually commanded).

use super::Setpoint;
use super::attitude::AttitudeLoop;
use super::attitude_reference::{AttitudeReference, rate_feed_forward};
use super::chain::{Actuation, Shaping, realised_specific_thrust};
use super::diagnostics::{ControllerDiagnostics, ObserverRotors, ObserverVector};
use super::geometry::thrust_axis;
use super::model::AirframeModel;
use super::translation::TranslationLoop;
use super::tuning::Tuning;
use crate::hal::{MotorCommand, SensorFrame};

/// Everything the SMDO cascade carries from tick to tick.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    shaping: Shaping,
    translation: TranslationLoop,
    reference: AttitudeReference,
    attitude: AttitudeLoop,
    actuation: Actuation,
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

    /// One control tick.
    pub fn update(&mut self, frame: &SensorFrame, sp: &Setpoint) -> MotorCommand {
        let (t, m, dt) = (&self.tuning, &self.model, self.dt);
        let st = self.state.get_or_insert_with(|| State {
            shaping: Shaping::new(frame),
            translation: TranslationLoop::new(&t.translation, &frame.velocity),
            reference: AttitudeReference::at(thrust_axis(&frame.attitude)),
            attitude: AttitudeLoop::new(&t.attitude, m, &frame.gyro),
            actuation: Actuation::new(t, m, frame),
        });
        let (r, yaw) = st.shaping.update(t, frame, sp, dt);

        // loop 1: translation → γ, collective thrust on the current thrust axis
        let out = st.translation.command(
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

        // thrust-direction reference, with the rate of the feed-forward part of γ
        let w_ff = rate_feed_forward(&gamma, &r.jerk);
        st.reference
            .step(&t.attitude_reference, &gamma.normalize(), &w_ff, dt);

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
        st.translation.advance(&f_real, m.gravity, dt);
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
