//! What each parameter means, for a ground station's parameter editor (the component
//! metadata's parameter file): a short and a long description, units, a group, and the
//! meaning of each value of an enumerated parameter. PX4's parameters carry PX4's own texts,
//! the SMDO tuning and the formation parameters (FMN_*) this project's, the simulation's
//! (SIM_*) the host's.

/// The description of one parameter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamDoc {
    /// One line.
    pub short: String,
    /// More, or empty.
    pub long: String,
    /// Units as PX4 writes them (`m`, `m/s`, `s`), or empty.
    pub units: String,
    /// The editor's group.
    pub group: String,
    /// Decimal places the editor shows.
    pub decimals: u8,
    /// For an enumerated parameter, each value with its name.
    pub values: Vec<(i32, String)>,
}

/// `short`, `long`, `units`, `group`, `decimals` and value names of one table row.
type Row = (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    u8,
    &'static [(i32, &'static str)],
);

const LINK_LOSS: &[(i32, &str)] = &[
    (0, "Disabled"),
    (1, "Hold mode"),
    (2, "Return mode"),
    (3, "Land mode"),
];
const FENCE_ACTION: &[(i32, &str)] = &[
    (0, "None"),
    (1, "Warning"),
    (2, "Hold mode"),
    (3, "Return mode"),
    (4, "Terminate"),
    (5, "Land mode"),
];
const OFFBOARD_LOSS: &[(i32, &str)] = &[
    (0, "Position mode"),
    (1, "Altitude mode"),
    (2, "Manual"),
    (3, "Return mode"),
    (4, "Land mode"),
    (5, "Hold mode"),
    (6, "Terminate"),
    (7, "Disarm"),
];
const ORBIT_YAW: &[(i32, &str)] = &[
    (0, "Front to Circle Center"),
    (1, "Hold Initial Heading"),
    (2, "Uncontrolled"),
    (3, "Hold Front Tangent to Circle"),
    (4, "RC Controlled"),
];
const RTL_TYPE: &[(i32, &str)] = &[
    (
        0,
        "Return to closest safe point (home or rally point) via direct path.",
    ),
    (
        1,
        "Return to closest safe point other than home (mission landing pattern or rally point), via direct path.",
    ),
    (
        2,
        "Return to a planned mission landing, if available, using the mission path, else return to home via the reverse mission path.",
    ),
    (
        3,
        "Return via direct path to closest destination: home, start of mission landing pattern or safe point.",
    ),
];
const FOLLOW_ALT: &[(i32, &str)] = &[
    (
        0,
        "2D Tracking: Maintain constant altitude relative to home and track XY position only",
    ),
    (
        1,
        "2D + Terrain: Maintain constant altitude relative to terrain below and track XY position",
    ),
    (
        2,
        "3D Tracking: Track target's altitude (be aware that GPS altitude bias usually makes this useless)",
    ),
];
const ON_OFF: &[(i32, &str)] = &[(0, "Disabled"), (1, "Enabled")];
const DRYDEN: &[(i32, &str)] = &[(0, "Off"), (1, "Light"), (2, "Moderate"), (3, "Severe")];
const TURB_FIELD: &[(i32, &str)] = &[
    (0, "A stream per vehicle"),
    (1, "One frozen field for the swarm"),
];

