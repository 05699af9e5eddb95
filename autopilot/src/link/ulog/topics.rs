//! The PX4 topics a flight log holds, with PX4's message and field names and types
//! (`msg/*.msg` of PX4 v1.15), each field this vehicle has a value for, `timestamp` first.
//! Fields PX4 has and this vehicle does not (EKF reset counters, GPS accuracy, ...) are
//! left out: a ULog reader finds every field by its name in the file's own format.
//!
//! Intervals follow PX4 SITL's default logger profile (`logged_topics.cpp`): the estimator
//! outputs at every update there, here at 100 Hz; setpoints and motor outputs at 10 Hz;
//! battery and global position at 5 Hz; vehicle_status at 2 Hz and at every change.

use super::encoder::Record;
use crate::hal::ROTOR_COUNT;
use crate::vehicle::{BatteryWarning, FlightMode, TangentPlane, Telemetry};
use nalgebra::Vector3;

/// Standard gravity, m/s²: a specific force plus gravity is the acceleration.
const GRAVITY: f64 = 9.80665;

/// One topic of the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    /// vehicle_attitude: the attitude quaternion, body FRD to NED.
    Attitude,
    /// vehicle_angular_velocity: the body rates.
    AngularVelocity,
    /// vehicle_local_position: position, velocity and acceleration from the local origin.
    LocalPosition,
    /// vehicle_local_position_setpoint: what the position controller is told to follow.
    LocalPositionSetpoint,
    /// vehicle_global_position: latitude, longitude, altitude.
    GlobalPosition,
    /// vehicle_status: arming state and navigation state, as PX4 numbers them.
    Status,
    /// actuator_outputs: the rotor speed commands, rad/s, as PX4 SITL's simulator outputs.
    ActuatorOutputs,
    /// battery_status: the flight pack as the vehicle estimates it.
    Battery,
}

/// Every topic, in the order of their message ids.
pub const TOPICS: [Topic; 8] = [
    Topic::Attitude,
    Topic::AngularVelocity,
    Topic::LocalPosition,
    Topic::LocalPositionSetpoint,
    Topic::GlobalPosition,
    Topic::Status,
    Topic::ActuatorOutputs,
    Topic::Battery,
];

/// What vehicle_status carries besides the telemetry of the moment: when things began.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StatusTimes {
    /// When the vehicle armed, µs (0 while disarmed, as PX4).
    pub armed_us: u64,
    /// When it took off, µs (0 on the ground).
    pub takeoff_us: u64,
    /// When the current navigation state began, µs.
    pub nav_state_us: u64,
}

/// PX4's vehicle_status.arming_state: ARMING_STATE_DISARMED 1, ARMING_STATE_ARMED 2.
pub fn arming_state(armed: bool) -> u8 {
    if armed { 2 } else { 1 }
}

/// PX4's vehicle_status.nav_state (NAVIGATION_STATE_*) of a flight mode.
pub fn nav_state(mode: FlightMode) -> u8 {
    match mode {
        FlightMode::Manual => 0,
        FlightMode::Altitude => 1,
        FlightMode::Position => 2,
        FlightMode::Mission => 3,
        FlightMode::Hold => 4,
        FlightMode::Rtl => 5,
        FlightMode::Offboard => 14,
        FlightMode::Takeoff => 17,
        FlightMode::Land => 18,
        FlightMode::FollowTarget => 19,
        FlightMode::Orbit => 21,
        FlightMode::Acro => 10,
        FlightMode::Stabilized => 15,
    }
}

/// PX4's battery_status.warning (BATTERY_WARNING_*).
fn battery_warning(w: BatteryWarning) -> u8 {
    match w {
        BatteryWarning::None => 0,
        BatteryWarning::Low => 1,
        BatteryWarning::Critical => 2,
        BatteryWarning::Emergency => 3,
    }
}

