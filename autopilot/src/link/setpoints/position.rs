//! SET_POSITION_TARGET_* as offboard setpoints in the vehicle's local frame: the type mask
//! picks the parts, the frame says what they are relative to. A used field that is not a
//! number is refused by name.

use crate::hal::TimeUs;
use crate::vehicle::{Geodetic, OffboardSetpoint, TangentPlane, Telemetry};
use mavlink::dialects::common as mav;
use nalgebra::{Rotation3, Vector3};

/// Whose clock a sender's `time_boot_ms` runs on, which decides whether a setpoint's stamp
/// says when it is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SenderClock {
    /// The vehicle's own: the formation leader maps its clock onto each vehicle's by
    /// TIMESYNC and stamps its setpoints in it, so a stamp is the instant the sample is for.
    Vehicle,
    /// The sender's own uptime (MAVSDK, a script, a ground station): its stamps say nothing
    /// of the vehicle's time, so its setpoints count from their arrival, as PX4 takes every
    /// setpoint.
    Own,
}

const IGNORE_POS: u16 = 0b111;
const IGNORE_VEL: u16 = 0b111 << 3;
const IGNORE_ACC: u16 = 0b111 << 6;
const FORCE: u16 = 1 << 9;
const IGNORE_YAW: u16 = 1 << 10;
const IGNORE_YAW_RATE: u16 = 1 << 11;

struct Parts {
    mask: u16,
    pos: [f32; 3],
    vel: [f32; 3],
    acc: [f32; 3],
    yaw: f32,
    yaw_rate: f32,
}

fn vec3(v: [f32; 3]) -> Vector3<f64> {
    Vector3::new(v[0].into(), v[1].into(), v[2].into())
}

fn check(name: &'static str, v: &[f32]) -> Result<(), String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(format!(
            "Offboard setpoint rejected: {name} is not a number"
        ))
    }
}

/// The type_mask bits MAVLink defines (position, velocity, acceleration, force, yaw, yaw
/// rate); a mask with others set was built for some other meaning and is refused whole.
const DEFINED: u16 = (1 << 12) - 1;

/// Splits the used parts; `here` fills position axes the mask leaves out when others are given.
fn parts(p: &Parts, here: Vector3<f64>) -> Result<OffboardSetpoint, String> {
    let m = p.mask;
    if m & !DEFINED != 0 {
        return Err(format!(
            "Offboard setpoint rejected: type_mask bits {:#06x} are not defined",
            m & !DEFINED
        ));
    }
    let mut sp = OffboardSetpoint::default();
    if m & IGNORE_POS != IGNORE_POS {
        let mut pos = here;
        for (i, (axis, &v)) in pos.iter_mut().zip(&p.pos).enumerate() {
            if m & (1 << i) == 0 {
                check("position", &[v])?;
                *axis = v.into();
            }
        }
        sp.position = Some(pos);
    }
    if m & IGNORE_VEL != IGNORE_VEL {
        let mut vel = Vector3::zeros();
        for (i, (axis, &v)) in vel.iter_mut().zip(&p.vel).enumerate() {
            if m & (1 << (i + 3)) == 0 {
                check("velocity", &[v])?;
                *axis = v.into();
            }
        }
        sp.velocity = Some(vel);
    }
    if m & IGNORE_ACC != IGNORE_ACC && m & FORCE == 0 {
        check("acceleration", &p.acc)?;
        sp.acceleration = Some(vec3(p.acc));
    }
    if m & IGNORE_YAW == 0 {
        check("yaw", &[p.yaw])?;
        sp.yaw = Some(p.yaw.into());
    }
    if m & IGNORE_YAW_RATE == 0 {
        check("yaw_rate", &[p.yaw_rate])?;
        sp.yaw_rate = Some(p.yaw_rate.into());
    }
    if sp.position.is_none() && sp.velocity.is_none() && sp.acceleration.is_none() {
        return Err(
            "Offboard setpoint rejected: type_mask ignores position, velocity and acceleration"
                .into(),
        );
    }
    Ok(sp)
}

