//! One vehicle of a headless run: everything its part of a step reads and writes, and
//! the log row it fills.

use super::super::log::{Row, col};
use super::super::metrics::MetricSample;
use super::super::setpoint_program::Command;
use super::super::world::{SimAgent, StepOutcome};
use crate::physics::CrashRecord;
use autopilot::control::{ControllerDiagnostics, FlightController, Setpoint};
use autopilot::formation::VehicleFix;
use autopilot::hal::{SensorFrame, TimeUs};

/// One vehicle of the run with everything its part of a step reads and writes, so that
/// part touches nothing shared and can run on any thread.
pub(super) struct Agent {
    pub(super) world: SimAgent,
    pub(super) controller: FlightController,
    /// The sensor frame of the coming step (sampled at the end of the previous one).
    pub(super) frame: SensorFrame,
    /// What the metrics take of this step.
    pub(super) sample: MetricSample,
    /// This step's log row (filled only on logged steps).
    pub(super) row: Row,
}

/// What the step hands on of one vehicle's part: the fix the next step's commands come
/// from and the metric sample.
#[derive(Debug, Clone, Copy)]
pub(super) struct Report {
    pub(super) fix: VehicleFix,
    pub(super) sample: MetricSample,
    /// Its crash, once it has had one (for the console).
    pub(super) crash: Option<CrashRecord>,
}

impl Agent {
    /// The fix of the frame sampled for the coming step, and this step's metric sample.
    pub(super) fn report(&self) -> Report {
        Report {
            fix: VehicleFix {
                position: self.frame.position,
                velocity: self.frame.velocity,
            },
            sample: self.sample,
            crash: self.world.body.crash().copied(),
        }
    }

    /// The vehicle's part of step `time`: control on the frame sampled before, wind and
    /// plant, the metric sample, the log row if `log_now`, and the frame of the next step
    /// at `next` (none after the last step).
    pub(super) fn advance(
        &mut self,
        c: &Command,
        time: TimeUs,
        dt: f64,
        log_now: bool,
        next: Option<TimeUs>,
    ) {
        let setpoint = Setpoint {
            position: c.reference.position,
            velocity: c.reference.velocity,
            acceleration: c.reference.acceleration,
            yaw: c.yaw,
        };
        let motor = self.controller.update(&self.frame, &setpoint);
        let step = self.world.step(&motor, time, dt);
        let p = self.world.body.params();
        self.sample = MetricSample {
            position: step.state.position,
            command: c.reference.position,
            reference: self.controller.diagnostics().reference.position,
            on_ground: step.grounded,
            tilt: step.state.tilt(),
            torque_at_limit: step.applied.iter().zip(&motor.torque).any(|(&ta, &tc)| {
                tc >= p.torque_max - 1e-12 || tc <= p.torque_min + 1e-12 || ta.is_nan()
            }),
        };
        if log_now {
            fill_row(
                &mut self.row,
                &StepView {
                    t: time.as_secs_f64(),
                    tilt: self.sample.tilt,
                    step: &step,
                    setpoint: &setpoint,
                },
                self.controller.diagnostics(),
            );
        }
        if let Some(next) = next {
            self.frame = self.world.sense(next);
        }
    }
}

/// What one vehicle's log row shows of a step: the state at the step's start and what was
/// applied during it.
struct StepView<'a> {
    t: f64,
    /// The tilt at the step's start, rad (the metric sample's: `acos` once per step).
    tilt: f64,
    step: &'a StepOutcome,
    setpoint: &'a Setpoint,
}

fn fill_row(row: &mut Row, v: &StepView, d: &ControllerDiagnostics) {
    // Column positions, worked out by the compiler (`col` is a `const fn`).
    const TAU_C: usize = col("tau_c1");
    const X_R: usize = col("x_r");
    const S_X: usize = col("s_x");
    const VHAT_X: usize = col("vhat_x");
    const ETA: usize = col("eta1");
    const WIND: usize = col("wind_n");
    const TILT: usize = col("tilt_deg");
    const ON_GROUND: usize = col("on_ground");
    let s = &v.step.state;
    let q = s.attitude.quaternion();
    row[0] = v.t;
    row[1..4].copy_from_slice(s.position.as_slice());
    row[4..7].copy_from_slice(s.ground_velocity().as_slice());
    row[7..11].copy_from_slice(&[q.w, q.i, q.j, q.k]);
    row[11..14].copy_from_slice(s.body_rate.as_slice());
    row[14..18].copy_from_slice(&s.rotor_speed);
    row[18..22].copy_from_slice(&v.step.applied);
    row[22..25].copy_from_slice(v.setpoint.position.as_slice());
    row[TAU_C..TAU_C + 4].copy_from_slice(&d.torque_command);
    row[X_R..X_R + 3].copy_from_slice(d.reference.position.as_slice());
    row[S_X..S_X + 3].copy_from_slice(d.translation.s.as_slice());
    row[VHAT_X..VHAT_X + 3].copy_from_slice(d.translation.v_hat.as_slice());
    row[ETA..ETA + 4].copy_from_slice(&d.rotor_effectiveness);
    row[WIND..WIND + 3].copy_from_slice(v.step.wind.as_slice());
    row[TILT] = v.tilt.to_degrees();
    row[ON_GROUND] = if v.step.grounded { 1.0 } else { 0.0 };
}
