//! How the vehicle answers each command: checks first (every refusal says why), then the
//! change of mode or state. Applied at a step boundary, never mid-tick.

use super::command::{
    Altitude, HostRequest, OffboardSetpoint, ParamQuery, Response, Severity, VehicleCommand,
    VehicleEvent,
};
use super::geo::Geodetic;
use super::guidance::{AfterClimb, Guide, LandingFor};
use super::mission::MissionError;
use super::mode::FlightMode;
use super::offboard::invalid_field;
use super::params::ParamOwner;
use super::settings::Settings;
use super::state::{Motors, Vehicle};
use crate::control::FlightController;

/// Fastest horizontal velocity an OFFBOARD setpoint may carry, m/s. Offboard setpoints are
/// refused beyond it rather than clamped (a setpoint stream is a trajectory: clamping one
/// sample would bend it). The automatic modes have their own, PX4's, limit (MPC_XY_VEL_MAX);
/// the formation leader keeps its velocity feed-forward inside this one.
pub const MAX_SPEED: f64 = 5.0;
/// Fastest vertical velocity an OFFBOARD setpoint may carry, m/s (PX4's default
/// MPC_Z_VEL_MAX_UP).
pub const MAX_CLIMB: f64 = 3.0;
/// Largest offboard acceleration, m/s²: about what the X-4 can pull at full tilt.
const MAX_ACCEL: f64 = 10.0;
/// Farthest a command may send the vehicle or move its home, m (the reposition limit).
const MAX_REACH: f64 = 10_000.0;
/// Highest take-off above home, m (the top of MIS_TAKEOFF_ALT's range).
const MAX_TAKEOFF_HEIGHT: f64 = 100.0;

/// Names the part of a finite offboard setpoint (local frame) beyond what the vehicle flies.
fn beyond_limits(sp: &OffboardSetpoint) -> Option<String> {
    if let Some(p) = sp.position
        && p.norm() > MAX_REACH
    {
        return Some(format!("position more than {MAX_REACH} m from the origin"));
    }
    if let Some(v) = sp.velocity
        && (v.xy().norm() > MAX_SPEED || v.z.abs() > MAX_CLIMB)
    {
        return Some(format!(
            "velocity beyond {MAX_SPEED} m/s horizontal or {MAX_CLIMB} m/s vertical"
        ));
    }
    if let Some(a) = sp.acceleration
        && a.norm() > MAX_ACCEL
    {
        return Some(format!("acceleration beyond {MAX_ACCEL} m/s²"));
    }
    if let Some(y) = sp.yaw.filter(|y| y.abs() > 2.0 * std::f64::consts::TAU) {
        return Some(format!("yaw {y} rad out of range"));
    }
    if let Some(r) = sp
        .yaw_rate
        .filter(|r| r.abs() > 2.0 * std::f64::consts::TAU)
    {
        return Some(format!("yaw_rate {r} rad/s beyond the limit"));
    }
    None
}
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// FAILURE_UNIT_SYSTEM_MOTOR.
const FAILURE_UNIT_MOTOR: u16 = 101;

impl Vehicle {
    /// Applies `cmd` at `now` and answers it. Refusals also go out as STATUSTEXT.
    pub fn command(&mut self, cmd: VehicleCommand, now: TimeUs) -> Response {
        let r = self.apply(cmd, now);
        if let Some(reason) = r.reason() {
            let reason = reason.to_string();
            self.say(Severity::Error, reason);
        }
        r
    }

