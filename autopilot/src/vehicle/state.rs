//! The vehicle: flight modes, arming and failsafes around the flight controller, stepped by
//! [`Vehicle::tick`] once per control period. Pure: time comes in with every call, commands
//! arrive through [`Vehicle::command`] at step boundaries, events leave through
//! [`Vehicle::drain_events`].

use super::alarms::Alarms;
use super::battery::BatteryMonitor;
use super::command::{HostRequest, Severity, VehicleEvent};
use super::failsafe::LinkWatch;
use super::geo::TangentPlane;
use super::geofence::GeoFence;
use super::guidance::Guide;
use super::manual::ManualInput;
use super::mission::Mission;
use super::mode::{FlightMode, LandedState};
use super::offboard::OffboardState;
use super::origins::Origins;
use super::params::{ParamDef, Params};
use super::power::{Motors, Power};
use super::rally::RallyPoints;
use super::sensor_watch::SensorWatch;
use super::settings::{Settings, own_params};
use super::telemetry::{MissionProgress, Telemetry};
use crate::control::{AirframeModel, ControlTarget, ControllerKind, Setpoint, Tuning};
use crate::hal::{MotorCommand, ROTOR_COUNT, SensorFrame, TimeUs};
use nalgebra::Vector3;

/// Rotor speed the motors idle at when armed on the ground, rad/s.
const IDLE_SPEED: f64 = 150.0;
/// Share of the hover rotor speed the motors spool up to before the controller takes over.
const SPOOL_SHARE: f64 = 0.95;
/// Longest spool-up, s.
const SPOOL_MAX: f64 = 2.0;

/// How a vehicle is built.
#[derive(Debug, Clone)]
pub struct VehicleConfig {
    /// MAVLink system id at boot.
    pub system_id: u8,
    /// Which controller flies.
    pub controller: ControllerKind,
    /// The airframe model the controller believes in.
    pub model: AirframeModel,
    /// Initial tuning (changeable through the SMDO_* parameters).
    pub tuning: Tuning,
    /// Control period, s.
    pub dt: f64,
    /// Geodetic origin of the world frame.
    pub plane: TangentPlane,
    /// The host's parameters (SIM_*), stored and echoed but passed on uninterpreted.
    pub host_params: Vec<ParamDef>,
}

/// One autopilot.
///
/// Its state is a handful of owned parts, each with its own methods and invariants; the
/// mode logic around them is spread over this module's files by concern (commands in
/// `dispatch/`, guidance, failsafes, the geofence, crashes).
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// How it was built (airframe, controller kind, control period, geodetic origin).
    pub(super) cfg: VehicleConfig,
    /// The parameter table, and the typed settings read from it after every change.
    pub(super) params: Params,
    pub(super) settings: Settings,
    /// The system id in use (MAV_SYS_ID takes effect at reboot).
    pub(super) system_id: u8,
    /// Arming, the motors and the flight controller.
    pub(super) power: Power,
    /// Home and the local origin.
    pub(super) origins: Origins,
    /// Failsafe, crash and fence-breach state.
    pub(super) alarms: Alarms,
    /// The flight mode, and how guidance flies it now.
    pub(super) mode: FlightMode,
    pub(super) guide: Guide,
    /// The stored mission, and a DO_CHANGE_SPEED in force for the automatic modes.
    pub(super) mission: Mission,
    pub(super) speed_override: Option<f64>,
    /// The uploaded geofence and rally points.
    pub(super) fence: GeoFence,
    pub(super) rally: RallyPoints,
    /// The offboard setpoint stream.
    pub(super) offboard: OffboardState,
    /// The sticks (MANUAL_CONTROL).
    pub(super) manual: ManualInput,
    /// When each kind of peer was last heard (the link-loss failsafes).
    pub(super) links: LinkWatch,
    /// The flight pack's estimated charge and warning level.
    pub(super) battery: BatteryMonitor,
    /// The setpoint flown last step (where a new mode starts from, and telemetry's target).
    pub(super) last_setpoint: Option<Setpoint>,
    /// The sensor frame of this step.
    pub(super) frame: SensorFrame,
    /// Which sensors have gone silent, and whether the landing flown now is the
    /// position-loss descent (position_loss.rs).
    pub(super) sensors: SensorWatch,
    pub(super) blind_descent: bool,
    /// What the vehicle announces, until the host drains it.
    pub(super) events: Vec<VehicleEvent>,
    /// Arming, mode and landed state at the last step: a change sends a heartbeat at once.
    last_state: (bool, FlightMode, LandedState),
}

