//! COMMAND_LONG and COMMAND_INT as one shape, and what each command id (MAV_CMD) means: a
//! vehicle command, something the link answers itself, or UNSUPPORTED (never silence).

use super::inbound::{Inbound, ReplyKind};
use crate::vehicle::{Altitude, Geodetic, TangentPlane, Telemetry, VehicleCommand};
use mavlink::dialects::common as mav;

/// A command with both encodings folded: positions in degrees and metres, unset as NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cmd {
    /// MAV_CMD number.
    pub command: u16,
    /// param1..param4.
    pub p: [f32; 4],
    /// Latitude (deg) or param5.
    pub x: f64,
    /// Longitude (deg) or param6.
    pub y: f64,
    /// Altitude (m) or param7.
    pub z: f64,
    /// MAV_FRAME of a COMMAND_INT (None for COMMAND_LONG: global AMSL by convention).
    pub frame: Option<u8>,
}

impl From<&mav::COMMAND_LONG_DATA> for Cmd {
    fn from(c: &mav::COMMAND_LONG_DATA) -> Self {
        Cmd {
            command: c.command as u32 as u16,
            p: [c.param1, c.param2, c.param3, c.param4],
            x: c.param5.into(),
            y: c.param6.into(),
            z: c.param7.into(),
            frame: None,
        }
    }
}

impl From<&mav::COMMAND_INT_DATA> for Cmd {
    fn from(c: &mav::COMMAND_INT_DATA) -> Self {
        // INT32_MAX marks an unset coordinate in COMMAND_INT
        let deg = |v: i32| {
            if v == i32::MAX {
                f64::NAN
            } else {
                f64::from(v) * 1e-7
            }
        };
        Cmd {
            command: c.command as u32 as u16,
            p: [c.param1, c.param2, c.param3, c.param4],
            x: deg(c.x),
            y: deg(c.y),
            z: c.z.into(),
            frame: Some(c.frame as u8),
        }
    }
}

/// What the link itself answers.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkCommand {
    /// SET_MESSAGE_INTERVAL of `message` to `interval_us` (ACK of `command`).
    SetInterval {
        /// Message id.
        message: u32,
        /// Interval, µs (−1 off, 0 default).
        interval_us: f64,
    },
    /// REQUEST_MESSAGE (or the legacy 520 for AUTOPILOT_VERSION), ACK of `command`.
    RequestMessage {
        /// The command id to acknowledge.
        command: u16,
        /// Message id.
        message: u32,
    },
    /// REQUEST_MESSAGE of AVAILABLE_MODES: mode `index` (1-based), or every mode for 0.
    AvailableModes {
        /// Mode index (param2).
        index: u8,
    },
    /// ACK `command` with `result` at once (bad arguments, unsupported), and say `why`.
    Ack {
        /// Command id.
        command: u16,
        /// MAV_RESULT.
        result: mav::MavResult,
        /// Why (STATUSTEXT), if refused.
        why: Option<String>,
    },
    /// PING to answer.
    Ping {
        /// Echoed time.
        time_usec: u64,
        /// Echoed sequence.
        seq: u32,
    },
    /// TIMESYNC request to answer.
    Timesync {
        /// Echoed ts1.
        ts1: i64,
    },
    /// REQUEST_DATA_STREAM.
    DataStream {
        /// MAV_DATA_STREAM.
        stream: u8,
        /// Rate, Hz.
        hz: u16,
        /// Start (else stop).
        start: bool,
    },
    /// MISSION_CLEAR_ALL of MAV_MISSION_TYPE_ALL: the three lists cleared, one MISSION_ACK.
    MissionAck {
        /// MAV_MISSION_TYPE.
        mission_type: u8,
    },
    /// MISSION_COUNT 0 for MAV_MISSION_TYPE_ALL, which lists nothing.
    EmptyList {
        /// MAV_MISSION_TYPE.
        mission_type: u8,
    },
}

fn opt(v: f32) -> Option<f64> {
    v.is_finite().then_some(f64::from(v))
}

