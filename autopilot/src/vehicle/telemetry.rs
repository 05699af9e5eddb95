//! What a vehicle shows of itself after each tick: a plain, copyable snapshot that the link
//! turns into MAVLink telemetry at whatever rates its peers ask for.

use super::battery::BatteryStatus;
use super::mode::{FlightMode, LandedState};
use super::orbit::OrbitStatus;
use super::sensor_watch::SensorHealth;
use crate::control::Setpoint;
use crate::hal::{ROTOR_COUNT, TimeUs};
use nalgebra::{UnitQuaternion, Vector3};

/// Mission progress for MISSION_CURRENT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MissionProgress {
    /// Current item.
    pub current: u16,
    /// Number of items.
    pub total: u16,
    /// MISSION_STATE: 1 no mission, 2 not started, 3 active, 4 paused, 5 complete.
    pub state: u8,
    /// Whether the vehicle is in mission mode (MISSION_CURRENT.mission_mode 1) or not (2).
    pub in_mission_mode: bool,
}

/// The vehicle's state after one tick. Positions are world NED (m from the geodetic origin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// Time since boot.
    pub time: TimeUs,
    /// MAVLink system id (MAV_SYS_ID).
    pub system_id: u8,
    /// Armed.
    pub armed: bool,
    /// Flight mode.
    pub mode: FlightMode,
    /// Landed state.
    pub landed: LandedState,
    /// In a failsafe (offboard loss, …): HEARTBEAT system_status CRITICAL.
    pub failsafe: bool,
    /// Crashed since last armed (ground impact, collision): HEARTBEAT MAV_STATE_EMERGENCY.
    pub emergency: bool,
    /// Estimated position, world NED, m.
    pub position: Vector3<f64>,
    /// Estimated ground velocity, world NED, m/s.
    pub velocity: Vector3<f64>,
    /// Attitude, body FRD to world NED.
    pub attitude: UnitQuaternion<f64>,
    /// Body rates, rad/s.
    pub gyro: Vector3<f64>,
    /// Specific force, body FRD, m/s².
    pub accel: Vector3<f64>,
    /// Rotor speeds, rad/s.
    pub rotor_speed: [f64; ROTOR_COUNT],
    /// Home (RTL target, HOME_POSITION), world NED.
    pub home: Vector3<f64>,
    /// Origin of LOCAL_POSITION_NED and local setpoints: where the vehicle was spawned.
    pub local_origin: Vector3<f64>,
    /// The trajectory setpoint the controller is told to follow, world NED (None when not
    /// flying): streamed as POSITION_TARGET_LOCAL_NED with its velocity and acceleration,
    /// as PX4 streams its trajectory setpoint, so a formation leader can feed a leader
    /// vehicle's acceleration forward to the followers.
    pub target: Option<Setpoint>,
    /// The orbit being flown, in Orbit mode (ORBIT_EXECUTION_STATUS).
    pub orbit: Option<OrbitStatus>,
    /// Mission progress.
    pub mission: MissionProgress,
    /// The flight pack as the vehicle estimates it (None: no power module reading yet).
    pub battery: Option<BatteryStatus>,
    /// Throttle as the hover share of the collective (VFR_HUD), 0 to 1.
    pub throttle: f64,
    /// Which sensors deliver (SYS_STATUS health bits).
    pub health: SensorHealth,
}
