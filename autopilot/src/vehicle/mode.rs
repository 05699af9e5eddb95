//! Flight modes and their PX4 `custom_mode` encoding.
//!
//! The vehicle reports itself as PX4 (`MAV_AUTOPILOT_PX4`), so MAVSDK and pymavlink agree on mode
//! names only if the modes are encoded exactly as PX4 does: main mode in byte 2 of the
//! little-endian `custom_mode`, sub mode in byte 3 (`px4_custom_mode.h`).

use serde::{Deserialize, Serialize};

/// PX4 main mode MANUAL (a multicopter flies it as Stabilized).
pub const PX4_MAIN_MANUAL: u8 = 1;
/// PX4 main mode ALTCTL (Altitude).
pub const PX4_MAIN_ALTCTL: u8 = 2;
/// PX4 main mode POSCTL (plain Position is its sub mode 0, Orbit its sub mode 1).
pub const PX4_MAIN_POSCTL: u8 = 3;
/// PX4 main mode AUTO.
pub const PX4_MAIN_AUTO: u8 = 4;
/// PX4 main mode ACRO.
pub const PX4_MAIN_ACRO: u8 = 5;
/// PX4 main mode OFFBOARD.
pub const PX4_MAIN_OFFBOARD: u8 = 6;
/// PX4 main mode STABILIZED.
pub const PX4_MAIN_STABILIZED: u8 = 7;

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
    /// STABILIZED: the roll and pitch sticks tilt the vehicle (MPC_MAN_TILT_MAX), the yaw
    /// stick turns it (MPC_MAN_Y_MAX), the throttle stick is the collective thrust (PX4's
    /// throttle curve: centred is MPC_THR_HOVER); nothing holds altitude or position.
    Stabilized,
    /// MANUAL: on a multicopter PX4 flies it exactly as Stabilized.
    Manual,
    /// ACRO: the sticks are body rates (MC_ACRO_*), the throttle stick the collective;
    /// centred sticks keep the attitude reached.
    Acro,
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
            FlightMode::Stabilized => (PX4_MAIN_STABILIZED, 0),
            FlightMode::Manual => (PX4_MAIN_MANUAL, 0),
            FlightMode::Acro => (PX4_MAIN_ACRO, 0),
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
            (PX4_MAIN_STABILIZED, _) => Some(FlightMode::Stabilized),
            (PX4_MAIN_MANUAL, _) => Some(FlightMode::Manual),
            (PX4_MAIN_ACRO, _) => Some(FlightMode::Acro),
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
            FlightMode::Stabilized => "STABILIZED",
            FlightMode::Manual => "MANUAL",
            FlightMode::Acro => "ACRO",
        }
    }

    /// Whether the mode is one of PX4's AUTO modes (their HEARTBEAT base_mode carries
    /// STABILIZE | GUIDED | AUTO; OFFBOARD carries STABILIZE | GUIDED).
    pub fn is_auto(self) -> bool {
        self.px4().0 == PX4_MAIN_AUTO
    }

    /// Whether PX4's HEARTBEAT sets MANUAL_INPUT_ENABLED in this mode (the POSCTL family,
    /// Orbit included: its sticks may adjust the circle; ALTCTL, and the attitude stick
    /// modes).
    pub fn takes_manual_input(self) -> bool {
        self.is_manual() || self.px4().0 == PX4_MAIN_POSCTL
    }

    /// Whether the sticks fly this mode (PX4's manual modes: Position, Altitude,
    /// Stabilized, Manual, Acro): it needs a MANUAL_CONTROL stream to be entered or armed
    /// in, and its loss is a failsafe.
    pub fn is_manual(self) -> bool {
        matches!(
            self,
            FlightMode::Position
                | FlightMode::Altitude
                | FlightMode::Stabilized
                | FlightMode::Manual
                | FlightMode::Acro
        )
    }

    /// Whether the throttle stick is the collective thrust itself in this mode (PX4's
    /// modes without climb-rate control: Stabilized, Manual, Acro), not a climb rate.
    pub fn manual_throttle(self) -> bool {
        matches!(
            self,
            FlightMode::Stabilized | FlightMode::Manual | FlightMode::Acro
        )
    }

    /// Whether PX4's HEARTBEAT sets GUIDED_ENABLED in this mode (every mode that holds a
    /// position: not Altitude, not the attitude stick modes).
    pub fn is_guided(self) -> bool {
        !(self == FlightMode::Altitude || self.manual_throttle())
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
        // PX4 main modes MANUAL (1), ACRO (5) and STABILIZED (7)
        assert_eq!(FlightMode::Manual.custom_mode(), 65_536);
        assert_eq!(FlightMode::Acro.custom_mode(), 327_680);
        assert_eq!(FlightMode::Stabilized.custom_mode(), 458_752);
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
            FlightMode::Stabilized,
            FlightMode::Manual,
            FlightMode::Acro,
        ] {
            let (a, b) = m.px4();
            assert_eq!(FlightMode::from_px4(a, b), Some(m));
        }
        assert_eq!(FlightMode::from_px4(8, 0), None);
        assert_eq!(FlightMode::from_px4(0, 0), None);
    }
}