fn refuse(command: u16, result: mav::MavResult, why: String) -> Inbound {
    Inbound::Link(LinkCommand::Ack {
        command,
        result,
        why: Some(why),
    })
}

/// Whether a COMMAND_INT frame measures altitude above home.
fn relative(frame: Option<u8>) -> bool {
    matches!(frame, Some(3 | 6 | 10 | 11))
}

/// The meaning of command `c` for a vehicle in state `t`.
pub fn translate_command(c: &Cmd, t: &Telemetry, plane: &TangentPlane) -> Inbound {
    use VehicleCommand as V;
    let id = c.command;
    let ack = ReplyKind::CommandAck(id);
    let to_vehicle = |v: VehicleCommand| Inbound::Vehicle(v, ack);
    let amsl = |z: f64| {
        if relative(c.frame) {
            plane.origin().alt_m - t.home.z + z
        } else {
            z
        }
    };
    // a COMMAND_INT position in a frame other than a global one would be read as degrees
    // when it is metres (or nothing): refused rather than guessed
    if matches!(id, 22 | 34 | 179 | 192)
        && let Some(f) = c.frame
        && !matches!(f, 0 | 3 | 5 | 6 | 10 | 11)
    {
        return refuse(
            id,
            mav::MavResult::MAV_RESULT_DENIED,
            format!("Command {id} denied: frame {f} is not a global frame"),
        );
    }
    match id {
        400 => match c.p[0] {
            1.0 => to_vehicle(V::Arm {
                arm: true,
                force: c.p[1] == 21196.0,
            }),
            0.0 => to_vehicle(V::Arm {
                arm: false,
                force: c.p[1] == 21196.0,
            }),
            v => refuse(
                id,
                mav::MavResult::MAV_RESULT_DENIED,
                format!("Arm/disarm denied: param1 {v} is neither 1 nor 0"),
            ),
        },
        22 => {
            let altitude = c.z.is_finite().then(|| {
                if relative(c.frame) {
                    Altitude::AboveHome(c.z)
                } else {
                    Altitude::Amsl(c.z)
                }
            });
            to_vehicle(V::Takeoff { altitude })
        }
        21 => to_vehicle(V::Land),
        20 => to_vehicle(V::ReturnToLaunch),
        17 => to_vehicle(V::Hold),
        176 => match super::outbound::mode_request(c.p[0], c.p[1], c.p[2]) {
            Some(m) => to_vehicle(V::SetMode(m)),
            None => refuse(
                id,
                mav::MavResult::MAV_RESULT_DENIED,
                format!(
                    "Mode change denied: mode {}/{} (base {}) is not flown by this vehicle",
                    c.p[1], c.p[2], c.p[0]
                ),
            ),
        },
        192 => to_vehicle(V::Reposition {
            target: Geodetic {
                lat_deg: if c.x == 0.0 { f64::NAN } else { c.x },
                lon_deg: if c.y == 0.0 { f64::NAN } else { c.y },
                alt_m: if c.z.is_finite() { amsl(c.z) } else { f64::NAN },
            },
            speed: opt(c.p[0]).filter(|s| *s > 0.0),
            yaw: opt(c.p[3]),
        }),
        // DO_ORBIT: radius, velocity, yaw behaviour, (param4 orbits: not used by PX4),
        // centre, altitude. PX4's orbit reads the altitude as AMSL whatever the frame, and
        // MAVSDK's do_orbit counts on it: it sends an AMSL altitude in COMMAND_INT's default
        // frame, GLOBAL_RELATIVE_ALT
        34 => {
            let center = (c.x.is_finite() && c.y.is_finite()).then_some((c.x, c.y));
            let altitude = c.z.is_finite().then_some(Altitude::Amsl(c.z));
            to_vehicle(V::Orbit {
                radius: opt(c.p[0]),
                speed: opt(c.p[1]),
                yaw_behaviour: opt(c.p[2]),
                center,
                altitude,
            })
        }
        178 => match opt(c.p[1]) {
            Some(v) if v > 0.0 => to_vehicle(V::ChangeSpeed(v)),
            _ => refuse(
                id,
                mav::MavResult::MAV_RESULT_DENIED,
                "Speed change denied: param2 (speed) must be positive".into(),
            ),
        },
        179 => {
            if c.p[0] == 1.0 {
                to_vehicle(V::SetHome(None))
            } else {
                to_vehicle(V::SetHome(Some(Geodetic {
                    lat_deg: c.x,
                    lon_deg: c.y,
                    alt_m: amsl(c.z),
                })))
            }
        }
        246 => match c.p[0] {
            1.0 => to_vehicle(V::Reboot),
            0.0 => Inbound::Link(LinkCommand::Ack {
                command: id,
                result: mav::MavResult::MAV_RESULT_ACCEPTED,
                why: None,
            }),
            v => refuse(
                id,
                mav::MavResult::MAV_RESULT_UNSUPPORTED,
                format!("Reboot/shutdown action {v} is not supported"),
            ),
        },
        300 => to_vehicle(V::MissionStart {
            first: opt(c.p[0])
                .filter(|f| *f >= 0.0 && *f < 65_535.0)
                .map(|f| f as u16),
        }),
        420 => {
            let n = |v: f32| {
                if (0.0..65_535.0).contains(&v) {
                    Some(v as u16)
                } else {
                    None
                }
            };
            match (n(c.p[0]), n(c.p[1]), n(c.p[2])) {
                (Some(unit), Some(kind), Some(instance)) => to_vehicle(V::InjectFailure {
                    unit,
                    kind,
                    instance,
                }),
                _ => refuse(
                    id,
                    mav::MavResult::MAV_RESULT_DENIED,
                    "Failure injection denied: param1-3 must be numbers".into(),
                ),
            }
        }
        511 => match opt(c.p[0]) {
            Some(m) if m >= 0.0 => Inbound::Link(LinkCommand::SetInterval {
                message: m as u32,
                interval_us: f64::from(c.p[1]),
            }),
            _ => refuse(
                id,
                mav::MavResult::MAV_RESULT_DENIED,
                "Set message interval denied: param1 is not a message id".into(),
            ),
        },
        512 => match opt(c.p[0]) {
            Some(435.0) => match c.p[1] {
                i if (0.0..=255.0).contains(&i) && i.fract() == 0.0 => {
                    Inbound::Link(LinkCommand::AvailableModes { index: i as u8 })
                }
                i => refuse(
                    id,
                    mav::MavResult::MAV_RESULT_DENIED,
                    format!("Request message denied: mode index {i} is not a mode"),
                ),
            },
            Some(m) if m >= 0.0 => Inbound::Link(LinkCommand::RequestMessage {
                command: id,
                message: m as u32,
            }),
            _ => refuse(
                id,
                mav::MavResult::MAV_RESULT_DENIED,
                "Request message denied: param1 is not a message id".into(),
            ),
        },
        520 => Inbound::Link(LinkCommand::RequestMessage {
            command: id,
            message: 148,
        }),
        // MAV_CMD_REQUEST_PROTOCOL_VERSION: the legacy way to ask for PROTOCOL_VERSION
        519 => Inbound::Link(LinkCommand::RequestMessage {
            command: id,
            message: 300,
        }),
        // MAV_CMD_DO_SET_STANDARD_MODE: as DO_SET_MODE of the mode the standard one names
        262 => match super::standard_modes::from_standard(c.p[0]) {
            Some(m) => to_vehicle(V::SetMode(m)),
            None => refuse(
                id,
                mav::MavResult::MAV_RESULT_FAILED,
                format!(
                    "Mode change denied: standard mode {} is not flown by this vehicle",
                    c.p[0]
                ),
            ),
        },
        other => refuse(
            id,
            mav::MavResult::MAV_RESULT_UNSUPPORTED,
            format!("Command {other} is not supported"),
        ),
    }
}