impl Vehicle {
    /// A vehicle on the ground, disarmed, in Hold; home is set from its first sensor frame.
    pub fn new(cfg: VehicleConfig) -> Self {
        let params = Params::new(
            own_params(
                cfg.system_id,
                crate::control::hover_thrust(&cfg.model, &cfg.tuning),
            ),
            cfg.tuning,
            cfg.host_params.clone(),
        );
        let settings = Settings::from_params(&params);
        let frame = SensorFrame::at_rest(TimeUs::ZERO, Vector3::zeros(), cfg.model.gravity);
        Vehicle {
            system_id: cfg.system_id,
            params,
            settings,
            power: Power::default(),
            origins: Origins::default(),
            alarms: Alarms::default(),
            mode: FlightMode::Hold,
            guide: Guide::Ground,
            mission: Mission::default(),
            speed_override: None,
            fence: GeoFence::default(),
            rally: RallyPoints::default(),
            offboard: OffboardState::default(),
            manual: ManualInput::default(),
            links: LinkWatch::default(),
            battery: BatteryMonitor::default(),
            last_setpoint: None,
            frame,
            sensors: SensorWatch::default(),
            blind_descent: false,
            events: Vec::new(),
            last_state: (false, FlightMode::Hold, LandedState::OnGround),
            cfg,
        }
    }

    /// One control period: reads the sensors, runs the mode logic and the controller, and
    /// returns the motor command with the vehicle's telemetry.
    pub fn tick(&mut self, frame: &SensorFrame, now: TimeUs) -> (MotorCommand, Telemetry) {
        self.frame = *frame;
        if self.origins.fix(frame.position) {
            self.events.push(VehicleEvent::HomeChanged);
        }
        self.check_timers(now);
        let motor = match self.power.motors() {
            Motors::Off => MotorCommand::OFF,
            Motors::Idle => self.hold_speed(IDLE_SPEED),
            Motors::Spool(since) => self.spool(since, now),
            Motors::Flying => self.fly(now),
        };
        let state = (self.power.armed(), self.mode, self.landed_state());
        if state != self.last_state {
            self.last_state = state;
            self.events.push(VehicleEvent::StateChanged);
        }
        (motor, self.telemetry(now))
    }

