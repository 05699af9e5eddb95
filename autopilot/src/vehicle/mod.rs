//! The vehicle layer: flight modes, arming, failsafes, parameters and missions around the
//! flight controller (the vehicle layer of `docs/architecture.md`).
//!
//! Pure, like the controller: no clock, no socket. [`Vehicle::command`] applies a plain
//! [`VehicleCommand`] at a step boundary, [`Vehicle::tick`] turns a sensor frame into a motor
//! command and a [`Telemetry`] snapshot, and [`Vehicle::drain_events`] hands out what the
//! vehicle announces (heartbeat-now, status texts, parameter changes, and the opaque
//! [`HostRequest`]s a simulator applies to its physics). The MAVLink link translates to and
//! from these types; a scenario or a test can drive them directly.
//!
//! Its personality is PX4's: Hold (AUTO.LOITER) on the ground, take-off to
//! MIS_TAKEOFF_ALT, auto-disarm after landing and after an unused arming, offboard accepted
//! after the first valid setpoint and left after COM_OF_LOSS_T without one; the link-loss
//! failsafes, the geofence and crash reports are PX4's too (docs/safety.md).

mod alarms;
mod battery;
mod command;
mod dispatch;
pub use dispatch::{MAX_CLIMB, MAX_SPEED};
mod failsafe;
mod follow_target;
mod geo;
mod geofence;
mod guidance;
mod impact;
mod leg;
mod manual;
mod mission;
mod mode;
mod offboard;
mod orbit;
mod origins;
mod param_docs;
mod params;
mod position_loss;
mod power;
mod rally;
mod sensor_watch;
mod settings;
mod state;
mod stick_attitude;
mod telemetry;
mod tuning_params;

pub use battery::{
    BatteryMonitor, BatterySettings, BatteryStatus, BatteryWarning, LowBatteryAction,
};
pub use command::{
    Altitude, HostRequest, OffboardSetpoint, ParamQuery, Response, Severity, TargetPosition,
    VehicleCommand, VehicleEvent,
};
pub use failsafe::{LinkLossAction, PeerKind};
pub use follow_target::FollowStatus;
pub use geo::{Geodetic, TangentPlane};
pub use geofence::{
    FENCE_CIRCLE_EXCLUSION, FENCE_CIRCLE_INCLUSION, FENCE_POLYGON_EXCLUSION,
    FENCE_POLYGON_INCLUSION, FENCE_RETURN_POINT, FenceAction, GeoFence, MAX_FENCE_ITEMS,
    PolygonFault, Shape, Zone,
};
pub use impact::Impact;
pub use leg::{Leg, LegLimits};
pub use manual::{Sticks, deadzone, expo, expo_deadzone, superexpo};
pub use mission::{ItemFrame, MAX_MISSION_ITEMS, Mission, MissionError, MissionItem};
pub use mode::{FlightMode, LandedState};
pub use offboard::OffboardState;
pub use orbit::{OrbitSettings, OrbitStatus, OrbitYaw};
pub use param_docs::{ParamDoc, param_doc};
pub use params::{
    MAV_PARAM_TYPE_INT32, MAV_PARAM_TYPE_REAL32, ParamDef, ParamEntry, ParamError, ParamKind,
    ParamOwner, Params,
};
pub use rally::{Destination, MAX_RALLY_POINTS, NAV_RALLY_POINT, RallyPoints};
pub use sensor_watch::{Sensor, SensorHealth};
pub use settings::{Settings, own_params};
pub use state::{Vehicle, VehicleConfig};
pub use telemetry::{MissionProgress, Telemetry};
pub use tuning_params::tuning_param_names;