/// Every documented parameter with a fixed name.
const TABLE: &[Row] = &[
    (
        "MPC_THR_HOVER",
        "Vertical thrust required to hover",
        "Mapped to center throttle stick in Stabilized mode. Used for initialization of the hover thrust estimator.",
        "norm",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "FLW_TGT_HT",
        "Follow target height",
        "Following height above the target.",
        "m",
        "Follow target",
        1,
        &[],
    ),
    (
        "FLW_TGT_DST",
        "Distance to follow target from",
        "The distance in meters to follow the target at.",
        "m",
        "Follow target",
        1,
        &[],
    ),
    (
        "FLW_TGT_FA",
        "Follow Angle setting in degrees",
        "Angle to follow the target from. 0.0 Equals straight in front of the target's course (direction of motion) and the angle increases in clockwise direction, meaning Right-side would be 90.0 degrees while Left-side is -90.0 degrees.",
        "deg",
        "Follow target",
        1,
        &[],
    ),
    (
        "FLW_TGT_ALT_M",
        "Altitude control mode",
        "Maintain altitude or track target's altitude. When tracking the target's altitude, the follow altitude FLW_TGT_HT should be high enough to prevent terrain collisions due to GPS inaccuracies of the target.",
        "",
        "Follow target",
        0,
        FOLLOW_ALT,
    ),
    (
        "FLW_TGT_MAX_VEL",
        "Maximum tangential velocity setting for generating the follow orbit trajectory",
        "This is the maximum tangential velocity the drone will circle around the target whenever an orbit angle setpoint changes. Higher value means more aggressive follow behavior.",
        "m/s",
        "Follow target",
        1,
        &[],
    ),
    (
        "FLW_TGT_RS",
        "Responsiveness to target movement in Target Estimator",
        "Lower values increase the responsiveness to changing long lat but also ignore less noise.",
        "",
        "Follow target",
        2,
        &[],
    ),
    (
        "RTL_TYPE",
        "Return type",
        "Return mode destination and flight path (home location, rally point, mission landing pattern, reverse mission).",
        "",
        "Return Mode",
        0,
        RTL_TYPE,
    ),
    (
        "COM_RC_LOSS_T",
        "Manual control loss timeout",
        "The time in seconds without a new setpoint from RC or Joystick, after which the connection is considered lost.",
        "s",
        "Commander",
        1,
        &[],
    ),
    (
        "NAV_RCL_ACT",
        "Set RC loss failsafe mode",
        "The RC loss failsafe will only be entered after a timeout, set by COM_RC_LOSS_T in seconds.",
        "",
        "Commander",
        0,
        LINK_LOSS,
    ),
    (
        "MPC_VEL_MANUAL",
        "Maximum horizontal velocity setpoint in Position mode",
        "If velocity setpoint larger than MPC_XY_VEL_MAX is set, then the setpoint will be capped to MPC_XY_VEL_MAX.",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_MAN_TILT_MAX",
        "Maximal tilt angle in Stabilized or Altitude mode",
        "",
        "deg",
        "Multicopter Position Control",
        0,
        &[],
    ),
    (
        "MPC_MAN_Y_MAX",
        "Max manual yaw rate for Stabilized, Altitude, Position mode",
        "",
        "deg/s",
        "Multicopter Position Control",
        0,
        &[],
    ),
    (
        "MPC_HOLD_DZ",
        "Deadzone for sticks in manual piloted modes",
        "Does not apply to manual throttle and direct attitude piloting by stick.",
        "",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_XY_MAN_EXPO",
        "Manual position control stick exponential curve sensitivity",
        "The higher the value the less sensitivity the stick has around zero while still reaching the maximum value with full stick deflection. 0 Purely linear input curve, 1 Purely cubic input curve.",
        "",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_Z_MAN_EXPO",
        "Manual control stick vertical exponential curve",
        "The higher the value the less sensitivity the stick has around zero while still reaching the maximum value with full stick deflection. 0 Purely linear input curve, 1 Purely cubic input curve.",
        "",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_YAW_EXPO",
        "Manual control stick yaw rotation exponential curve",
        "The higher the value the less sensitivity the stick has around zero while still reaching the maximum value with full stick deflection. 0 Purely linear input curve, 1 Purely cubic input curve.",
        "",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_JERK_MAX",
        "Maximum horizontal and vertical jerk in Position/Altitude mode",
        "Limit the maximum jerk (acceleration change) of the vehicle. A lower value leads to smoother motions but limits agility.",
        "m/s^3",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MIS_TAKEOFF_ALT",
        "Take-off altitude",
        "This is the relative altitude the system will take off to if not otherwise specified.",
        "m",
        "Mission",
        1,
        &[],
    ),
    (
        "RTL_RETURN_ALT",
        "Return mode return altitude",
        "Default minimum altitude above destination (e.g. home, safe point, landing pattern) for return flight.",
        "m",
        "Return Mode",
        1,
        &[],
    ),
    (
        "RTL_DESCEND_ALT",
        "Return mode loiter altitude",
        "Descend to this altitude (above destination position) after return, and wait before landing.",
        "m",
        "Return Mode",
        1,
        &[],
    ),
    (
        "MPC_TKO_SPEED",
        "Takeoff climb rate",
        "",
        "m/s",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_XY_CRUISE",
        "Default horizontal velocity in autonomous modes",
        "e.g. in Missions, RTL, Goto if the waypoint does not specify differently.",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_XY_VEL_MAX",
        "Maximum horizontal velocity",
        "Absolute maximum for all velocity controlled modes. Any higher value is truncated.",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_Z_VEL_MAX_UP",
        "Maximum ascent velocity",
        "Ascent velocity in manual modes and offboard. For auto modes, see MPC_Z_V_AUTO_UP.",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_Z_VEL_MAX_DN",
        "Maximum descent velocity",
        "Descent velocity in manual modes and offboard. For auto modes, see MPC_Z_V_AUTO_DN.",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_LAND_SPEED",
        "Landing descend rate",
        "",
        "m/s",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_LAND_ALT1",
        "Altitude for 1. step of slow landing (descend)",
        "Below this altitude descending velocity gets limited to a value between MPC_Z_VEL_MAX_DN (or MPC_Z_V_AUTO_DN) and MPC_LAND_SPEED.",
        "m",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_LAND_ALT2",
        "Altitude for 2. step of slow landing (landing)",
        "Below this altitude descending velocity gets limited to MPC_LAND_SPEED.",
        "m",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "MPC_ACC_HOR",
        "Acceleration for autonomous and for manual modes",
        "When piloting manually, this parameter is only used in MPC_POS_MODE Acceleration based.",
        "m/s^2",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_ACC_UP_MAX",
        "Maximum upwards acceleration in climb rate controlled modes",
        "",
        "m/s^2",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_ACC_DOWN_MAX",
        "Maximum downwards acceleration in climb rate controlled modes",
        "",
        "m/s^2",
        "Multicopter Position Control",
        2,
        &[],
    ),
    (
        "MPC_JERK_AUTO",
        "Jerk limit in autonomous modes",
        "Limit the maximum jerk of the vehicle (how fast the acceleration can change). A lower value leads to smoother vehicle motions but also limited agility.",
        "m/s^3",
        "Multicopter Position Control",
        1,
        &[],
    ),
    (
        "NAV_ACC_RAD",
        "Acceptance Radius",
        "Default acceptance radius, overridden by acceptance radius of waypoint if set.",
        "m",
        "Mission",
        1,
        &[],
    ),
    (
        "MAV_SYS_ID",
        "MAVLink system ID",
        "Takes effect at the next reboot.",
        "",
        "MAVLink",
        0,
        &[],
    ),
    (
        "COM_OF_LOSS_T",
        "Time-out for detecting offboard loss",
        "",
        "s",
        "Commander",
        2,
        &[],
    ),
    (
        "COM_DISARM_LAND",
        "Time-out for auto disarm after landing",
        "A non-zero, positive value specifies the time-out period in seconds after which the vehicle will be automatically disarmed in case a landing situation has been detected during this period. A zero or negative value means that automatic disarming triggered by landing detection is disabled.",
        "s",
        "Commander",
        2,
        &[],
    ),
    (
        "COM_DISARM_PRFLT",
        "Time-out for auto disarm if not taking off",
        "A non-zero, positive value specifies the time in seconds, within which the vehicle is expected to take off after arming. In case the vehicle didn't takeoff within the timeout it disarms again. Set to zero to disable.",
        "s",
        "Commander",
        2,
        &[],
    ),
    (
        "SYS_FAILURE_EN",
        "Enable failure injection",
        "If enabled allows MAVLink INJECT_FAILURE commands. WARNING: the failures can easily cause crashes and are to be used with caution!",
        "",
        "System",
        0,
        ON_OFF,
    ),
    (
        "COM_RCL_EXCEPT",
        "RC loss exceptions",
        "Specify modes in which RC loss is ignored and the failsafe action not triggered (a bitmask: 0 Mission, 1 Hold, 2 Offboard).",
        "",
        "Commander",
        0,
        &[],
    ),
    (
        "COM_DL_LOSS_T",
        "GCS connection loss time threshold",
        "After this amount of seconds without datalink, the GCS connection lost mode triggers.",
        "s",
        "Commander",
        0,
        &[],
    ),
    (
        "NAV_DLL_ACT",
        "Set GCS connection loss failsafe mode",
        "The data link loss failsafe will only be entered after a timeout, set by COM_DL_LOSS_T in seconds.",
        "",
        "Commander",
        0,
        LINK_LOSS,
    ),
    (
        "COM_OBC_LOSS_T",
        "Timeout value for the onboard computer",
        "After this amount of seconds without a heartbeat from the onboard computer, its loss is reported.",
        "s",
        "Commander",
        1,
        &[],
    ),
    (
        "FMN_LDR_LOSS_T",
        "Formation leader loss time threshold",
        "After this amount of seconds without a heartbeat from the formation leader, the vehicle holds its position.",
        "s",
        "Formation",
        1,
        &[],
    ),
    (
        "FMN_LDR_LAND_T",
        "Formation leader loss landing delay",
        "Seconds of holding after the leader loss before the vehicle lands (0: hold until the leader is back).",
        "s",
        "Formation",
        1,
        &[],
    ),
    (
        "GF_MAX_HOR_DIST",
        "Max horizontal distance in meters",
        "Maximum horizontal distance in meters the vehicle can be from home before triggering a geofence action. Disabled if 0.",
        "m",
        "Geofence",
        1,
        &[],
    ),
    (
        "GF_MAX_VER_DIST",
        "Max vertical distance in meters",
        "Maximum vertical distance in meters the vehicle can be from home before triggering a geofence action. Disabled if 0.",
        "m",
        "Geofence",
        1,
        &[],
    ),
    (
        "GF_ACTION",
        "Geofence violation action",
        "Note: Setting this value to 4 enables flight termination, which will kill the vehicle on violation of the fence.",
        "",
        "Geofence",
        0,
        FENCE_ACTION,
    ),
    (
        "COM_OBL_RC_ACT",
        "Set offboard loss failsafe mode when RC is available",
        "The offboard loss failsafe will only be entered after a timeout, set by COM_OF_LOSS_T in seconds.",
        "",
        "Commander",
        0,
        OFFBOARD_LOSS,
    ),
    (
        "MC_ORBIT_RAD_MAX",
        "Maximum radius of orbit",
        "",
        "m",
        "Flight Task Orbit",
        1,
        &[],
    ),
    (
        "MC_ORBIT_YAW_MOD",
        "Yaw behaviour during orbit flight",
        "",
        "",
        "Flight Task Orbit",
        0,
        ORBIT_YAW,
    ),
    (
        "SIM_WIND_N",
        "Steady wind, north",
        "The mean wind the simulated vehicle flies in, towards north.",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_WIND_E",
        "Steady wind, east",
        "The mean wind the simulated vehicle flies in, towards east.",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_WIND_D",
        "Steady wind, down",
        "The mean wind the simulated vehicle flies in, downwards.",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_GUST_N",
        "Gust peak, north",
        "The peak of the next 1 - cos gust (fired by SIM_GUST_FIRE).",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_GUST_E",
        "Gust peak, east",
        "The peak of the next 1 - cos gust (fired by SIM_GUST_FIRE).",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_GUST_D",
        "Gust peak, down",
        "The peak of the next 1 - cos gust (fired by SIM_GUST_FIRE).",
        "m/s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_GUST_DUR",
        "Gust duration",
        "How long the next 1 - cos gust lasts.",
        "s",
        "Simulation",
        1,
        &[],
    ),
    (
        "SIM_GUST_FIRE",
        "Fire a gust",
        "A counter: every new value fires one gust of SIM_GUST_N/E/D lasting SIM_GUST_DUR.",
        "",
        "Simulation",
        0,
        &[],
    ),
    (
        "SIM_DRYDEN",
        "Dryden turbulence",
        "The intensity of the simulated Dryden turbulence.",
        "",
        "Simulation",
        0,
        DRYDEN,
    ),
    (
        "SIM_TURB_FIELD",
        "Turbulence field",
        "Whether every vehicle meets turbulence of its own, or the swarm shares one frozen field.",
        "",
        "Simulation",
        0,
        TURB_FIELD,
    ),
];

