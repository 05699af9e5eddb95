//! What reaches a vehicle from outside and what it answers: plain data, no MAVLink types,
//! so the flight core can be driven by a scenario, a test or the link alike.

use super::failsafe::PeerKind;
use super::geo::Geodetic;
use super::manual::Sticks;
use super::mission::MissionItem;
use super::mode::FlightMode;
use super::params::ParamEntry;
use nalgebra::Vector3;

/// An altitude as a command gives it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Altitude {
    /// Above mean sea level, m (PX4's reading of NAV_TAKEOFF param7).
    Amsl(f64),
    /// Above home, m.
    AboveHome(f64),
}

/// An offboard setpoint in the vehicle's local frame (NED from its local origin), each part
/// optional as SET_POSITION_TARGET's type mask makes it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OffboardSetpoint {
    /// Position, m.
    pub position: Option<Vector3<f64>>,
    /// Velocity, m/s.
    pub velocity: Option<Vector3<f64>>,
    /// Acceleration feed-forward, m/s².
    pub acceleration: Option<Vector3<f64>>,
    /// Heading, rad.
    pub yaw: Option<f64>,
    /// Heading rate, rad/s.
    pub yaw_rate: Option<f64>,
    /// When the sample is for, on this vehicle's clock (SET_POSITION_TARGET's `time_boot_ms`
    /// from the formation leader, which maps its clock onto the vehicle's; the link drops
    /// every other sender's): a trajectory sample is evaluated at the vehicle's own step
    /// time from this instant, not from when its datagram happened to arrive. `None`: from
    /// its arrival, as PX4 takes every setpoint.
    pub sampled_at: Option<crate::hal::TimeUs>,
}

/// A target's position and velocity as FOLLOW_TARGET gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetPosition {
    /// Latitude and longitude (deg), altitude AMSL (m).
    pub at: Geodetic,
    /// Velocity north, east, down, m/s (None: not every component a number).
    pub velocity: Option<Vector3<f64>>,
}

/// Which parameters a read asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamQuery {
    /// The whole list.
    All,
    /// One by name.
    Name(String),
    /// One by index.
    Index(u16),
}

/// A command to a vehicle, applied at a step boundary.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleCommand {
    /// Arm (true) or disarm; `force` overrides the checks (MAVLink's 21196).
    Arm {
        /// Arm or disarm.
        arm: bool,
        /// Skip the checks.
        force: bool,
    },
    /// Switch flight mode.
    SetMode(FlightMode),
    /// Take off to `altitude` (None: MIS_TAKEOFF_ALT above home).
    Takeoff {
        /// Target altitude.
        altitude: Option<Altitude>,
    },
    /// Land where the vehicle is.
    Land,
    /// Return to launch.
    ReturnToLaunch,
    /// Hold where the vehicle is (NAV_LOITER_UNLIM).
    Hold,
    /// Fly to a point and hold there (DO_REPOSITION); NaN parts keep the current value.
    Reposition {
        /// Latitude and longitude (deg) and altitude AMSL (m); NaN keeps the current one.
        target: Geodetic,
        /// Ground speed, m/s (None: the cruise speed).
        speed: Option<f64>,
        /// Heading, rad (None: keep).
        yaw: Option<f64>,
    },
    /// Circle a centre (DO_ORBIT), switching to Orbit; `None` keeps what the orbit in
    /// progress uses (see `vehicle/orbit.rs` for the defaults on entry).
    Orbit {
        /// Radius, m: positive clockwise, negative anticlockwise seen from above.
        radius: Option<f64>,
        /// Tangential speed, m/s (negative reverses the direction).
        speed: Option<f64>,
        /// ORBIT_YAW_BEHAVIOUR number.
        yaw_behaviour: Option<f64>,
        /// Centre latitude and longitude, deg.
        center: Option<(f64, f64)>,
        /// The orbit's altitude.
        altitude: Option<Altitude>,
    },
    /// A FOLLOW_TARGET fix of the target Follow Target follows (ignored in other modes).
    FollowTargetFix(TargetPosition),
    /// Change the cruise speed of this flight, m/s.
    ChangeSpeed(f64),
    /// Move home: to the current position (None) or a geodetic point.
    SetHome(Option<Geodetic>),
    /// Reboot the autopilot (only on the ground, disarmed).
    Reboot,
    /// Start the mission, optionally from item `first`.
    MissionStart {
        /// First item to fly.
        first: Option<u16>,
    },
    /// MAV_CMD_INJECT_FAILURE: passed to the host if SYS_FAILURE_EN allows it.
    InjectFailure {
        /// FAILURE_UNIT.
        unit: u16,
        /// FAILURE_TYPE.
        kind: u16,
        /// Instance (0 = all, 1-based otherwise).
        instance: u16,
    },
    /// An offboard setpoint.
    Setpoint(OffboardSetpoint),
    /// The sticks of a MANUAL_CONTROL (joystick, gamepad, a ground station's virtual sticks).
    ManualControl(Sticks),
    /// An offboard attitude or body-rate setpoint with its thrust (SET_ATTITUDE_TARGET).
    AttitudeSetpoint(crate::control::AttitudeCommand),
    /// Read parameters.
    ReadParams(ParamQuery),
    /// Set a parameter from PARAM_SET's raw field, decoded by the parameter's own kind.
    SetParam {
        /// Name.
        name: String,
        /// MAV_PARAM_TYPE the sender used.
        mav_type: u8,
        /// PARAM_SET.param_value as sent.
        raw: f32,
    },
    /// Replace the mission.
    UploadMission(Vec<MissionItem>),
    /// Read the mission back.
    ReadMission,
    /// Remove the mission.
    ClearMission,
    /// Set the current mission item.
    SetMissionCurrent(u16),
    /// Replace the geofence (MAV_MISSION_TYPE_FENCE items).
    UploadFence(Vec<MissionItem>),
    /// Read the geofence back.
    ReadFence,
    /// Remove the geofence.
    ClearFence,
    /// Replace the rally points (MAV_MISSION_TYPE_RALLY items).
    UploadRally(Vec<MissionItem>),
    /// Read the rally points back.
    ReadRally,
    /// Remove the rally points.
    ClearRally,
    /// A peer's HEARTBEAT: keeps its link alive for the link-loss failsafes. The link sends
    /// at most a few a second per kind, so a heartbeat flood cannot crowd out commands.
    Heartbeat(PeerKind),
}

