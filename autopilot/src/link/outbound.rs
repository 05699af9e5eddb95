//! Telemetry and replies as MAVLink messages: pure builders from the vehicle's plain types.
//!
//! Every flag field is spelled out (`from_bits_truncate` or `empty()`): the generated
//! `Default` of a bitflags type is its first flag, so a defaulted HEARTBEAT would advertise an
//! armed vehicle (notes, rust-crates §1.6).

use super::rates::ids;
use crate::vehicle::{
    BatteryWarning, FlightMode, LandedState, ParamEntry, Severity, TangentPlane, Telemetry,
};
use mav::MavMessage;
use mavlink::dialects::common as mav;

/// POSITION_TARGET_LOCAL_NED's type mask: only the yaw rate (bit 11) is not given.
const TARGET_MASK: u16 = 1 << 11;

/// A vector's components as MAVLink's `float` fields.
pub fn f32s(v: nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// MAVLink component id of the autopilot.
pub const AUTOPILOT_COMPONENT: u8 = 1;

/// HEARTBEAT: PX4 autopilot, quadrotor, PX4 custom mode, armed bit from the vehicle.
pub fn heartbeat(t: &Telemetry) -> MavMessage {
    let mut base = mav::MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    if t.armed {
        base |= mav::MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    base |= mav::MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
    if t.mode.is_guided() {
        base |= mav::MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED;
    }
    if t.mode.is_auto() {
        base |= mav::MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED;
    }
    if t.mode.takes_manual_input() {
        base |= mav::MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED;
    }
    let status = match (t.emergency, t.armed, t.failsafe) {
        (true, ..) => mav::MavState::MAV_STATE_EMERGENCY,
        (false, false, _) => mav::MavState::MAV_STATE_STANDBY,
        (false, true, false) => mav::MavState::MAV_STATE_ACTIVE,
        (false, true, true) => mav::MavState::MAV_STATE_CRITICAL,
    };
    MavMessage::HEARTBEAT(mav::HEARTBEAT_DATA {
        custom_mode: t.mode.custom_mode(),
        mavtype: mav::MavType::MAV_TYPE_QUADROTOR,
        autopilot: mav::MavAutopilot::MAV_AUTOPILOT_PX4,
        base_mode: base,
        system_status: status,
        mavlink_version: 3,
    })
}

fn boot_ms(t: &Telemetry) -> u32 {
    t.time.as_millis() as u32
}

fn deg7(x: f64) -> i32 {
    (x * 1e7).round() as i32
}

fn heading_rad(t: &Telemetry) -> f64 {
    let (_, _, yaw) = t.attitude.euler_angles();
    yaw.rem_euclid(std::f64::consts::TAU)
}

/// The vehicle's sensors as SYS_STATUS bits: all present, enabled and healthy, with the
/// pre-arm check passed (MAVSDK's `is_armable`).
/// MAV_SYS_STATUS_SENSOR_BATTERY when the vehicle reads its pack; `health`: unless the
/// charge is critical (PX4 clears the bit from the critical level down).
fn battery_sensor(t: &Telemetry, health: bool) -> mav::MavSysStatusSensor {
    let bit = mav::MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY;
    match t.battery {
        Some(b) if !health || b.warning < BatteryWarning::Critical => bit,
        _ => mav::MavSysStatusSensor::empty(),
    }
}

fn millivolts(v: f64) -> u16 {
    (v * 1000.0).round().clamp(0.0, 65_534.0) as u16
}

fn centiamps(a: f64) -> i16 {
    (a * 100.0).round().clamp(-1.0, 32_767.0) as i16
}

fn percent(fraction: f64) -> i8 {
    (fraction * 100.0).round().clamp(0.0, 100.0) as i8
}

fn charge_state(w: BatteryWarning) -> mav::MavBatteryChargeState {
    use mav::MavBatteryChargeState as C;
    match w {
        BatteryWarning::None => C::MAV_BATTERY_CHARGE_STATE_OK,
        BatteryWarning::Low => C::MAV_BATTERY_CHARGE_STATE_LOW,
        BatteryWarning::Critical => C::MAV_BATTERY_CHARGE_STATE_CRITICAL,
        BatteryWarning::Emergency => C::MAV_BATTERY_CHARGE_STATE_EMERGENCY,
    }
}

fn sensors() -> mav::MavSysStatusSensor {
    mav::MavSysStatusSensor::from_bits_truncate(
        1 | 2 | 4 | 8 | 32 | 1024 | 2048 | 4096 | 8192 | 16384 | 32768 | 0x1000_0000,
    )
}

/// The sensors present but not delivering: their SYS_STATUS health bits are cleared (GPS's
/// is what MAVSDK's `is_global_position_ok` and `is_local_position_ok` read).
fn unhealthy(t: &Telemetry) -> mav::MavSysStatusSensor {
    use mav::MavSysStatusSensor as S;
    let h = t.health;
    [
        (h.gyro, S::MAV_SYS_STATUS_SENSOR_3D_GYRO),
        (h.accel, S::MAV_SYS_STATUS_SENSOR_3D_ACCEL),
        (h.mag, S::MAV_SYS_STATUS_SENSOR_3D_MAG),
        (h.baro, S::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE),
        (h.gnss, S::MAV_SYS_STATUS_SENSOR_GPS),
    ]
    .into_iter()
    .filter(|(ok, _)| !ok)
    .fold(S::empty(), |acc, (_, bit)| acc | bit)
}

/// One streamed message for telemetry `t` (None for ids this vehicle does not stream, or
/// nothing to say yet). `unix_us` is the wall clock for SYSTEM_TIME.
pub fn stream(id: u32, t: &Telemetry, plane: &TangentPlane, unix_us: u64) -> Option<MavMessage> {
    let g = plane.to_geodetic(&t.position);
    let local = t.position - t.local_origin;
    let v = t.velocity;
    let (roll, pitch, yaw) = t.attitude.euler_angles();
    let rel_alt = t.home.z - t.position.z;
    Some(match id {
        ids::HEARTBEAT => heartbeat(t),
        ids::SYS_STATUS => MavMessage::SYS_STATUS(mav::SYS_STATUS_DATA {
            onboard_control_sensors_present: sensors() | battery_sensor(t, false),
            onboard_control_sensors_enabled: sensors() | battery_sensor(t, false),
            onboard_control_sensors_health: (sensors() - unhealthy(t)) | battery_sensor(t, true),
            load: 200,
            voltage_battery: t.battery.map_or(u16::MAX, |b| millivolts(b.voltage)),
            current_battery: t.battery.map_or(-1, |b| centiamps(b.current)),
            drop_rate_comm: 0,
            errors_comm: 0,
            errors_count1: 0,
            errors_count2: 0,
            errors_count3: 0,
            errors_count4: 0,
            battery_remaining: t.battery.map_or(-1, |b| percent(b.remaining)),
            onboard_control_sensors_present_extended: mav::MavSysStatusSensorExtended::empty(),
            onboard_control_sensors_enabled_extended: mav::MavSysStatusSensorExtended::empty(),
            onboard_control_sensors_health_extended: mav::MavSysStatusSensorExtended::empty(),
        }),
        ids::SYSTEM_TIME => MavMessage::SYSTEM_TIME(mav::SYSTEM_TIME_DATA {
            time_unix_usec: unix_us,
            time_boot_ms: boot_ms(t),
        }),
        ids::GPS_RAW_INT => MavMessage::GPS_RAW_INT(mav::GPS_RAW_INT_DATA {
            time_usec: t.time.0,
            lat: deg7(g.lat_deg),
            lon: deg7(g.lon_deg),
            alt: (g.alt_m * 1000.0).round() as i32,
            eph: 80,
            epv: 120,
            vel: (v.xy().norm() * 100.0).round().min(65_534.0) as u16,
            cog: (v.y.atan2(v.x).to_degrees().rem_euclid(360.0) * 100.0)
                .round()
                .min(35_999.0) as u16,
            fix_type: mav::GpsFixType::GPS_FIX_TYPE_3D_FIX,
            satellites_visible: 12,
            alt_ellipsoid: (g.alt_m * 1000.0).round() as i32,
            h_acc: 500,
            v_acc: 800,
            vel_acc: 200,
            hdg_acc: 0,
            yaw: 0,
        }),
        ids::ATTITUDE => MavMessage::ATTITUDE(mav::ATTITUDE_DATA {
            time_boot_ms: boot_ms(t),
            roll: roll as f32,
            pitch: pitch as f32,
            yaw: yaw as f32,
            rollspeed: t.gyro.x as f32,
            pitchspeed: t.gyro.y as f32,
            yawspeed: t.gyro.z as f32,
        }),
        ids::ATTITUDE_QUATERNION => {
            let q = t.attitude.quaternion();
            MavMessage::ATTITUDE_QUATERNION(mav::ATTITUDE_QUATERNION_DATA {
                time_boot_ms: boot_ms(t),
                q1: q.w as f32,
                q2: q.i as f32,
                q3: q.j as f32,
                q4: q.k as f32,
                rollspeed: t.gyro.x as f32,
                pitchspeed: t.gyro.y as f32,
                yawspeed: t.gyro.z as f32,
                repr_offset_q: [0.0; 4],
            })
        }
        // PX4 streams it only while the horizontal position is valid (MAVSDK's
        // is_local_position_ok follows its arrival)
        ids::LOCAL_POSITION_NED if !t.health.gnss => return None,
        ids::LOCAL_POSITION_NED => MavMessage::LOCAL_POSITION_NED(mav::LOCAL_POSITION_NED_DATA {
            time_boot_ms: boot_ms(t),
            x: local.x as f32,
            y: local.y as f32,
            z: local.z as f32,
            vx: v.x as f32,
            vy: v.y as f32,
            vz: v.z as f32,
        }),
        ids::GLOBAL_POSITION_INT => {
            MavMessage::GLOBAL_POSITION_INT(mav::GLOBAL_POSITION_INT_DATA {
                time_boot_ms: boot_ms(t),
                lat: deg7(g.lat_deg),
                lon: deg7(g.lon_deg),
                alt: (g.alt_m * 1000.0).round() as i32,
                relative_alt: (rel_alt * 1000.0).round() as i32,
                vx: (v.x * 100.0).round().clamp(-32_767.0, 32_767.0) as i16,
                vy: (v.y * 100.0).round().clamp(-32_767.0, 32_767.0) as i16,
                vz: (v.z * 100.0).round().clamp(-32_767.0, 32_767.0) as i16,
                hdg: (heading_rad(t).to_degrees() * 100.0).round().min(35_999.0) as u16,
            })
        }
        ids::MISSION_CURRENT => MavMessage::MISSION_CURRENT(mav::MISSION_CURRENT_DATA {
            seq: t.mission.current,
            total: t.mission.total,
            mission_state: match t.mission.state {
                1 => mav::MissionState::MISSION_STATE_NO_MISSION,
                2 => mav::MissionState::MISSION_STATE_NOT_STARTED,
                3 => mav::MissionState::MISSION_STATE_ACTIVE,
                4 => mav::MissionState::MISSION_STATE_PAUSED,
                5 => mav::MissionState::MISSION_STATE_COMPLETE,
                _ => mav::MissionState::MISSION_STATE_UNKNOWN,
            },
            mission_mode: if t.mission.in_mission_mode { 1 } else { 2 },
            mission_id: 0,
            fence_id: 0,
            rally_points_id: 0,
        }),
        ids::VFR_HUD => MavMessage::VFR_HUD(mav::VFR_HUD_DATA {
            airspeed: v.xy().norm() as f32,
            groundspeed: v.xy().norm() as f32,
            alt: g.alt_m as f32,
            climb: -v.z as f32,
            heading: heading_rad(t).to_degrees().round() as i16 % 360,
            throttle: (t.throttle * 100.0).round() as u16,
        }),
        ids::POSITION_TARGET_LOCAL_NED => {
            let sp = t.target?;
            let [x, y, z] = f32s(sp.position - t.local_origin);
            let [vx, vy, vz] = f32s(sp.velocity);
            let [afx, afy, afz] = f32s(sp.acceleration);
            MavMessage::POSITION_TARGET_LOCAL_NED(mav::POSITION_TARGET_LOCAL_NED_DATA {
                time_boot_ms: boot_ms(t),
                x,
                y,
                z,
                vx,
                vy,
                vz,
                afx,
                afy,
                afz,
                yaw: sp.yaw as f32,
                yaw_rate: 0.0,
                // position, velocity, acceleration and yaw used; yaw rate ignored (bit 11)
                type_mask: mav::PositionTargetTypemask::from_bits_truncate(TARGET_MASK),
                coordinate_frame: mav::MavFrame::MAV_FRAME_LOCAL_NED,
            })
        }
        ids::HIGHRES_IMU => MavMessage::HIGHRES_IMU(mav::HIGHRES_IMU_DATA {
            time_usec: t.time.0,
            xacc: t.accel.x as f32,
            yacc: t.accel.y as f32,
            zacc: t.accel.z as f32,
            xgyro: t.gyro.x as f32,
            ygyro: t.gyro.y as f32,
            zgyro: t.gyro.z as f32,
            xmag: 0.21,
            ymag: 0.0,
            zmag: 0.42,
            abs_pressure: (1013.25 * (1.0 - 2.25577e-5 * g.alt_m).powf(5.25588)) as f32,
            diff_pressure: 0.0,
            pressure_alt: g.alt_m as f32,
            temperature: 20.0,
            fields_updated: mav::HighresImuUpdatedFlags::from_bits_truncate(0x1FFF),
            id: 0,
        }),
        ids::ALTITUDE => MavMessage::ALTITUDE(mav::ALTITUDE_DATA {
            time_usec: t.time.0,
            altitude_monotonic: g.alt_m as f32,
            altitude_amsl: g.alt_m as f32,
            altitude_local: -local.z as f32,
            altitude_relative: rel_alt as f32,
            altitude_terrain: f32::NAN,
            bottom_clearance: (-t.position.z) as f32,
        }),
        ids::BATTERY_STATUS => {
            let b = t.battery?;
            // as PX4, which measures no single cell: the pack's voltage in the first entry
            let mut voltages = [u16::MAX; 10];
            voltages[0] = millivolts(b.voltage);
            MavMessage::BATTERY_STATUS(mav::BATTERY_STATUS_DATA {
                current_consumed: b.consumed_mah.round() as i32,
                energy_consumed: -1,
                temperature: i16::MAX,
                voltages,
                current_battery: centiamps(b.current),
                id: 0,
                battery_function: mav::MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL,
                mavtype: mav::MavBatteryType::MAV_BATTERY_TYPE_LIPO,
                battery_remaining: percent(b.remaining),
                time_remaining: b.time_remaining_s.map_or(0, |s| s.min(1e9) as i32),
                charge_state: charge_state(b.warning),
                voltages_ext: [0; 4],
                mode: mav::MavBatteryMode::MAV_BATTERY_MODE_UNKNOWN,
                fault_bitmask: mav::MavBatteryFault::empty(),
            })
        }
        ids::HOME_POSITION => home_position(t, plane),
        ids::EXTENDED_SYS_STATE => MavMessage::EXTENDED_SYS_STATE(mav::EXTENDED_SYS_STATE_DATA {
            vtol_state: mav::MavVtolState::MAV_VTOL_STATE_UNDEFINED,
            landed_state: match t.landed {
                LandedState::OnGround => mav::MavLandedState::MAV_LANDED_STATE_ON_GROUND,
                LandedState::InAir => mav::MavLandedState::MAV_LANDED_STATE_IN_AIR,
                LandedState::Takeoff => mav::MavLandedState::MAV_LANDED_STATE_TAKEOFF,
                LandedState::Landing => mav::MavLandedState::MAV_LANDED_STATE_LANDING,
            },
        }),
        ids::ORBIT_EXECUTION_STATUS => {
            let o = t.orbit?;
            let c = plane.to_geodetic(&o.center);
            MavMessage::ORBIT_EXECUTION_STATUS(mav::ORBIT_EXECUTION_STATUS_DATA {
                time_usec: t.time.0,
                radius: o.radius as f32,
                frame: mav::MavFrame::MAV_FRAME_GLOBAL,
                x: deg7(c.lat_deg),
                y: deg7(c.lon_deg),
                z: c.alt_m as f32,
            })
        }
        _ => return None,
    })
}

/// HOME_POSITION of `t`: geodetic home, and home in the vehicle's local frame.
pub fn home_position(t: &Telemetry, plane: &TangentPlane) -> MavMessage {
    let h = plane.to_geodetic(&t.home);
    let local = t.home - t.local_origin;
    MavMessage::HOME_POSITION(mav::HOME_POSITION_DATA {
        latitude: deg7(h.lat_deg),
        longitude: deg7(h.lon_deg),
        altitude: (h.alt_m * 1000.0).round() as i32,
        x: local.x as f32,
        y: local.y as f32,
        z: local.z as f32,
        q: [1.0, 0.0, 0.0, 0.0],
        approach_x: 0.0,
        approach_y: 0.0,
        approach_z: 0.0,
        time_usec: t.time.0,
    })
}

/// AUTOPILOT_VERSION naming this project, with a uid unique to vehicle `index`.
pub fn autopilot_version(index: usize) -> MavMessage {
    let major: u32 = env!("CARGO_PKG_VERSION_MAJOR").parse().unwrap_or(0);
    let minor: u32 = env!("CARGO_PKG_VERSION_MINOR").parse().unwrap_or(0);
    let patch: u32 = env!("CARGO_PKG_VERSION_PATCH").parse().unwrap_or(0);
    let mut uid2 = [0u8; 18];
    let tag = format!("x4-formation-{index}");
    for (d, s) in uid2.iter_mut().zip(tag.bytes()) {
        *d = s;
    }
    MavMessage::AUTOPILOT_VERSION(mav::AUTOPILOT_VERSION_DATA {
        capabilities: super::handshake::capabilities(),
        uid: 0x5834_464F_524D_0000 | (index as u64 + 1),
        flight_sw_version: (major << 24) | (minor << 16) | (patch << 8) | 0xFF,
        middleware_sw_version: 0,
        os_sw_version: 0,
        board_version: 0,
        vendor_id: 0,
        product_id: 0,
        flight_custom_version: *b"x4formtn",
        middleware_custom_version: *b"smdo-sit",
        os_custom_version: *b"sitl\0\0\0\0",
        uid2,
    })
}

/// STATUSTEXT, split into 50-character chunks sharing `id` when longer (MAVLink 2 chunking).
pub fn status_text(severity: Severity, text: &str, id: u16) -> Vec<MavMessage> {
    let sev = match severity {
        Severity::Emergency => mav::MavSeverity::MAV_SEVERITY_EMERGENCY,
        Severity::Critical => mav::MavSeverity::MAV_SEVERITY_CRITICAL,
        Severity::Error => mav::MavSeverity::MAV_SEVERITY_ERROR,
        Severity::Warning => mav::MavSeverity::MAV_SEVERITY_WARNING,
        Severity::Info => mav::MavSeverity::MAV_SEVERITY_INFO,
    };
    let bytes = text.as_bytes();
    let chunks: Vec<&[u8]> = if bytes.is_empty() {
        vec![&[][..]]
    } else {
        bytes.chunks(50).collect()
    };
    let many = chunks.len() > 1;
    chunks
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let mut buf = [0u8; 50];
            for (b, &x) in buf.iter_mut().zip(c.iter()) {
                *b = x;
            }
            MavMessage::STATUSTEXT(mav::STATUSTEXT_DATA {
                severity: sev,
                text: buf.into(),
                id: if many { id } else { 0 },
                chunk_seq: i as u8,
            })
        })
        .collect()
}