/// SET_POSITION_TARGET_LOCAL_NED in frame LOCAL_NED (1), LOCAL_OFFSET_NED (7), BODY_NED (8) or
/// BODY_OFFSET_NED (9), for a vehicle in state `t`, from a sender whose stamps run on `clock`.
pub fn local_setpoint(
    s: &mav::SET_POSITION_TARGET_LOCAL_NED_DATA,
    t: &Telemetry,
    clock: SenderClock,
) -> Result<OffboardSetpoint, String> {
    let local = t.position - t.local_origin;
    let frame = s.coordinate_frame as u8;
    let p = Parts {
        mask: s.type_mask.bits(),
        pos: [s.x, s.y, s.z],
        vel: [s.vx, s.vy, s.vz],
        acc: [s.afx, s.afy, s.afz],
        yaw: s.yaw,
        yaw_rate: s.yaw_rate,
    };
    let (_, _, yaw) = t.attitude.euler_angles();
    let heading = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    let mut sp = match frame {
        1 => parts(&p, local)?,
        7 | 9 => parts(&p, Vector3::zeros())?,
        8 => parts(&p, local)?,
        f => {
            return Err(format!(
                "Offboard setpoint rejected: coordinate_frame {f} is not supported (use 1 LOCAL_NED)"
            ));
        }
    };
    if matches!(frame, 8 | 9) {
        sp.velocity = sp.velocity.map(|v| heading * v);
        sp.acceleration = sp.acceleration.map(|a| heading * a);
    }
    match frame {
        7 => sp.position = sp.position.map(|d| local + d),
        9 => sp.position = sp.position.map(|d| local + heading * d),
        _ => {}
    }
    sp.sampled_at = stamp(s.time_boot_ms, clock);
    Ok(sp)
}

/// SET_POSITION_TARGET_GLOBAL_INT in a global frame (AMSL 0/5, relative 3/6, terrain 10/11),
/// from a sender whose stamps run on `clock`.
pub fn global_setpoint(
    s: &mav::SET_POSITION_TARGET_GLOBAL_INT_DATA,
    t: &Telemetry,
    plane: &TangentPlane,
    clock: SenderClock,
) -> Result<OffboardSetpoint, String> {
    let frame = s.coordinate_frame as u8;
    let alt = f64::from(s.alt);
    let amsl = match frame {
        0 | 5 => alt,
        3 | 6 | 10 | 11 => plane.origin().alt_m - t.home.z + alt,
        f => {
            return Err(format!(
                "Offboard setpoint rejected: coordinate_frame {f} is not a global frame"
            ));
        }
    };
    let world = plane.to_ned(&Geodetic {
        lat_deg: f64::from(s.lat_int) * 1e-7,
        lon_deg: f64::from(s.lon_int) * 1e-7,
        alt_m: amsl,
    });
    let local = world - t.local_origin;
    let p = Parts {
        mask: s.type_mask.bits(),
        pos: [local.x as f32, local.y as f32, local.z as f32],
        vel: [s.vx, s.vy, s.vz],
        acc: [s.afx, s.afy, s.afz],
        yaw: s.yaw,
        yaw_rate: s.yaw_rate,
    };
    let mut sp = parts(&p, t.position - t.local_origin)?;
    sp.sampled_at = stamp(s.time_boot_ms, clock);
    Ok(sp)
}

/// A setpoint's `time_boot_ms` as the instant it is for on the vehicle's clock, when the
/// sender stamps in it; 0 (what most senders put there) says nothing. Whether a stamp is
/// plausible is the vehicle's to judge against its own clock.
fn stamp(time_boot_ms: u32, clock: SenderClock) -> Option<TimeUs> {
    (clock == SenderClock::Vehicle && time_boot_ms != 0)
        .then(|| TimeUs::from_millis(u64::from(time_boot_ms)))
}