    fn apply(&mut self, cmd: VehicleCommand, now: TimeUs) -> Response {
        use VehicleCommand as C;
        match cmd {
            C::Arm { arm: true, force } => self.cmd_arm(force, now),
            C::Arm { arm: false, force } => {
                if !self.armed {
                    Response::Accepted
                } else if self.flying() && !force {
                    Response::Denied(
                        "Disarm denied: in the air (land first, or force with 21196)".into(),
                    )
                } else {
                    self.disarm(if force { "forced" } else { "by command" });
                    Response::Accepted
                }
            }
            C::SetMode(m) => self.set_mode(m, now),
            C::Takeoff { altitude } => self.takeoff(altitude, now),
            C::Land => self.set_mode(FlightMode::Land, now),
            C::ReturnToLaunch => self.set_mode(FlightMode::Rtl, now),
            C::Hold => self.set_mode(FlightMode::Hold, now),
            C::Reposition { target, speed, yaw } => self.reposition(target, speed, yaw, now),
            C::ChangeSpeed(v) => {
                if v.is_finite() && v > 0.0 {
                    // PX4 caps a DO_CHANGE_SPEED at MPC_XY_VEL_MAX rather than refusing it
                    let v = self.clamp_speed(v, "Speed change");
                    self.speed_override = Some(v);
                    Response::Accepted
                } else {
                    Response::Denied(format!("Speed change denied: speed {v} is not positive"))
                }
            }
            C::SetHome(at) => {
                let p = match at {
                    None => self.frame.position,
                    Some(g)
                        if g.lat_deg.is_finite()
                            && g.lon_deg.is_finite()
                            && g.alt_m.is_finite() =>
                    {
                        if g.lat_deg.abs() > 90.0 || g.lon_deg.abs() > 180.0 {
                            return Response::Denied(
                                "Set home denied: latitude or longitude out of range".into(),
                            );
                        }
                        let p = self.cfg.plane.to_ned(&g);
                        if (p - self.frame.position).norm() > MAX_REACH {
                            return Response::Denied(format!(
                                "Set home denied: position more than {MAX_REACH} m away"
                            ));
                        }
                        p
                    }
                    Some(_) => {
                        return Response::Denied(
                            "Set home denied: position is not a number".into(),
                        );
                    }
                };
                self.home = p;
                self.events.push(VehicleEvent::HomeChanged);
                Response::Accepted
            }
            C::Reboot => {
                if self.armed {
                    return Response::Denied("Reboot denied: disarm first".into());
                }
                self.system_id = self.settings.system_id;
                self.mode = FlightMode::Hold;
                self.speed_override = None;
                self.failsafe = false;
                self.emergency = false;
                self.offboard.reset();
                self.say(Severity::Info, "Rebooted");
                Response::Accepted
            }
            C::MissionStart { first } => {
                if let Some(s) = first
                    && !self.mission.set_current(s)
                {
                    return Response::Denied(format!("Mission start denied: no item {s}"));
                }
                self.set_mode(FlightMode::Mission, now)
            }
            C::InjectFailure {
                unit,
                kind,
                instance,
            } => {
                if !self.settings.failure_injection {
                    return Response::Denied(
                        "Failure injection disabled: set SYS_FAILURE_EN to 1".into(),
                    );
                }
                if unit != FAILURE_UNIT_MOTOR {
                    return Response::Unsupported(format!(
                        "Failure unit {unit} not simulated (motors only: 101)"
                    ));
                }
                if !matches!(kind, 0 | 1 | 5) || instance > 4 {
                    return Response::Unsupported(format!(
                        "Motor failure type {kind} instance {instance} not simulated (types 0 ok, 1 off, 5 slow; instances 0-4)"
                    ));
                }
                self.host(HostRequest::InjectFailure {
                    unit,
                    kind,
                    instance,
                });
                self.say(
                    Severity::Warning,
                    format!("Failure injected: motor {instance} type {kind}"),
                );
                Response::Accepted
            }
            C::Setpoint(mut sp) => {
                if let Some(field) = invalid_field(&sp) {
                    return Response::Denied(format!(
                        "Offboard setpoint rejected: {field} is not a number"
                    ));
                }
                if let Some(why) = beyond_limits(&sp) {
                    return Response::Denied(format!("Offboard setpoint rejected: {why}"));
                }
                sp.position = sp.position.map(|p| p + self.local_origin);
                if let Some(why) = sp.position.and_then(|p| self.outside_fence(&p)) {
                    return Response::Denied(format!("Offboard setpoint rejected: position {why}"));
                }
                self.offboard.receive(sp, now);
                if self.mode == FlightMode::Offboard
                    && self.motors == Motors::Idle
                    && self.wants_air(&sp)
                {
                    let _ = self.start_motors(now);
                }
                Response::Accepted
            }
            C::ReadParams(q) => self.read_params(q),
            C::SetParam {
                name,
                mav_type,
                raw,
            } => self.set_param(&name, mav_type, raw, now),
            C::UploadMission(items) => match self.mission.upload(items) {
                Ok(()) => {
                    self.warn_mission_speeds();
                    self.say(
                        Severity::Info,
                        format!("Mission of {} items stored", self.mission.len()),
                    );
                    Response::Accepted
                }
                Err(e) => Response::MissionRejected {
                    result: match e {
                        MissionError::Unsupported { .. } => 3,
                        MissionError::UnsupportedFrame { .. } => 1,
                        MissionError::Invalid { .. } => 5,
                        MissionError::OutOfRange { result, .. } => result,
                        MissionError::TooMany { .. } => 4,
                    },
                    reason: format!("Mission rejected: {e}"),
                },
            },
            C::ReadMission => Response::Mission(self.mission.items().to_vec()),
            C::ClearMission => {
                if self.mode == FlightMode::Mission && self.flying() {
                    self.enter_hold(now, None);
                }
                self.mission.clear();
                Response::Accepted
            }
            C::Heartbeat(kind) => {
                self.heard(kind, now);
                Response::Accepted
            }
            C::SetMissionCurrent(seq) => {
                if self.mission.set_current(seq) {
                    if self.mode == FlightMode::Mission && self.flying() {
                        self.start_item(now);
                    }
                    Response::Accepted
                } else {
                    Response::Denied(format!("Set current denied: no mission item {seq}"))
                }
            }
        }
    }