impl Topic {
    /// PX4's message name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Attitude => "vehicle_attitude",
            Topic::AngularVelocity => "vehicle_angular_velocity",
            Topic::LocalPosition => "vehicle_local_position",
            Topic::LocalPositionSetpoint => "vehicle_local_position_setpoint",
            Topic::GlobalPosition => "vehicle_global_position",
            Topic::Status => "vehicle_status",
            Topic::ActuatorOutputs => "actuator_outputs",
            Topic::Battery => "battery_status",
        }
    }

    /// The message id of its subscription in every log.
    pub fn msg_id(self) -> u16 {
        TOPICS.iter().position(|t| *t == self).unwrap_or(0) as u16
    }

    /// Least time between two of its records, µs.
    pub fn interval_us(self) -> u64 {
        match self {
            Topic::Attitude | Topic::AngularVelocity | Topic::LocalPosition => 10_000,
            Topic::LocalPositionSetpoint | Topic::ActuatorOutputs => 100_000,
            Topic::GlobalPosition | Topic::Battery => 200_000,
            Topic::Status => 500_000,
        }
    }

    /// Its fields as ULog's format lists them: (type, name), `timestamp` first.
    pub fn fields(self) -> Vec<(&'static str, &'static str)> {
        const T: &[(&str, &str)] = &[("uint64_t", "timestamp")];
        const TS: &[(&str, &str)] = &[("uint64_t", "timestamp_sample")];
        // position and velocity, NED from the local origin (the setpoint's as the estimate's)
        const XYZ_V: &[(&str, &str)] = &[
            ("float", "x"),
            ("float", "y"),
            ("float", "z"),
            ("float", "vx"),
            ("float", "vy"),
            ("float", "vz"),
        ];
        let parts: &[&[(&str, &str)]] = match self {
            Topic::Attitude => &[T, TS, &[("float[4]", "q")]],
            Topic::AngularVelocity => &[T, TS, &[("float[3]", "xyz")]],
            Topic::LocalPosition => &[
                T,
                TS,
                &[
                    ("bool", "xy_valid"),
                    ("bool", "z_valid"),
                    ("bool", "v_xy_valid"),
                    ("bool", "v_z_valid"),
                ],
                XYZ_V,
                &[
                    ("float", "ax"),
                    ("float", "ay"),
                    ("float", "az"),
                    ("float", "heading"),
                    ("bool", "xy_global"),
                    ("bool", "z_global"),
                    ("double", "ref_lat"),
                    ("double", "ref_lon"),
                    ("float", "ref_alt"),
                ],
            ],
            Topic::LocalPositionSetpoint => {
                &[T, XYZ_V, &[("float[3]", "acceleration"), ("float", "yaw")]]
            }
            Topic::GlobalPosition => &[
                T,
                TS,
                &[("double", "lat"), ("double", "lon"), ("float", "alt")],
            ],
            Topic::Status => &[
                T,
                &[
                    ("uint64_t", "armed_time"),
                    ("uint64_t", "takeoff_time"),
                    ("uint8_t", "arming_state"),
                    ("uint64_t", "nav_state_timestamp"),
                    ("uint8_t", "nav_state_user_intention"),
                    ("uint8_t", "nav_state"),
                    ("uint8_t", "vehicle_type"),
                    ("bool", "failsafe"),
                    ("uint8_t", "system_type"),
                    ("uint8_t", "system_id"),
                    ("uint8_t", "component_id"),
                ],
            ],
            Topic::ActuatorOutputs => &[T, &[("uint32_t", "noutputs"), ("float[16]", "output")]],
            Topic::Battery => &[
                T,
                &[
                    ("bool", "connected"),
                    ("float", "voltage_v"),
                    ("float", "current_a"),
                    ("float", "discharged_mah"),
                    ("float", "remaining"),
                    ("float", "time_remaining_s"),
                    ("uint8_t", "warning"),
                ],
            ],
        };
        parts.concat()
    }

    /// Whether the telemetry has something to say on this topic (a setpoint only while
    /// the position controller has one, a battery only once it is read).
    pub fn has_data(self, t: &Telemetry) -> bool {
        match self {
            Topic::LocalPositionSetpoint => t.target.is_some(),
            Topic::Battery => t.battery.is_some(),
            _ => true,
        }
    }

    /// Appends one data message of this topic for telemetry `t`, stamped with its time.
    pub fn write(
        self,
        out: &mut Vec<u8>,
        t: &Telemetry,
        plane: &TangentPlane,
        times: &StatusTimes,
    ) {
        let now = t.time.0;
        let mut r = Record::new(out, self.msg_id(), now);
        match self {
            Topic::Attitude => {
                let q = t.attitude.quaternion();
                r.u64(now).f32s(&[q.w, q.i, q.j, q.k]);
            }
            Topic::AngularVelocity => {
                r.u64(now).f32s(t.gyro.as_slice());
            }
            Topic::LocalPosition => {
                let p = t.position - t.local_origin;
                let v = t.velocity;
                let a = t.attitude * t.accel + Vector3::new(0.0, 0.0, GRAVITY);
                let (_, _, yaw) = t.attitude.euler_angles();
                let origin = plane.to_geodetic(&t.local_origin);
                r.u64(now).bool(true).bool(true).bool(true).bool(true);
                r.f32s(p.as_slice()).f32s(v.as_slice()).f32s(a.as_slice());
                r.f32(yaw).bool(true).bool(true);
                r.f64(origin.lat_deg).f64(origin.lon_deg).f32(origin.alt_m);
            }
            Topic::LocalPositionSetpoint => {
                if let Some(sp) = t.target {
                    r.f32s((sp.position - t.local_origin).as_slice());
                    r.f32s(sp.velocity.as_slice())
                        .f32s(sp.acceleration.as_slice());
                    r.f32(sp.yaw);
                }
            }
            Topic::GlobalPosition => {
                let g = plane.to_geodetic(&t.position);
                r.u64(now).f64(g.lat_deg).f64(g.lon_deg).f32(g.alt_m);
            }
            Topic::Status => {
                let nav = nav_state(t.mode);
                r.u64(times.armed_us).u64(times.takeoff_us);
                r.u8(arming_state(t.armed)).u64(times.nav_state_us);
                // rotary wing; MAV_TYPE_QUADROTOR; the autopilot's component
                r.u8(nav).u8(nav).u8(1).bool(t.failsafe).u8(2);
                r.u8(t.system_id).u8(1);
            }
            Topic::ActuatorOutputs => {
                let mut out = [0.0; 16];
                out[..ROTOR_COUNT].copy_from_slice(&t.rotor_speed);
                r.u32(ROTOR_COUNT as u32).f32s(&out);
            }
            Topic::Battery => {
                if let Some(b) = t.battery {
                    r.bool(true)
                        .f32(b.voltage)
                        .f32(b.current)
                        .f32(b.consumed_mah);
                    r.f32(b.remaining)
                        .f32(b.time_remaining_s.unwrap_or(f64::NAN));
                    r.u8(battery_warning(b.warning));
                }
            }
        }
        r.finish();
    }
}