/// Severity of a status text (MAV_SEVERITY numbers).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// 0: the vehicle has crashed.
    Emergency,
    /// 2: a failsafe acted (geofence breach).
    Critical,
    /// 3: a request was refused or something failed.
    Error,
    /// 4.
    Warning,
    /// 6.
    Info,
}

impl Severity {
    /// MAV_SEVERITY.
    pub fn mav(self) -> u8 {
        match self {
            Severity::Emergency => 0,
            Severity::Critical => 2,
            Severity::Error => 3,
            Severity::Warning => 4,
            Severity::Info => 6,
        }
    }
}

/// The answer to one command.
#[derive(Debug, Clone, PartialEq)]
pub enum Response {
    /// Done or started.
    Accepted,
    /// Refused in this state; the reason goes out as STATUSTEXT.
    Denied(String),
    /// Refused for now (try again later).
    TemporarilyRejected(String),
    /// Not something this vehicle does.
    Unsupported(String),
    /// Tried and failed.
    Failed(String),
    /// Parameter values (a read, or the whole list) and the list's length.
    Params {
        /// The entries asked for.
        entries: Vec<ParamEntry>,
        /// PARAM_VALUE.param_count.
        count: usize,
    },
    /// A parameter read or set refused: the name and why (PARAM_ERROR).
    ParamError {
        /// Parameter name as asked.
        name: String,
        /// Whether the name is unknown (else the value was bad).
        missing: bool,
        /// Why.
        reason: String,
    },
    /// The stored mission.
    Mission(Vec<MissionItem>),
    /// A mission upload refused: MAV_MISSION_RESULT and why.
    MissionRejected {
        /// MAV_MISSION_RESULT number.
        result: u8,
        /// Why.
        reason: String,
    },
}

impl Response {
    /// The reason of a refusal, for STATUSTEXT.
    pub fn reason(&self) -> Option<&str> {
        match self {
            Response::Denied(r)
            | Response::TemporarilyRejected(r)
            | Response::Unsupported(r)
            | Response::Failed(r) => Some(r),
            Response::ParamError { reason, .. } | Response::MissionRejected { reason, .. } => {
                Some(reason)
            }
            _ => None,
        }
    }
}

/// A request the vehicle hands to its host, uninterpreted: the simulator applies it to the
/// physics; on a real vehicle there would be no such host and these would be refused.
#[derive(Debug, Clone, PartialEq)]
pub enum HostRequest {
    /// A host parameter (SIM_*) changed to `value`.
    Param {
        /// Name.
        name: String,
        /// New value.
        value: f64,
    },
    /// MAV_CMD_INJECT_FAILURE as received.
    InjectFailure {
        /// FAILURE_UNIT.
        unit: u16,
        /// FAILURE_TYPE.
        kind: u16,
        /// Instance (0 all).
        instance: u16,
    },
}

/// Something the vehicle tells every listener, not tied to a request.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleEvent {
    /// Mode, arming or landed state changed: send a HEARTBEAT now.
    StateChanged,
    /// A message for the operator.
    StatusText(Severity, String),
    /// A parameter changed (broadcast PARAM_VALUE): the entry and the list's length.
    ParamChanged(ParamEntry, usize),
    /// A mission item was reached.
    MissionItemReached(u16),
    /// Home moved (send HOME_POSITION now).
    HomeChanged,
    /// For the host only.
    Host(HostRequest),
}