    fn wants_air(&self, sp: &super::command::OffboardSetpoint) -> bool {
        sp.position
            .is_some_and(|p| p.z < self.frame.position.z - 0.3)
            || sp.velocity.is_some_and(|v| v.z < -0.1)
    }

    fn cmd_arm(&mut self, force: bool, now: TimeUs) -> Response {
        if self.armed {
            return Response::Accepted;
        }
        if !self.booted {
            return Response::TemporarilyRejected("Arming denied: no position estimate yet".into());
        }
        if !force && matches!(self.mode, FlightMode::Land | FlightMode::Rtl) {
            return Response::Denied(format!(
                "Arming denied: not in a mode to arm in ({}), switch to Hold",
                self.mode.name()
            ));
        }
        if !force
            && self.mode == FlightMode::Offboard
            && !self.offboard.fresh(now, self.settings.offboard_loss)
        {
            return Response::Denied(
                "Arming denied: offboard mode without a setpoint stream".into(),
            );
        }
        self.arm(now);
        match self.mode {
            FlightMode::Takeoff => self.guide = Guide::Pending(None, AfterClimb::Hold),
            FlightMode::Mission if !self.mission.is_empty() => {}
            FlightMode::Offboard => {
                if self.offboard.last().is_some_and(|sp| self.wants_air(sp)) {
                    let _ = self.start_motors(now);
                }
                return Response::Accepted;
            }
            _ => return Response::Accepted,
        }
        let _ = self.start_motors(now);
        Response::Accepted
    }

    fn takeoff(&mut self, altitude: Option<Altitude>, now: TimeUs) -> Response {
        if !self.armed {
            return Response::Denied("Takeoff denied: disarmed, arm first".into());
        }
        if self.flying() {
            return Response::Denied("Takeoff denied: already flying".into());
        }
        let z = match altitude {
            None => None,
            Some(Altitude::Amsl(a)) if a.is_finite() => Some(self.cfg.plane.origin().alt_m - a),
            Some(Altitude::AboveHome(h)) if h.is_finite() => Some(self.home.z - h),
            Some(_) => return Response::Denied("Takeoff denied: altitude is not a number".into()),
        };
        if let Some(z) = z
            && self.home.z - z > MAX_TAKEOFF_HEIGHT
        {
            return Response::Denied(format!(
                "Takeoff denied: altitude more than {MAX_TAKEOFF_HEIGHT} m above home"
            ));
        }
        if let Some(z) = z
            && z > self.frame.position.z - 0.5
        {
            return Response::Denied(
                "Takeoff denied: altitude is less than 0.5 m above the vehicle".into(),
            );
        }
        let top = self.home.z - self.settings.takeoff_alt;
        let at = Vector3::new(
            self.frame.position.x,
            self.frame.position.y,
            z.unwrap_or(top),
        );
        if let Some(why) = self.outside_fence(&at) {
            return Response::Denied(format!("Takeoff denied: altitude {why}"));
        }
        self.mode = FlightMode::Takeoff;
        self.guide = Guide::Pending(z, AfterClimb::Hold);
        match self.start_motors(now) {
            Ok(()) => Response::Accepted,
            Err(e) => Response::Denied(format!("Takeoff denied: {e}")),
        }
    }