    /// Events since the last call (heartbeat-now, status texts, parameter changes, host
    /// requests), oldest first.
    pub fn drain_events(&mut self) -> std::vec::Drain<'_, VehicleEvent> {
        self.events.drain(..)
    }

    /// The current MAVLink system id.
    pub fn system_id(&self) -> u8 {
        self.system_id
    }

    /// The flight mode now: a host compares it around each command to tell the console who
    /// changed it (the command's sender, or the vehicle itself during a tick).
    pub fn mode(&self) -> FlightMode {
        self.mode
    }

    /// The parameter table.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The stored mission.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    pub(super) fn say(&mut self, severity: Severity, text: impl Into<String>) {
        self.events
            .push(VehicleEvent::StatusText(severity, text.into()));
    }

    pub(super) fn host(&mut self, r: HostRequest) {
        self.events.push(VehicleEvent::Host(r));
    }

    /// The landed state as EXTENDED_SYS_STATE reports it.
    pub fn landed_state(&self) -> LandedState {
        match self.power.motors() {
            Motors::Off | Motors::Idle => LandedState::OnGround,
            Motors::Spool(_) => LandedState::Takeoff,
            Motors::Flying => self.guide.landed_state(),
        }
    }

    /// Whether the vehicle is flying (controller in charge).
    pub fn flying(&self) -> bool {
        self.power.flying()
    }

    pub(super) fn cruise(&self) -> f64 {
        self.speed_override.unwrap_or(self.settings.cruise)
    }

    /// The position the vehicle is told to hold when a mode starts: the last setpoint if it
    /// flies (no jump), else where it is.
    pub(super) fn here(&self) -> Vector3<f64> {
        match (self.power.motors(), self.last_setpoint) {
            (Motors::Flying, Some(sp)) => sp.position,
            _ => self.frame.position,
        }
    }

    pub(super) fn yaw(&self) -> f64 {
        crate::control::geometry::yaw_of(&self.frame.attitude)
    }

    fn hold_speed(&self, speed: f64) -> MotorCommand {
        MotorCommand {
            torque: [self.cfg.model.steady_torque(speed); ROTOR_COUNT],
        }
    }

    fn spool(&mut self, since: TimeUs, now: TimeUs) -> MotorCommand {
        let m = &self.cfg.model;
        let target = SPOOL_SHARE * m.hover_speed();
        let slowest = self
            .frame
            .rotor_speed
            .iter()
            .copied()
            .fold(f64::MAX, f64::min);
        if slowest >= 0.98 * target || (now - since).as_secs_f64() > SPOOL_MAX {
            self.power
                .take_over(self.cfg.controller, m, self.params.tuning(), self.cfg.dt);
            self.begin_flight(now);
            return self.fly(now);
        }
        let mut cmd = self.hold_speed(target);
        for (t, w) in cmd.torque.iter_mut().zip(&self.frame.rotor_speed) {
            if *w < 0.97 * target {
                *t = 0.6 * m.torque_max;
            }
        }
        cmd
    }

    fn fly(&mut self, now: TimeUs) -> MotorCommand {
        let Some(target) = self.guide(now) else {
            return MotorCommand::OFF;
        };
        // an attitude leaves no position setpoint: what follows it starts where the vehicle is
        self.last_setpoint = match target {
            ControlTarget::Trajectory(sp) => Some(sp),
            ControlTarget::Attitude(_) => None,
        };
        let frame = self.control_frame(&target);
        match self.power.controller() {
            Some(c) => c.track(&frame, &target),
            None => self.hold_speed(IDLE_SPEED),
        }
    }

    /// Arms: motors idle, the pre-take-off disarm timer runs.
    pub(super) fn arm(&mut self, now: TimeUs) {
        self.power.arm(now);
        self.manual.arming(now, self.settings.rc_loss);
        self.alarms.clear_crash();
        // every arming here comes from a command (no RC, no auto-arm): PX4's own words
        self.say(Severity::Info, "Armed by external command");
    }

    /// Disarms at once (motors stop), and falls back to Hold as PX4 does after landing.
    pub(super) fn disarm(&mut self, why: &str) {
        self.power.disarm();
        self.last_setpoint = None;
        self.guide = Guide::Ground;
        self.alarms.clear_failsafe();
        // PX4 stays in the mission, and in the stick modes, after a disarm
        if !(self.mode == FlightMode::Mission || self.mode.is_manual()) {
            self.mode = FlightMode::Hold;
        }
        self.say(Severity::Info, format!("Disarmed: {why}"));
    }

    /// Touchdown: the controller stops, the motors idle until the landing disarm.
    pub(super) fn touchdown(&mut self, now: TimeUs) {
        self.power.touchdown(now);
        self.last_setpoint = None;
        self.guide = Guide::Ground;
        self.say(Severity::Info, "Landing detected");
    }

    fn check_timers(&mut self, now: TimeUs) {
        if self.power.armed() && self.power.motors() == Motors::Idle {
            let since = self.power.on_ground_since().unwrap_or(now);
            let on_ground = (now - since).as_secs_f64();
            let flew = self.power.flew();
            let (limit, why) = if flew {
                (self.settings.disarm_land, "landed")
            } else {
                (self.settings.disarm_preland, "no take-off after arming")
            };
            // a zero pre-take-off limit disables that timer (PX4), a negative landing one too
            let enabled = limit > 0.0 || (limit == 0.0 && flew);
            if enabled && on_ground >= limit {
                self.disarm(why);
            }
        }
        if self.mode == FlightMode::Offboard && self.offboard.lost(now, self.settings.offboard_loss)
        {
            self.alarms.raise_failsafe();
            let t = self.settings.offboard_loss;
            self.say(
                Severity::Warning,
                format!("Offboard setpoints lost for {t:.1} s: holding position"),
            );
            self.enter_hold(now, None);
        }
        self.stick_takeoff(now);
        self.check_sensors(now);
        self.check_links(now);
        self.check_fence(now);
        self.check_battery(now);
    }

    pub(super) fn telemetry(&self, now: TimeUs) -> Telemetry {
        let f = &self.frame;
        let hover2 = self.cfg.model.hover_speed().powi(2);
        let mean2 = f.rotor_speed.iter().map(|w| w * w).sum::<f64>() / ROTOR_COUNT as f64;
        let total = self.mission.len();
        let state = if total == 0 {
            1
        } else if self.mission.finished() {
            5
        } else if self.mode == FlightMode::Mission && self.power.armed() {
            3
        } else if self.mission.current() > 0 {
            4
        } else {
            2
        };
        Telemetry {
            time: now,
            system_id: self.system_id,
            armed: self.power.armed(),
            mode: self.mode,
            landed: self.landed_state(),
            failsafe: self.alarms.failsafe(),
            emergency: self.alarms.crashed(),
            position: f.position,
            velocity: f.velocity,
            attitude: f.attitude,
            gyro: f.gyro,
            accel: f.accel,
            rotor_speed: f.rotor_speed,
            home: self.origins.home(),
            local_origin: self.origins.local(),
            target: self.last_setpoint,
            orbit: match (self.mode, self.guide) {
                (FlightMode::Orbit, Guide::Orbit(o)) => Some(o.status()),
                _ => None,
            },
            mission: MissionProgress {
                current: self.mission.current(),
                total,
                state,
                in_mission_mode: self.mode == FlightMode::Mission,
            },
            battery: self.battery.status(&self.settings.battery),
            throttle: (mean2 / hover2 * 0.5).clamp(0.0, 1.0),
            health: self.sensors.health(),
        }
    }
}
