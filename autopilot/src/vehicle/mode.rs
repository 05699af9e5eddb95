//! Flight modes and their PX4 `custom_mode` encoding.
//!
//! The vehicle reports itself as PX4 (`MAV_AUTOPILOT_PX4`), so MAVSDK and pymavlink agree on mode
//! names only if the modes are encoded exactly as PX4 does: main mode in byte 2 of the
//! little-endian `custom_mode`, sub mode in byte 3 (`px4_custom_mode.h`).

use serde::{Deserialize, Serialize};

/// PX4 main mode ALTCTL (Altitude).
pub const PX4_MAIN_ALTCTL: u8 = 2;
/// PX4 main mode POSCTL (plain Position is its sub mode 0, Orbit its sub mode 1).
pub const PX4_MAIN_POSCTL: u8 = 3;
/// PX4 main mode AUTO.
pub const PX4_MAIN_AUTO: u8 = 4;
/// PX4 main mode OFFBOARD.
pub const PX4_MAIN_OFFBOARD: u8 = 6;

/// What the vehicle is doing, as a ground station names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum FlightMode {
    /// AUTO.LOITER: hold the current position (also the mode on the ground, as PX4 SITL).
    Hold,
    /// AUTO.TAKEOFF: climb above home to the take-off altitude, then Hold.
    Takeoff,
    /// AUTO.LAND: descend where it is, disarm at touchdown.
    Land,
    /// AUTO.RTL: climb to RTL_RETURN_ALT, fly home, land.
    Rtl,
    /// AUTO.MISSION: fly the uploaded mission.
    Mission,
    /// OFFBOARD: follow the setpoints a companion streams.
    Offboard,
    /// POSCTL.ORBIT: circle a centre (MAV_CMD_DO_ORBIT). pymavlink prints it by its main
    /// mode, POSCTL; MAVSDK reports it as Posctl.
    Orbit,
    /// POSCTL: the sticks of MANUAL_CONTROL fly velocities (MPC_VEL_MANUAL, MPC_Z_VEL_MAX_*);
    /// centred sticks hold position, altitude and heading.
    Position,
    /// ALTCTL: the sticks tilt the vehicle (MPC_MAN_TILT_MAX) and the throttle stick is the
    /// climb rate; centred throttle holds the altitude, nothing holds the position.
    Altitude,
    /// AUTO.FOLLOW_TARGET: keep FLW_TGT_DST from a target a ground station streams
    /// (FOLLOW_TARGET). MAVSDK reports it as FollowMe, pymavlink as FOLLOWME.
    FollowTarget,
}

impl FlightMode {
    /// PX4 (main, sub) of this mode.
    pub fn px4(self) -> (u8, u8) {
        match self {
            FlightMode::Hold => (PX4_MAIN_AUTO, 3),
            FlightMode::Takeoff => (PX4_MAIN_AUTO, 2),
            FlightMode::Land => (PX4_MAIN_AUTO, 6),
            FlightMode::Rtl => (PX4_MAIN_AUTO, 5),
            FlightMode::Mission => (PX4_MAIN_AUTO, 4),
            FlightMode::Offboard => (PX4_MAIN_OFFBOARD, 0),
            FlightMode::Orbit => (PX4_MAIN_POSCTL, 1),
            FlightMode::Position => (PX4_MAIN_POSCTL, 0),
            FlightMode::Altitude => (PX4_MAIN_ALTCTL, 0),
            FlightMode::FollowTarget => (PX4_MAIN_AUTO, 8),
        }
    }

    /// The HEARTBEAT `custom_mode` of this mode: `(main << 16) | (sub << 24)`.
    pub fn custom_mode(self) -> u32 {
        let (main, sub) = self.px4();
        (u32::from(main) << 16) | (u32::from(sub) << 24)
    }

    /// The mode a DO_SET_MODE (main, sub) asks for, if this vehicle has it. PX4's AUTO with
    /// sub mode 0 is read as Mission (what `mavutil.set_mode_auto` style clients mean).
    pub fn from_px4(main: u8, sub: u8) -> Option<FlightMode> {
        match (main, sub) {
            (PX4_MAIN_AUTO, 3) => Some(FlightMode::Hold),
            (PX4_MAIN_AUTO, 2) => Some(FlightMode::Takeoff),
            (PX4_MAIN_AUTO, 6) => Some(FlightMode::Land),
            (PX4_MAIN_AUTO, 5) => Some(FlightMode::Rtl),
            (PX4_MAIN_AUTO, 4) | (PX4_MAIN_AUTO, 0) => Some(FlightMode::Mission),
            (PX4_MAIN_OFFBOARD, _) => Some(FlightMode::Offboard),
            (PX4_MAIN_POSCTL, 1) => Some(FlightMode::Orbit),
            (PX4_MAIN_POSCTL, 0) => Some(FlightMode::Position),
            (PX4_MAIN_ALTCTL, _) => Some(FlightMode::Altitude),
            (PX4_MAIN_AUTO, 8) => Some(FlightMode::FollowTarget),
            _ => None,
        }
    }