    /// Switches mode, checking that it can be flown from here.
    pub(super) fn set_mode(&mut self, mode: FlightMode, now: TimeUs) -> Response {
        let flying = self.flying();
        match mode {
            FlightMode::Hold => {
                self.failsafe = false;
                self.enter_hold(now, None);
            }
            FlightMode::Takeoff => {
                if flying {
                    return Response::Denied("Takeoff denied: already flying".into());
                }
                self.mode = FlightMode::Takeoff;
                if self.armed {
                    self.guide = Guide::Pending(None, AfterClimb::Hold);
                    let _ = self.start_motors(now);
                }
            }
            FlightMode::Land => {
                self.mode = FlightMode::Land;
                self.offboard.reset();
                if flying {
                    self.start_descent(now, LandingFor::Land);
                } else if self.armed {
                    self.flew = true;
                    self.touchdown(now);
                } else {
                    self.mode = FlightMode::Hold;
                }
            }
            FlightMode::Rtl => {
                if !flying {
                    return Response::Denied("RTL denied: not flying".into());
                }
                self.mode = FlightMode::Rtl;
                self.offboard.reset();
                self.start_rtl(now);
            }
            FlightMode::Mission => {
                if self.mission.is_empty() {
                    return Response::Denied("Mission denied: no mission uploaded".into());
                }
                if self.mission.finished() {
                    self.mission.set_current(0);
                }
                if let Some(why) = self.mission_outside_fence() {
                    return Response::Denied(format!("Mission denied: {why}"));
                }
                self.mode = FlightMode::Mission;
                self.offboard.reset();
                if flying {
                    self.start_item(now);
                } else if self.armed {
                    let _ = self.start_motors(now);
                }
            }
            FlightMode::Offboard => {
                if !self.offboard.fresh(now, self.settings.offboard_loss) {
                    return Response::Denied(
                        "Offboard denied: no setpoint received (send SET_POSITION_TARGET first)"
                            .into(),
                    );
                }
                self.mode = FlightMode::Offboard;
                self.failsafe = false;
                if flying {
                    self.guide = Guide::Offboard;
                } else if self
                    .offboard
                    .last()
                    .is_some_and(|sp| self.armed && self.wants_air(sp))
                {
                    let _ = self.start_motors(now);
                }
            }
        }
        Response::Accepted
    }

    fn reposition(
        &mut self,
        target: Geodetic,
        speed: Option<f64>,
        yaw: Option<f64>,
        now: TimeUs,
    ) -> Response {
        let spooling = matches!(self.motors, Motors::Spool(_));
        if !self.flying() && !spooling {
            return Response::Denied("Reposition denied: not flying (take off first)".into());
        }
        // NaN means "keep this coordinate" (MAVLink's unset); anything else must be a place
        for (field, v, limit) in [
            ("latitude", target.lat_deg, 90.0),
            ("longitude", target.lon_deg, 180.0),
            ("altitude", target.alt_m, f64::MAX),
        ] {
            if v.is_infinite() || v.abs() > limit {
                return Response::Denied(format!("Reposition denied: {field} {v} out of range"));
            }
        }
        let here = self.cfg.plane.to_geodetic(&self.here());
        let pick = |v: f64, h: f64| if v.is_finite() { v } else { h };
        let g = Geodetic {
            lat_deg: pick(target.lat_deg, here.lat_deg),
            lon_deg: pick(target.lon_deg, here.lon_deg),
            alt_m: pick(target.alt_m, here.alt_m),
        };
        let to: Vector3<f64> = self.cfg.plane.to_ned(&g);
        if (to - self.here()).norm() > MAX_REACH {
            return Response::Denied("Reposition denied: target more than 10 km away".into());
        }
        if let Some(why) = self.outside_fence(&to) {
            return Response::Denied(format!("Reposition denied: target {why}"));
        }
        if let Some(s) = speed.filter(|s| s.is_infinite()) {
            return Response::Denied(format!("Reposition denied: speed {s} out of range"));
        }
        // PX4 reads param4 in radians (MAVSDK sends it so)
        if let Some(y) = yaw.filter(|y| y.abs() > 2.0 * std::f64::consts::TAU) {
            return Response::Denied(format!("Reposition denied: yaw {y} rad out of range"));
        }
        let speed = match speed.filter(|s| s.is_finite() && *s > 0.0) {
            Some(s) => self.clamp_speed(s, "Reposition speed"),
            None => self.cruise(),
        };
        let yaw = yaw.filter(|y| y.is_finite()).unwrap_or(self.yaw());
        let reposition = AfterClimb::Reposition { to, speed, yaw };
        // during the take-off (spool-up or climb) PX4 switches to Hold at once; the climb is
        // finished first, then the vehicle flies there
        match self.guide {
            Guide::Pending(z, _) if spooling => {
                self.mode = FlightMode::Hold;
                self.guide = Guide::Pending(z, reposition);
            }
            _ if spooling => {
                // a mission's spool-up: its climb to MIS_TAKEOFF_ALT, then there
                self.mode = FlightMode::Hold;
                self.guide = Guide::Pending(None, reposition);
            }
            Guide::Climb(leg, _) => {
                self.mode = FlightMode::Hold;
                self.offboard.reset();
                self.guide = Guide::Climb(leg, reposition);
            }
            _ => self.enter_hold(now, Some((to, speed, yaw))),
        }
        Response::Accepted
    }

