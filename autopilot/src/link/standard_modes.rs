//! PX4's standard modes protocol: the modes this vehicle flies as AVAILABLE_MODES (each with
//! its MAV_STANDARD_MODE where it has one, PX4's custom mode and properties), the mode in
//! force as CURRENT_MODE, and MAV_CMD_DO_SET_STANDARD_MODE's standard mode read as a flight
//! mode.

use crate::vehicle::FlightMode;
use mav::{MavModeProperty as P, MavStandardMode as S};
use mavlink::dialects::common as mav;

/// Every mode a client may see, in AVAILABLE_MODES' order (index 1 first): its standard mode,
/// its name (PX4 names only the non-standard ones), and its properties.
const MODES: [(FlightMode, S, &str, u32); 13] = [
    (
        FlightMode::Position,
        S::MAV_STANDARD_MODE_POSITION_HOLD,
        "",
        0,
    ),
    (
        FlightMode::Altitude,
        S::MAV_STANDARD_MODE_ALTITUDE_HOLD,
        "",
        0,
    ),
    (FlightMode::Orbit, S::MAV_STANDARD_MODE_ORBIT, "", 0),
    (FlightMode::Mission, S::MAV_STANDARD_MODE_MISSION, "", 0),
    (FlightMode::Takeoff, S::MAV_STANDARD_MODE_TAKEOFF, "", 0),
    (FlightMode::Land, S::MAV_STANDARD_MODE_LAND, "", 0),
    (FlightMode::Rtl, S::MAV_STANDARD_MODE_SAFE_RECOVERY, "", 0),
    (
        FlightMode::Hold,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Hold",
        0,
    ),
    (
        FlightMode::FollowTarget,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Follow Me",
        0,
    ),
    (
        FlightMode::Offboard,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Offboard",
        // entered by streaming setpoints, not picked from a list (as PX4 marks it)
        P::MAV_MODE_PROPERTY_ADVANCED.bits() | P::MAV_MODE_PROPERTY_NOT_USER_SELECTABLE.bits(),
    ),
    // the attitude stick modes: no standard mode, advanced (PX4 marks every mode but
    // Position and Altitude so); PX4's names
    (
        FlightMode::Stabilized,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Stabilized",
        P::MAV_MODE_PROPERTY_ADVANCED.bits(),
    ),
    (
        FlightMode::Acro,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Acro",
        P::MAV_MODE_PROPERTY_ADVANCED.bits(),
    ),
    (
        FlightMode::Manual,
        S::MAV_STANDARD_MODE_NON_STANDARD,
        "Manual",
        P::MAV_MODE_PROPERTY_ADVANCED.bits(),
    ),
];

/// How many modes AVAILABLE_MODES lists.
pub const MODE_COUNT: u8 = MODES.len() as u8;

/// AVAILABLE_MODES of mode `index` (1-based, as the message counts), if there is one.
pub fn available_mode(index: u8) -> Option<mav::MavMessage> {
    let &(mode, standard, name, props) = MODES.get(usize::from(index).checked_sub(1)?)?;
    Some(mav::MavMessage::AVAILABLE_MODES(
        mav::AVAILABLE_MODES_DATA {
            custom_mode: mode.custom_mode(),
            properties: P::from_bits_truncate(props),
            number_modes: MODE_COUNT,
            mode_index: index,
            standard_mode: standard,
            mode_name: name.into(),
        },
    ))
}

/// The standard mode of `mode` (NON_STANDARD when it has none).
pub fn standard_mode(mode: FlightMode) -> S {
    MODES
        .iter()
        .find(|m| m.0 == mode)
        .map_or(S::MAV_STANDARD_MODE_NON_STANDARD, |m| m.1)
}

/// CURRENT_MODE of a vehicle in `mode`.
pub fn current_mode(mode: FlightMode) -> mav::MavMessage {
    mav::MavMessage::CURRENT_MODE(mav::CURRENT_MODE_DATA {
        custom_mode: mode.custom_mode(),
        intended_custom_mode: mode.custom_mode(),
        standard_mode: standard_mode(mode),
    })
}

/// The flight mode MAV_CMD_DO_SET_STANDARD_MODE's param1 asks for, if this vehicle flies it.
pub fn from_standard(param1: f32) -> Option<FlightMode> {
    if !param1.is_finite() || param1 < 1.0 || param1.fract() != 0.0 {
        return None;
    }
    MODES
        .iter()
        .find(|m| m.1 != S::MAV_STANDARD_MODE_NON_STANDARD && m.1 as u32 == param1 as u32)
        .map(|m| m.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_mode_is_listed_once_with_its_px4_custom_mode() {
        let mut seen = Vec::new();
        for i in 1..=MODE_COUNT {
            let Some(mav::MavMessage::AVAILABLE_MODES(m)) = available_mode(i) else {
                panic!("mode {i} missing");
            };
            assert_eq!((m.mode_index, m.number_modes), (i, MODE_COUNT));
            let (main, sub) = ((m.custom_mode >> 16) as u8, (m.custom_mode >> 24) as u8);
            let mode = FlightMode::from_px4(main, sub).expect("a mode the vehicle flies");
            assert!(!seen.contains(&mode));
            seen.push(mode);
            if m.standard_mode != S::MAV_STANDARD_MODE_NON_STANDARD {
                assert_eq!(from_standard(m.standard_mode as u32 as f32), Some(mode));
            } else {
                assert!(!m.mode_name.to_str().unwrap_or("").is_empty());
            }
        }
        assert!(available_mode(0).is_none() && available_mode(MODE_COUNT + 1).is_none());
        assert_eq!(
            from_standard(S::MAV_STANDARD_MODE_MISSION as u32 as f32),
            Some(FlightMode::Mission)
        );
        for bad in [
            f32::NAN,
            0.0,
            -1.0,
            2.5,
            1e9,
            S::MAV_STANDARD_MODE_CRUISE as u32 as f32,
        ] {
            assert_eq!(from_standard(bad), None, "{bad}");
        }
        let mav::MavMessage::CURRENT_MODE(c) = current_mode(FlightMode::Land) else {
            panic!()
        };
        assert_eq!(c.standard_mode, S::MAV_STANDARD_MODE_LAND);
        assert_eq!(c.custom_mode, FlightMode::Land.custom_mode());
    }
}