/// Bytes of one field type as ULog sizes it (0 for a type not used here).
pub fn type_size(ty: &str) -> usize {
    let (base, n) = match ty.split_once('[') {
        Some((b, rest)) => (b, rest.trim_end_matches(']').parse().unwrap_or(0)),
        None => (ty, 1),
    };
    let one = match base {
        "uint64_t" | "int64_t" | "double" => 8,
        "uint32_t" | "int32_t" | "float" => 4,
        "uint16_t" | "int16_t" => 2,
        "uint8_t" | "int8_t" | "bool" | "char" => 1,
        _ => 0,
    };
    one * n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every topic's data message is as long as its format says, so a reader parses it.
    #[test]
    fn every_record_matches_its_format() {
        let mut t = crate::link::ulog::sample_telemetry(true);
        t.target = Some(crate::control::Setpoint::hold(
            Vector3::new(1.0, 2.0, -3.0),
            0.5,
        ));
        t.battery = Some(crate::vehicle::BatteryStatus {
            voltage: 16.2,
            current: 12.0,
            consumed_mah: 40.0,
            remaining: 0.9,
            warning: BatteryWarning::None,
            time_remaining_s: None,
        });
        let plane = TangentPlane::default();
        for topic in TOPICS {
            let mut out = Vec::new();
            topic.write(&mut out, &t, &plane, &StatusTimes::default());
            let expected: usize = topic.fields().iter().map(|(ty, _)| type_size(ty)).sum();
            assert_eq!(out.len(), 3 + 2 + expected, "{}", topic.name());
            assert_eq!(topic.fields()[0], ("uint64_t", "timestamp"));
        }
    }

    #[test]
    fn modes_are_numbered_as_px4s_nav_states() {
        assert_eq!(nav_state(FlightMode::Hold), 4);
        assert_eq!(nav_state(FlightMode::Takeoff), 17);
        assert_eq!(nav_state(FlightMode::Land), 18);
        assert_eq!(nav_state(FlightMode::Offboard), 14);
        assert_eq!(arming_state(true), 2);
        assert_eq!(arming_state(false), 1);
    }
}
