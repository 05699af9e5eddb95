//! What a ground station learns about the vehicle as it connects: the protocol capabilities
//! of AUTOPILOT_VERSION, PROTOCOL_VERSION, COMPONENT_METADATA pointing to the metadata
//! served over FTP, and AVAILABLE_MODES_MONITOR.

use super::component_metadata::{GENERAL_PATH, mftp_uri};
use crate::vehicle::Telemetry;
use mav::MavProtocolCapability as C;
use mavlink::dialects::common as mav;

/// The capabilities this vehicle implements (PX4 sets these and more: no actuator targets
/// here).
pub fn capabilities() -> C {
    C::MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
        | C::MAV_PROTOCOL_CAPABILITY_MISSION_INT
        | C::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        | C::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
        | C::MAV_PROTOCOL_CAPABILITY_FTP
        | C::MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
        | C::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
        | C::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
        | C::MAV_PROTOCOL_CAPABILITY_MAVLINK2
        | C::MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
        | C::MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
}

/// PROTOCOL_VERSION as PX4 sends it: MAVLink 2.0 (200), accepting 1.0 to 2.0. The hashes
/// of the XML definitions and of the C library PX4 copies in are unknown to this Rust
/// dialect: zero, as the message defines for "not known". (The message is deprecated
/// upstream, but QGroundControl still asks for it as it connects.)
#[allow(deprecated)]
pub fn protocol_version() -> mav::MavMessage {
    mav::MavMessage::PROTOCOL_VERSION(mav::PROTOCOL_VERSION_DATA {
        version: 200,
        min_version: 100,
        max_version: 200,
        spec_version_hash: [0; 8],
        library_version_hash: [0; 8],
    })
}

/// COMPONENT_METADATA: where the general metadata lies and its CRC32.
pub fn component_metadata(t: &Telemetry, general_crc: u32) -> mav::MavMessage {
    mav::MavMessage::COMPONENT_METADATA(mav::COMPONENT_METADATA_DATA {
        time_boot_ms: t.time.as_millis() as u32,
        file_crc: general_crc,
        uri: mftp_uri(GENERAL_PATH).as_str().into(),
    })
}

/// AVAILABLE_MODES_MONITOR: the mode list never changes while the vehicle runs, so its
/// sequence number stays 0.
pub fn available_modes_monitor() -> mav::MavMessage {
    mav::MavMessage::AVAILABLE_MODES_MONITOR(mav::AVAILABLE_MODES_MONITOR_DATA { seq: 0 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(deprecated)]
    fn capabilities_name_ftp_and_attitude_targets() {
        let c = capabilities();
        assert!(c.contains(C::MAV_PROTOCOL_CAPABILITY_FTP));
        assert!(c.contains(C::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE));
        assert!(c.contains(C::MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET));
        let mav::MavMessage::PROTOCOL_VERSION(p) = protocol_version() else {
            panic!()
        };
        assert_eq!((p.version, p.min_version, p.max_version), (200, 100, 200));
    }
}