    /// Says which DO_CHANGE_SPEED items of a mission just stored ask for more than
    /// MPC_XY_VEL_MAX: they are flown at the limit (PX4 stores and caps them, never refuses).
    fn warn_mission_speeds(&mut self) {
        let max = self.settings.xy_vel_max;
        let fast: Vec<(usize, f32)> = self
            .mission
            .items()
            .iter()
            .enumerate()
            .filter(|(_, i)| {
                i.command == super::mission::DO_CHANGE_SPEED && f64::from(i.params[1]) > max
            })
            .map(|(k, i)| (k, i.params[1]))
            .collect();
        for (seq, v) in fast {
            self.say(
                Severity::Warning,
                format!(
                    "Mission item {seq}: speed {v} m/s above MPC_XY_VEL_MAX, will fly {max} m/s"
                ),
            );
        }
    }

    fn read_params(&self, q: ParamQuery) -> Response {
        let count = self.params.count();
        let entry = |i: usize| self.params.get(i);
        match q {
            ParamQuery::All => Response::Params {
                entries: (0..count).filter_map(entry).collect(),
                count,
            },
            ParamQuery::Index(i) => match entry(i.into()) {
                Some(e) => Response::Params {
                    entries: vec![e],
                    count,
                },
                None => Response::ParamError {
                    name: format!("#{i}"),
                    missing: true,
                    reason: format!("Parameter index {i} does not exist"),
                },
            },
            ParamQuery::Name(n) => match self.params.find(&n).and_then(entry) {
                Some(e) => Response::Params {
                    entries: vec![e],
                    count,
                },
                None => Response::ParamError {
                    reason: format!("Parameter {n} does not exist"),
                    name: n,
                    missing: true,
                },
            },
        }
    }

    fn set_param(&mut self, name: &str, mav_type: u8, raw: f32, now: TimeUs) -> Response {
        let missing = |why: String| Response::ParamError {
            name: name.into(),
            missing: true,
            reason: why,
        };
        let Some(index) = self.params.find(name) else {
            return missing(format!("Parameter {name} does not exist"));
        };
        let Some((kind, range)) = self.params.kind_and_range(index) else {
            return missing(format!("Parameter {name} does not exist"));
        };
        let bad = |why: String| Response::ParamError {
            name: name.into(),
            missing: false,
            reason: why,
        };
        let Some(value) = kind.decode(mav_type, raw, range) else {
            return bad(format!("Parameter {name} rejected: value is not a number"));
        };
        let changed = match self.params.set(index, value) {
            Ok(c) => c,
            Err(e) => return bad(format!("Parameter rejected: {e}")),
        };
        let count = self.params.count();
        for i in changed {
            if let Some(e) = self.params.get(i) {
                if self.params.owner(i) == ParamOwner::Host {
                    self.host(HostRequest::Param {
                        name: e.name.clone(),
                        value: e.value,
                    });
                }
                self.events.push(VehicleEvent::ParamChanged(e, count));
            }
        }
        self.settings = Settings::from_params(&self.params);
        if name.starts_with("SMDO_") && self.controller.is_some() {
            // the loops' gains are fixed at construction: restart them on the new tuning
            // (each loop starts again from the measured state, so the change is bumpless
            // up to the observers re-learning the disturbance)
            self.controller = Some(FlightController::new(
                self.cfg.controller,
                &self.cfg.model,
                self.params.tuning(),
                self.cfg.dt,
            ));
        }
        if name == "MAV_SYS_ID" && self.settings.system_id != self.system_id {
            self.say(Severity::Info, "MAV_SYS_ID takes effect after reboot");
        }
        let _ = now;
        Response::Accepted
    }
}

#[cfg(test)]
#[path = "dispatch_tests.rs"]
mod tests;