    /// The mode's name as PX4 and pymavlink print it.
    pub fn name(self) -> &'static str {
        match self {
            FlightMode::Hold => "LOITER",
            FlightMode::Takeoff => "TAKEOFF",
            FlightMode::Land => "LAND",
            FlightMode::Rtl => "RTL",
            FlightMode::Mission => "MISSION",
            FlightMode::Offboard => "OFFBOARD",
            FlightMode::Orbit => "ORBIT",
            FlightMode::Position => "POSCTL",
            FlightMode::Altitude => "ALTCTL",
            FlightMode::FollowTarget => "FOLLOWME",
        }
    }

    /// Whether the mode is one of PX4's AUTO modes (their HEARTBEAT base_mode carries
    /// STABILIZE | GUIDED | AUTO; OFFBOARD carries STABILIZE | GUIDED).
    pub fn is_auto(self) -> bool {
        self.px4().0 == PX4_MAIN_AUTO
    }

    /// Whether PX4's HEARTBEAT sets MANUAL_INPUT_ENABLED in this mode (the POSCTL family,
    /// Orbit included: its sticks may adjust the circle; and ALTCTL).
    pub fn takes_manual_input(self) -> bool {
        matches!(self.px4().0, PX4_MAIN_POSCTL | PX4_MAIN_ALTCTL)
    }

    /// Whether the sticks fly this mode (PX4's manual modes: Position, Altitude): it needs a
    /// MANUAL_CONTROL stream to be entered or armed in, and its loss is a failsafe.
    pub fn is_manual(self) -> bool {
        matches!(self, FlightMode::Position | FlightMode::Altitude)
    }

    /// Whether PX4's HEARTBEAT sets GUIDED_ENABLED in this mode (every mode but Altitude,
    /// which holds no position).
    pub fn is_guided(self) -> bool {
        self != FlightMode::Altitude
    }
}

/// Where the vehicle is relative to the ground (MAV_LANDED_STATE), for EXTENDED_SYS_STATE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LandedState {
    /// On the ground (disarmed, idling or spooling up).
    OnGround,
    /// Climbing away from the ground after a take-off command.
    Takeoff,
    /// Flying.
    InAir,
    /// Descending to land.
    Landing,
}

impl LandedState {
    /// MAV_LANDED_STATE number (1 on ground, 2 in air, 3 takeoff, 4 landing).
    pub fn mav(self) -> u8 {
        match self {
            LandedState::OnGround => 1,
            LandedState::InAir => 2,
            LandedState::Takeoff => 3,
            LandedState::Landing => 4,
        }
    }

    /// Whether MAVSDK's `in_air` is true for this state.
    pub fn in_air(self) -> bool {
        self != LandedState::OnGround
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn custom_modes_match_px4() {
        assert_eq!(FlightMode::Hold.custom_mode(), 50_593_792);
        assert_eq!(FlightMode::Takeoff.custom_mode(), 33_816_576);
        assert_eq!(FlightMode::Mission.custom_mode(), 67_371_008);
        assert_eq!(FlightMode::Rtl.custom_mode(), 84_148_224);
        assert_eq!(FlightMode::Land.custom_mode(), 100_925_440);
        assert_eq!(FlightMode::Offboard.custom_mode(), 393_216);
        // PX4 main mode POSCTL (3), sub mode ORBIT (1)
        assert_eq!(FlightMode::Orbit.custom_mode(), 16_973_824);
        // PX4 main modes POSCTL (3) and ALTCTL (2), sub mode 0
        assert_eq!(FlightMode::Position.custom_mode(), 196_608);
        assert_eq!(FlightMode::Altitude.custom_mode(), 131_072);
        // PX4 main mode AUTO (4), sub mode FOLLOW_TARGET (8)
        assert_eq!(FlightMode::FollowTarget.custom_mode(), 134_479_872);
        for m in [
            FlightMode::Hold,
            FlightMode::Takeoff,
            FlightMode::Land,
            FlightMode::Rtl,
            FlightMode::Mission,
            FlightMode::Offboard,
            FlightMode::Orbit,
            FlightMode::Position,
            FlightMode::Altitude,
            FlightMode::FollowTarget,
        ] {
            let (a, b) = m.px4();
            assert_eq!(FlightMode::from_px4(a, b), Some(m));
        }
        assert_eq!(FlightMode::from_px4(1, 0), None);
    }
}