/// PARAM_VALUE of `e` in a list of `count`, PX4 bytewise.
pub fn param_value(e: &ParamEntry, count: usize) -> MavMessage {
    MavMessage::PARAM_VALUE(mav::PARAM_VALUE_DATA {
        param_value: e.kind.encode(e.value),
        param_count: count.min(usize::from(u16::MAX)) as u16,
        param_index: e.index,
        param_id: e.name.as_str().into(),
        param_type: match e.kind {
            crate::vehicle::ParamKind::Int32 => mav::MavParamType::MAV_PARAM_TYPE_INT32,
            crate::vehicle::ParamKind::Real32 => mav::MavParamType::MAV_PARAM_TYPE_REAL32,
        },
    })
}

/// The flight mode a DO_SET_MODE asks for: (base_mode, main, sub) → mode, if it is one.
pub fn mode_request(base: f32, main: f32, sub: f32) -> Option<FlightMode> {
    if !(base.is_finite() && main.is_finite()) || (base as u32) & 1 == 0 {
        return None;
    }
    let sub = if sub.is_finite() { sub as u8 } else { 0 };
    FlightMode::from_px4(main as u8, sub)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::hal::TimeUs;
    use crate::vehicle::{MissionProgress, SensorHealth};
    use nalgebra::{UnitQuaternion, Vector3};

    /// A vehicle at rest 3 m up, at 1.5 s since boot (for the link's tests).
    pub(crate) fn tel(armed: bool) -> Telemetry {
        Telemetry {
            time: TimeUs(1_500_000),
            system_id: 2,
            armed,
            mode: FlightMode::Hold,
            landed: LandedState::OnGround,
            failsafe: false,
            emergency: false,
            position: Vector3::new(1.0, 2.0, -3.0),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            gyro: Vector3::zeros(),
            accel: Vector3::new(0.0, 0.0, -9.81),
            rotor_speed: [0.0; 4],
            home: Vector3::new(1.0, 2.0, 0.0),
            local_origin: Vector3::new(1.0, 2.0, 0.0),
            target: None,
            orbit: None,
            mission: MissionProgress::default(),
            battery: None,
            throttle: 0.0,
            health: SensorHealth::ALL_OK,
        }
    }

    #[test]
    fn a_silent_sensor_clears_its_health_bit_and_without_gps_no_local_position_goes_out() {
        use mav::MavSysStatusSensor as S;
        let plane = TangentPlane::default();
        let mut t = tel(true);
        let health = |t: &Telemetry| match stream(ids::SYS_STATUS, t, &plane, 0) {
            Some(MavMessage::SYS_STATUS(s)) => {
                assert_eq!(s.onboard_control_sensors_present, sensors());
                s.onboard_control_sensors_health
            }
            m => panic!("{m:?}"),
        };
        assert_eq!(health(&t), sensors());
        assert!(stream(ids::LOCAL_POSITION_NED, &t, &plane, 0).is_some());
        t.health.gnss = false;
        t.health.mag = false;
        assert_eq!(
            health(&t),
            sensors() - S::MAV_SYS_STATUS_SENSOR_GPS - S::MAV_SYS_STATUS_SENSOR_3D_MAG
        );
        assert!(stream(ids::LOCAL_POSITION_NED, &t, &plane, 0).is_none());
        // the altitude is still known
        assert!(stream(ids::GLOBAL_POSITION_INT, &t, &plane, 0).is_some());
    }

    #[test]
    fn orbit_status_goes_out_in_orbit_only_with_its_signed_radius_and_centre() {
        use crate::vehicle::{OrbitStatus, OrbitYaw};
        let plane = TangentPlane::default();
        let mut t = tel(true);
        assert!(stream(ids::ORBIT_EXECUTION_STATUS, &t, &plane, 0).is_none());
        t.mode = FlightMode::Orbit;
        t.orbit = Some(OrbitStatus {
            radius: -10.0,
            center: Vector3::new(100.0, 0.0, -20.0),
            yaw: OrbitYaw::FrontToCenter,
        });
        let Some(MavMessage::ORBIT_EXECUTION_STATUS(o)) =
            stream(ids::ORBIT_EXECUTION_STATUS, &t, &plane, 0)
        else {
            panic!("no ORBIT_EXECUTION_STATUS in Orbit");
        };
        let c = plane.to_geodetic(&Vector3::new(100.0, 0.0, -20.0));
        assert_eq!(o.radius, -10.0, "anticlockwise");
        assert_eq!((o.x, o.y), (deg7(c.lat_deg), deg7(c.lon_deg)));
        assert!((f64::from(o.z) - c.alt_m).abs() < 1e-3);
        let MavMessage::HEARTBEAT(h) = heartbeat(&t) else {
            panic!()
        };
        // PX4: POSCTL (3) with sub mode ORBIT (1), manual input enabled, not AUTO
        assert_eq!(h.custom_mode, (3 << 16) | (1 << 24));
        assert!(
            h.base_mode
                .contains(mav::MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED)
        );
        assert!(
            !h.base_mode
                .contains(mav::MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED)
        );
    }

    #[test]
    fn a_disarmed_heartbeat_is_not_armed_and_positions_are_relative() {
        let MavMessage::HEARTBEAT(h) = heartbeat(&tel(false)) else {
            panic!()
        };
        assert_eq!(h.base_mode.bits() & 128, 0);
        assert_eq!(h.base_mode.bits() & 1, 1);
        assert_eq!(h.custom_mode, 50_593_792);
        let MavMessage::HEARTBEAT(h) = heartbeat(&tel(true)) else {
            panic!()
        };
        assert_eq!(h.base_mode.bits() & 128, 128);
        let plane = TangentPlane::default();
        let Some(MavMessage::LOCAL_POSITION_NED(l)) =
            stream(ids::LOCAL_POSITION_NED, &tel(false), &plane, 0)
        else {
            panic!()
        };
        assert_eq!((l.x, l.y, l.z), (0.0, 0.0, -3.0));
        let Some(MavMessage::GLOBAL_POSITION_INT(g)) =
            stream(ids::GLOBAL_POSITION_INT, &tel(false), &plane, 0)
        else {
            panic!()
        };
        assert_eq!(g.relative_alt, 3000);
        assert_eq!(g.alt, 491_000);
        assert!(stream(ids::POSITION_TARGET_LOCAL_NED, &tel(false), &plane, 0).is_none());
    }

    #[test]
    fn the_position_target_is_the_whole_trajectory_setpoint_in_the_local_frame() {
        let mut t = tel(true);
        t.target = Some(crate::control::Setpoint {
            position: Vector3::new(4.0, 2.0, -5.0),
            velocity: Vector3::new(1.5, -0.5, 0.0),
            acceleration: Vector3::new(0.25, 0.0, -0.125),
            yaw: 0.5,
        });
        let plane = TangentPlane::default();
        let Some(MavMessage::POSITION_TARGET_LOCAL_NED(p)) =
            stream(ids::POSITION_TARGET_LOCAL_NED, &t, &plane, 0)
        else {
            panic!()
        };
        assert_eq!((p.x, p.y, p.z), (3.0, 0.0, -5.0)); // less the local origin (1, 2, 0)
        assert_eq!((p.vx, p.vy, p.vz), (1.5, -0.5, 0.0));
        assert_eq!((p.afx, p.afy, p.afz), (0.25, 0.0, -0.125));
        assert_eq!(p.yaw, 0.5);
        assert_eq!(p.type_mask.bits(), 1 << 11); // only the yaw rate is not given
        assert_eq!(p.coordinate_frame, mav::MavFrame::MAV_FRAME_LOCAL_NED);
    }

    #[test]
    fn long_status_texts_are_chunked_and_uids_differ() {
        assert_eq!(status_text(Severity::Error, &"x".repeat(120), 7).len(), 3);
        let MavMessage::AUTOPILOT_VERSION(a) = autopilot_version(0) else {
            panic!()
        };
        let MavMessage::AUTOPILOT_VERSION(b) = autopilot_version(1) else {
            panic!()
        };
        assert_ne!(a.uid, b.uid);
        assert_eq!(a.capabilities.bits() & 4, 4);
        assert_eq!(mode_request(29.0, 4.0, 3.0), Some(FlightMode::Hold));
        assert_eq!(mode_request(0.0, 4.0, 3.0), None);
    }
}
