//! The names of the values of the enumerated parameters, as PX4's parameter files give
//! them.

pub(super) const LINK_LOSS: &[(i32, &str)] = &[
    (0, "Disabled"),
    (1, "Hold mode"),
    (2, "Return mode"),
    (3, "Land mode"),
];
pub(super) const POSCTL_NAVL: &[(i32, &str)] = &[(0, "Altitude mode"), (1, "Land mode (descend)")];
pub(super) const LOW_BATTERY: &[(i32, &str)] = &[
    (0, "Warning"),
    (1, "Return mode"),
    (2, "Land mode"),
    (3, "Return at critical level, land at emergency level"),
];
pub(super) const FENCE_ACTION: &[(i32, &str)] = &[
    (0, "None"),
    (1, "Warning"),
    (2, "Hold mode"),
    (3, "Return mode"),
    (4, "Terminate"),
    (5, "Land mode"),
];
pub(super) const OFFBOARD_LOSS: &[(i32, &str)] = &[
    (0, "Position mode"),
    (1, "Altitude mode"),
    (2, "Manual"),
    (3, "Return mode"),
    (4, "Land mode"),
    (5, "Hold mode"),
    (6, "Terminate"),
    (7, "Disarm"),
];
pub(super) const ORBIT_YAW: &[(i32, &str)] = &[
    (0, "Front to Circle Center"),
    (1, "Hold Initial Heading"),
    (2, "Uncontrolled"),
    (3, "Hold Front Tangent to Circle"),
    (4, "RC Controlled"),
];
pub(super) const RTL_TYPE: &[(i32, &str)] = &[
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
pub(super) const FOLLOW_ALT: &[(i32, &str)] = &[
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
pub(super) const THR_CURVE: &[(i32, &str)] = &[(0, "Rescale to hover thrust"), (1, "No Rescale")];
pub(super) const ON_OFF: &[(i32, &str)] = &[(0, "Disabled"), (1, "Enabled")];
pub(super) const DRYDEN: &[(i32, &str)] =
    &[(0, "Off"), (1, "Light"), (2, "Moderate"), (3, "Severe")];
pub(super) const SDLOG_MODE: &[(i32, &str)] = &[
    (-1, "disabled"),
    (0, "when armed until disarm (default)"),
    (1, "from boot until disarm"),
    (2, "from boot until shutdown"),
];
pub(super) const TURB_FIELD: &[(i32, &str)] = &[
    (0, "A stream per vehicle"),
    (1, "One frozen field for the swarm"),
];