fn tuning(name: &str) -> Option<ParamDoc> {
    let rest = name.strip_prefix("SMDO_")?;
    let (lp, q) = rest.rsplit_once('_')?;
    let lp = match lp {
        "XY" => "horizontal translation",
        "Z" => "vertical translation",
        "TILT" => "tilt",
        "YAW" => "yaw",
        "ROT" => "rotor speed",
        _ => return None,
    };
    let (short, long, units, decimals) = match q {
        "TS" => (
            format!("SMDO {lp} loop: settling time"),
            "The 2 % settling time of the loop; setting it moves the reaching gain (_K) too.",
            "s",
            3,
        ),
        "K" => (
            format!("SMDO {lp} loop: reaching gain"),
            "The gain K of the sliding surface's reaching law ds/dt = -K s; setting it moves the settling time (_TS) too.",
            "1/s",
            3,
        ),
        "RHO" => (
            format!("SMDO {lp} loop: observer switching gain"),
            "The sliding-mode disturbance observer's switching gain.",
            "",
            3,
        ),
        "BETA" => (
            format!("SMDO {lp} loop: observer boundary-layer slope"),
            "The slope of the observer's boundary layer (its saturated sign function).",
            "1/s",
            3,
        ),
        "TAU" => (
            format!("SMDO {lp} loop: observer low-pass time constant"),
            "The time constant of the low-pass filter on the observer's estimate.",
            "s",
            4,
        ),
        _ => return None,
    };
    Some(ParamDoc {
        short,
        long: long.into(),
        units: units.into(),
        group: "SMDO Tuning".into(),
        decimals,
        values: Vec::new(),
    })
}

/// The description of the parameter named `name`, if it has one.
pub fn param_doc(name: &str) -> Option<ParamDoc> {
    if let Some(d) = tuning(name) {
        return Some(d);
    }
    let &(_, short, long, units, group, decimals, values) = TABLE.iter().find(|r| r.0 == name)?;
    Some(ParamDoc {
        short: short.into(),
        long: long.into(),
        units: units.into(),
        group: group.into(),
        decimals,
        values: values.iter().map(|&(v, n)| (v, n.to_string())).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::settings::own_params;
    use crate::vehicle::tuning_param_names;

    #[test]
    fn every_parameter_of_the_vehicle_is_described() {
        let names = own_params(1, 0.5)
            .into_iter()
            .map(|p| p.name)
            .chain(tuning_param_names());
        for n in names {
            let d = param_doc(&n).unwrap_or_else(|| panic!("{n}: no description in param_docs"));
            assert!(!d.short.is_empty() && !d.group.is_empty(), "{n}");
        }
        assert_eq!(param_doc("SMDO_Z_TS").unwrap().units, "s");
        assert_eq!(param_doc("NAV_DLL_ACT").unwrap().values.len(), 4);
        assert!(param_doc("NO_SUCH").is_none());
    }
}
