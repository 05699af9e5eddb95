//! The vehicle's own parameters (PX4 names and PX4-like defaults, scaled to the X-4) and the
//! typed copy of them the flight logic reads every tick.
//!
//! The automatic-flight speeds, accelerations and altitudes (MPC_*, RTL_*, MIS_TAKEOFF_ALT)
//! carry PX4's defaults: the chapter's X-4 flies every one of them (thrust-to-weight 2.3,
//! 27° of tilt, little drag). Their ranges stop where it would not: a horizontal acceleration
//! needs tilt (g·tan 27° ≈ 5 m/s² with nothing left for drag or the wind), so MPC_ACC_HOR
//! stops at 4 m/s² where PX4 allows 15; the README's table gives each figure and why.

use super::battery::{BatterySettings, LowBatteryAction};
use super::follow_target::{FollowAltitude, FollowConfig, FollowLimits};
use super::leg::LegLimits;
use super::manual::{AcroRates, AttitudeLimits, ManualLimits, ThrottleCurve};
use super::orbit::{OrbitSettings, OrbitYaw};
use super::params::{ParamDef, Params};

/// Typed values of the vehicle's own parameters, refreshed whenever one is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// MIS_TAKEOFF_ALT: take-off altitude above home, m.
    pub takeoff_alt: f64,
    /// RTL_RETURN_ALT: altitude above home at which RTL flies back, m.
    pub rtl_alt: f64,
    /// RTL_TYPE: where RTL goes (0 and 3 the closest of home and the rally points, 1 the
    /// closest rally point, 2 home).
    pub rtl_type: i64,
    /// RTL_DESCEND_ALT: altitude above home RTL descends to over home before it lands, m.
    pub rtl_descend_alt: f64,
    /// MPC_TKO_SPEED: climb speed of a take-off, m/s.
    pub takeoff_speed: f64,
    /// MPC_XY_CRUISE: horizontal speed of automatic legs, m/s.
    pub cruise: f64,
    /// MPC_XY_VEL_MAX: fastest horizontal speed a mission, a reposition or DO_CHANGE_SPEED
    /// may ask for; faster requests are clamped to it, m/s.
    pub xy_vel_max: f64,
    /// MPC_Z_VEL_MAX_UP: climb speed of automatic legs, m/s.
    pub climb: f64,
    /// MPC_Z_VEL_MAX_DN: descent speed of automatic legs (and of a landing above
    /// MPC_LAND_ALT1), m/s.
    pub descent: f64,
    /// MPC_LAND_SPEED: descent speed when landing below MPC_LAND_ALT2, m/s.
    pub land_speed: f64,
    /// MPC_LAND_ALT1: above this height over home a landing descends at MPC_Z_VEL_MAX_DN, m.
    pub land_alt1: f64,
    /// MPC_LAND_ALT2: below this height over home a landing descends at MPC_LAND_SPEED, m
    /// (between the two the speed is interpolated, as in PX4).
    pub land_alt2: f64,
    /// MPC_ACC_HOR: horizontal acceleration of automatic legs, m/s².
    pub acc_hor: f64,
    /// MPC_ACC_UP_MAX: upward acceleration of automatic legs, m/s².
    pub acc_up: f64,
    /// MPC_ACC_DOWN_MAX: downward acceleration of automatic legs, m/s².
    pub acc_down: f64,
    /// MPC_JERK_AUTO: jerk of automatic legs, m/s³.
    pub jerk: f64,
    /// NAV_ACC_RAD: distance at which a waypoint counts as reached, m.
    pub acceptance: f64,
    /// COM_POS_FS_DELAY: the GNSS-aided position older than this is lost, s.
    pub pos_fs_delay: f64,
    /// COM_POSCTL_NAVL: Position mode without a position lands (1) rather than falling back
    /// to Altitude (0, PX4's default).
    pub posctl_navl_land: bool,
    /// COM_OF_LOSS_T: offboard setpoints older than this end offboard, s.
    pub offboard_loss: f64,
    /// COM_DISARM_LAND: disarm this long after touchdown, s (negative: never).
    pub disarm_land: f64,
    /// COM_DISARM_PRFLT (PX4's name; "COM_DISARM_PRELAND" would not fit MAVLink's 16-character
    /// parameter ids): disarm if armed this long without taking off, s (0: never).
    pub disarm_preland: f64,
    /// SYS_FAILURE_EN: MAV_CMD_INJECT_FAILURE is honoured.
    pub failure_injection: bool,
    /// MAV_SYS_ID: the system id to use after the next reboot.
    pub system_id: u8,
    /// COM_DL_LOSS_T: ground-station heartbeats silent this long is a data-link loss, s.
    pub dl_loss: f64,
    /// NAV_DLL_ACT: what a data-link loss does (see [`super::failsafe::LinkLossAction`]).
    pub dll_action: f64,
    /// COM_OBC_LOSS_T: onboard-controller heartbeats silent this long is reported, s.
    pub companion_loss: f64,
    /// FMN_LDR_LOSS_T: formation-leader heartbeats silent this long is a leader loss, s.
    pub leader_loss: f64,
    /// FMN_LDR_LAND_T: how long a follower holds after losing its leader before it lands, s.
    pub leader_land: f64,
    /// GF_MAX_HOR_DIST: horizontal distance from home the fence allows, m (0: no limit).
    pub fence_horizontal: f64,
    /// GF_MAX_VER_DIST: height above home the fence allows, m (0: no limit).
    pub fence_vertical: f64,
    /// GF_ACTION: what a fence breach does (see [`super::geofence::FenceAction`]).
    pub fence_action: f64,
    /// MC_ORBIT_RAD_MAX and MC_ORBIT_YAW_MOD.
    pub orbit: OrbitSettings,
    /// MPC_VEL_MANUAL: horizontal speed of a full stick in Position mode, m/s.
    pub vel_manual: f64,
    /// MPC_MAN_TILT_MAX: tilt of a full stick in Altitude mode, and the horizontal
    /// acceleration limit g·tan of it in both stick modes, deg.
    pub man_tilt_max: f64,
    /// MPC_MAN_Y_MAX: heading rate of a full yaw stick, deg/s.
    pub man_yaw_max: f64,
    /// MPC_HOLD_DZ: stick deadzone around the centre.
    pub hold_dz: f64,
    /// MPC_XY_MAN_EXPO, MPC_Z_MAN_EXPO, MPC_YAW_EXPO: the sticks' cubic curves.
    pub expo_xy: f64,
    /// See `expo_xy`.
    pub expo_z: f64,
    /// See `expo_xy`.
    pub expo_yaw: f64,
    /// MPC_JERK_MAX: jerk of the stick modes' horizontal acceleration, m/s³.
    pub jerk_max: f64,
    /// COM_RC_LOSS_T: MANUAL_CONTROL silent this long is a manual-control loss, s.
    pub rc_loss: f64,
    /// NAV_RCL_ACT: what a manual-control loss does (NAV_DLL_ACT's numbers).
    pub rcl_action: f64,
    /// COM_RCL_EXCEPT: modes in which a manual-control loss does nothing (bit 0 Mission,
    /// bit 1 Hold, bit 2 Offboard).
    pub rcl_except: u32,
    /// MPC_THR_HOVER: the normalised thrust that holds the weight level, 0..1.
    pub thr_hover: f64,
    /// MPC_THR_CURVE: the throttle curve of Stabilized and Manual (0 rescaled to hover at
    /// the centre, 1 linear).
    pub thr_curve: i64,
    /// MPC_MANTHR_MIN: the collective of the throttle stick at the bottom, normalised.
    pub manthr_min: f64,
    /// MPC_THR_MAX: the collective of the throttle stick at the top, normalised.
    pub thr_max: f64,
    /// MC_ACRO_R_MAX, MC_ACRO_P_MAX, MC_ACRO_Y_MAX: Acro's full-stick rates, deg/s.
    pub acro_max: [f64; 3],
    /// MC_ACRO_EXPO, MC_ACRO_EXPO_Y: Acro's stick curves.
    pub acro_expo: [f64; 2],
    /// MC_ACRO_SUPEXPO, MC_ACRO_SUPEXPOY: Acro's super-expo factors.
    pub acro_superexpo: [f64; 2],
    /// FLW_TGT_*: how Follow Target follows.
    pub follow: FollowConfig,
    /// The flight pack (BAT1_*), its warning levels (BAT_*_THR) and COM_LOW_BAT_ACT.
    pub battery: BatterySettings,
}

/// The vehicle's own parameter definitions with their defaults, for system id `sysid` and
/// an airframe that hovers at normalised thrust `hover` (see [`crate::control::hover_thrust`]).
pub fn own_params(sysid: u8, hover: f64) -> Vec<ParamDef> {
    vec![
        // automatic flight: PX4's names and defaults; the ranges are PX4's except where the
        // X-4 cannot fly PX4's top (see the module's doc comment)
        ParamDef::real("MIS_TAKEOFF_ALT", 2.5, 0.5, 80.0),
        ParamDef::real("RTL_RETURN_ALT", 60.0, 1.0, 150.0),
        ParamDef::real("RTL_DESCEND_ALT", 30.0, 2.0, 100.0),
        // rally.rs: PX4 v1.15's four return types (0: closest of home and rally points)
        ParamDef::int("RTL_TYPE", 0, 0, 3),
        ParamDef::real("MPC_TKO_SPEED", 1.5, 1.0, 5.0),
        ParamDef::real("MPC_XY_CRUISE", 5.0, 3.0, 20.0),
        ParamDef::real("MPC_XY_VEL_MAX", 12.0, 1.0, 20.0),
        ParamDef::real("MPC_Z_VEL_MAX_UP", 3.0, 0.5, 8.0),
        ParamDef::real("MPC_Z_VEL_MAX_DN", 1.5, 0.5, 4.0),
        ParamDef::real("MPC_LAND_SPEED", 0.7, 0.6, 4.0),
        ParamDef::real("MPC_LAND_ALT1", 10.0, 0.0, 122.0),
        ParamDef::real("MPC_LAND_ALT2", 5.0, 0.0, 122.0),
        // PX4 allows 15 m/s²: the X-4's 27° of tilt gives at most 5, none left for drag
        ParamDef::real("MPC_ACC_HOR", 3.0, 2.0, 4.0),
        // PX4 allows 15 m/s²: 8 up is 1.8 g of the X-4's 2.3, the rest kept for attitude;
        // 8 down leaves the rotors above a tenth of hover thrust
        ParamDef::real("MPC_ACC_UP_MAX", 4.0, 1.0, 8.0),
        ParamDef::real("MPC_ACC_DOWN_MAX", 3.0, 1.0, 8.0),
        ParamDef::real("MPC_JERK_AUTO", 4.0, 1.0, 80.0),
        ParamDef::real("NAV_ACC_RAD", 0.5, 0.05, 10.0),
        ParamDef::int("MAV_SYS_ID", sysid.into(), 1, 254),
        ParamDef::real("COM_OF_LOSS_T", 1.0, 0.1, 60.0),
        ParamDef::real("COM_DISARM_LAND", 2.0, -1.0, 20.0),
        ParamDef::real("COM_DISARM_PRFLT", 10.0, 0.0, 60.0),
        ParamDef::int("SYS_FAILURE_EN", 0, 0, 1),
        // manual-control loss (failsafe.rs): PX4's names and defaults; NAV_RCL_ACT stops at
        // 3 (Land), the last action this vehicle flies; COM_RCL_EXCEPT's bits 0-2 are read
        ParamDef::int("COM_RCL_EXCEPT", 4, 0, 31),
        ParamDef::real("COM_RC_LOSS_T", 0.5, 0.0, 35.0),
        ParamDef::int("NAV_RCL_ACT", 2, 0, 3),
        // stick modes (manual/): PX4's names, defaults and ranges, but for the tilt: PX4's
        // 35 degrees is beyond the X-4's 24.5-degree tilt cone, 20 leaves its position loop
        // room (g·tan 20° = 3.6 m/s²)
        ParamDef::real("MPC_VEL_MANUAL", 10.0, 3.0, 20.0),
        ParamDef::real("MPC_MAN_TILT_MAX", 20.0, 1.0, 24.0),
        ParamDef::real("MPC_MAN_Y_MAX", 150.0, 0.0, 400.0),
        ParamDef::real("MPC_HOLD_DZ", 0.1, 0.0, 1.0),
        ParamDef::real("MPC_XY_MAN_EXPO", 0.6, 0.0, 1.0),
        ParamDef::real("MPC_Z_MAN_EXPO", 0.6, 0.0, 1.0),
        ParamDef::real("MPC_YAW_EXPO", 0.6, 0.0, 1.0),
        ParamDef::real("MPC_JERK_MAX", 8.0, 0.5, 500.0),
        // manual throttle (Stabilized, Manual, Acro): PX4's names, defaults and ranges
        ParamDef::int("MPC_THR_CURVE", 0, 0, 1),
        ParamDef::real("MPC_MANTHR_MIN", 0.08, 0.0, 1.0),
        ParamDef::real("MPC_THR_MAX", 1.0, 0.0, 1.0),
        // Acro: PX4's names, curves and ranges but for the rates: PX4's 720 deg/s (540 yaw)
        // are beyond the X-4's attitude reference (104 deg/s of roll and pitch, 34 deg/s of
        // yaw, its yaw authority 28 times weaker), which would cap them unannounced
        ParamDef::real("MC_ACRO_R_MAX", 100.0, 0.0, 100.0),
        ParamDef::real("MC_ACRO_P_MAX", 100.0, 0.0, 100.0),
        ParamDef::real("MC_ACRO_Y_MAX", 30.0, 0.0, 30.0),
        ParamDef::real("MC_ACRO_EXPO", 0.69, 0.0, 1.0),
        ParamDef::real("MC_ACRO_EXPO_Y", 0.69, 0.0, 1.0),
        ParamDef::real("MC_ACRO_SUPEXPO", 0.7, 0.0, 0.95),
        ParamDef::real("MC_ACRO_SUPEXPOY", 0.7, 0.0, 0.95),
        // link-loss failsafes (failsafe.rs): PX4's names, defaults and ranges; NAV_DLL_ACT
        // stops at 3 (Land), the last action this vehicle flies
        ParamDef::real("COM_DL_LOSS_T", 10.0, 5.0, 300.0),
        ParamDef::int("NAV_DLL_ACT", 0, 0, 3),
        ParamDef::real("COM_OBC_LOSS_T", 5.0, 1.0, 60.0),
        // position loss (sensor_watch.rs): PX4's names, defaults and ranges
        ParamDef::int("COM_POS_FS_DELAY", 1, 1, 100),
        ParamDef::int("COM_POSCTL_NAVL", 0, 0, 1),
        // formation-leader loss: this project's own (no PX4 equivalent)
        ParamDef::real("FMN_LDR_LOSS_T", 3.0, 1.0, 60.0),
        ParamDef::real("FMN_LDR_LAND_T", 10.0, 0.0, 300.0),
        // geofence (geofence.rs): PX4's names and ranges, disabled by 0 as in PX4
        ParamDef::real("GF_MAX_HOR_DIST", 0.0, 0.0, 10_000.0),
        ParamDef::real("GF_MAX_VER_DIST", 0.0, 0.0, 10_000.0),
        ParamDef::int("GF_ACTION", 2, 0, 5),
        ParamDef::int("COM_OBL_RC_ACT", 0, 0, 7),
        // Orbit (orbit.rs): PX4's names, defaults and ranges
        ParamDef::real("MC_ORBIT_RAD_MAX", 1000.0, 1.0, 10_000.0),
        ParamDef::int("MC_ORBIT_YAW_MOD", 0, 0, 4),
        // PX4's name and range; its default (0.5) is a guess a hover-thrust estimator
        // corrects in flight, here it is what the rotor model gives: (Ω_hover / Ω_max)²
        ParamDef::real("MPC_THR_HOVER", hover, 0.1, 0.8),
        // Follow Target (follow_target.rs): PX4's names, defaults and ranges (where PX4 sets
        // no top, 1000 m)
        ParamDef::real("FLW_TGT_HT", 8.0, 8.0, 1000.0),
        ParamDef::real("FLW_TGT_DST", 8.0, 1.0, 1000.0),
        ParamDef::real("FLW_TGT_FA", 180.0, -180.0, 180.0),
        ParamDef::int("FLW_TGT_ALT_M", 0, 0, 2),
        ParamDef::real("FLW_TGT_MAX_VEL", 5.0, 0.0, 20.0),
        ParamDef::real("FLW_TGT_RS", 0.1, 0.0, 1.0),
        // the flight pack (battery.rs): PX4's names, ranges and defaults except the pack's
        // own, the simulated X-4's 6S 10 A·h LiPo: its cells read 3.5 V at about 4 % left
        // (PX4's 3.6 V would read it empty at 8 %, below BAT_CRIT_THR's 7 % of charge)
        ParamDef::int("BAT1_N_CELLS", 6, 1, 50),
        ParamDef::real("BAT1_V_CHARGED", 4.05, 3.0, 5.0),
        ParamDef::real("BAT1_V_EMPTY", 3.5, 2.5, 4.5),
        ParamDef::real("BAT1_CAPACITY", 10_000.0, -1.0, 100_000.0),
        ParamDef::real("BAT1_R_INTERNAL", 0.005, -1.0, 0.2),
        ParamDef::real("BAT_LOW_THR", 0.15, 0.12, 0.5),
        ParamDef::real("BAT_CRIT_THR", 0.07, 0.05, 0.25),
        ParamDef::real("BAT_EMERGEN_THR", 0.05, 0.03, 0.1),
        ParamDef::int("COM_LOW_BAT_ACT", 0, 0, 3),
    ]
}

impl Settings {
    /// The limits of an automatic leg flown at horizontal speed `speed_xy` (m/s).
    pub fn leg_limits(&self, speed_xy: f64) -> LegLimits {
        LegLimits {
            speed_xy,
            speed_up: self.climb,
            speed_down: self.descent,
            accel_xy: self.acc_hor,
            accel_up: self.acc_up,
            accel_down: self.acc_down,
            jerk: self.jerk,
        }
    }

    /// The limits of a take-off climb: MPC_TKO_SPEED up, the rest as any leg.
    pub fn takeoff_limits(&self) -> LegLimits {
        LegLimits {
            speed_up: self.takeoff_speed,
            ..self.leg_limits(self.cruise)
        }
    }

    /// The stick modes' limits (`gravity` in m/s², `ground` the world z of the ground, m).
    pub(super) fn manual_limits(&self, gravity: f64, ground: f64) -> ManualLimits {
        ManualLimits {
            vel_manual: self.vel_manual,
            acc_hor: self.acc_hor,
            jerk_max: self.jerk_max,
            tilt_max: self.man_tilt_max.to_radians(),
            climb: self.climb,
            descent: self.descent,
            acc_up: self.acc_up,
            acc_down: self.acc_down,
            yaw_rate_max: self.man_yaw_max.to_radians(),
            deadzone: self.hold_dz,
            expo_xy: self.expo_xy,
            expo_z: self.expo_z,
            expo_yaw: self.expo_yaw,
            gravity,
            ground,
        }
    }

    /// The attitude stick modes' limits (Stabilized, Manual, Acro).
    pub(super) fn attitude_limits(&self) -> AttitudeLimits {
        AttitudeLimits {
            tilt_max: self.man_tilt_max.to_radians(),
            yaw_rate_max: self.man_yaw_max.to_radians(),
            throttle: ThrottleCurve {
                curve: self.thr_curve,
                min: self.manthr_min,
                hover: self.thr_hover,
                max: self.thr_max,
            },
            acro: AcroRates {
                max: nalgebra::Vector3::from(self.acro_max).map(f64::to_radians),
                expo: self.acro_expo[0],
                expo_yaw: self.acro_expo[1],
                superexpo: self.acro_superexpo[0],
                superexpo_yaw: self.acro_superexpo[1],
            },
        }
    }

    /// How Follow Target's reference may close on the follow point.
    pub fn follow_limits(&self) -> FollowLimits {
        FollowLimits {
            speed_xy: self.cruise,
            speed_up: self.climb,
            speed_down: self.descent,
            accel_xy: self.acc_hor,
            accel_z: self.acc_up.min(self.acc_down),
            jerk: self.jerk,
        }
    }

    /// The typed view of `params`.
    pub fn from_params(p: &Params) -> Self {
        let v = |n: &str, default: f64| {
            let x = p.value(n);
            if x.is_finite() { x } else { default }
        };
        Settings {
            takeoff_alt: v("MIS_TAKEOFF_ALT", 2.5),
            rtl_alt: v("RTL_RETURN_ALT", 60.0),
            rtl_descend_alt: v("RTL_DESCEND_ALT", 30.0),
            rtl_type: v("RTL_TYPE", 0.0) as i64,
            takeoff_speed: v("MPC_TKO_SPEED", 1.5),
            cruise: v("MPC_XY_CRUISE", 5.0),
            xy_vel_max: v("MPC_XY_VEL_MAX", 12.0),
            climb: v("MPC_Z_VEL_MAX_UP", 3.0),
            descent: v("MPC_Z_VEL_MAX_DN", 1.5),
            land_speed: v("MPC_LAND_SPEED", 0.7),
            land_alt1: v("MPC_LAND_ALT1", 10.0),
            land_alt2: v("MPC_LAND_ALT2", 5.0),
            acc_hor: v("MPC_ACC_HOR", 3.0),
            acc_up: v("MPC_ACC_UP_MAX", 4.0),
            acc_down: v("MPC_ACC_DOWN_MAX", 3.0),
            jerk: v("MPC_JERK_AUTO", 4.0),
            acceptance: v("NAV_ACC_RAD", 0.5),
            offboard_loss: v("COM_OF_LOSS_T", 1.0),
            disarm_land: v("COM_DISARM_LAND", 2.0),
            disarm_preland: v("COM_DISARM_PRFLT", 10.0),
            failure_injection: v("SYS_FAILURE_EN", 0.0) >= 1.0,
            system_id: v("MAV_SYS_ID", 1.0).clamp(1.0, 254.0) as u8,
            dl_loss: v("COM_DL_LOSS_T", 10.0),
            dll_action: v("NAV_DLL_ACT", 0.0),
            companion_loss: v("COM_OBC_LOSS_T", 5.0),
            pos_fs_delay: v("COM_POS_FS_DELAY", 1.0),
            posctl_navl_land: v("COM_POSCTL_NAVL", 0.0) >= 1.0,
            leader_loss: v("FMN_LDR_LOSS_T", 3.0),
            leader_land: v("FMN_LDR_LAND_T", 10.0),
            fence_horizontal: v("GF_MAX_HOR_DIST", 0.0),
            fence_vertical: v("GF_MAX_VER_DIST", 0.0),
            fence_action: v("GF_ACTION", 2.0),
            battery: BatterySettings {
                cells: v("BAT1_N_CELLS", 6.0).max(1.0) as u32,
                v_charged: v("BAT1_V_CHARGED", 4.05),
                v_empty: v("BAT1_V_EMPTY", 3.5),
                capacity_mah: v("BAT1_CAPACITY", 10_000.0),
                cell_resistance: v("BAT1_R_INTERNAL", 0.005),
                low: v("BAT_LOW_THR", 0.15),
                critical: v("BAT_CRIT_THR", 0.07),
                emergency: v("BAT_EMERGEN_THR", 0.05),
                action: LowBatteryAction::from_param(v("COM_LOW_BAT_ACT", 0.0)),
            },
            orbit: OrbitSettings {
                radius_max: v("MC_ORBIT_RAD_MAX", 1000.0),
                yaw: OrbitYaw::from_mav(v("MC_ORBIT_YAW_MOD", 0.0))
                    .unwrap_or(OrbitYaw::FrontToCenter),
            },
            vel_manual: v("MPC_VEL_MANUAL", 10.0),
            man_tilt_max: v("MPC_MAN_TILT_MAX", 20.0),
            man_yaw_max: v("MPC_MAN_Y_MAX", 150.0),
            hold_dz: v("MPC_HOLD_DZ", 0.1),
            expo_xy: v("MPC_XY_MAN_EXPO", 0.6),
            expo_z: v("MPC_Z_MAN_EXPO", 0.6),
            expo_yaw: v("MPC_YAW_EXPO", 0.6),
            jerk_max: v("MPC_JERK_MAX", 8.0),
            rc_loss: v("COM_RC_LOSS_T", 0.5),
            rcl_action: v("NAV_RCL_ACT", 2.0),
            rcl_except: v("COM_RCL_EXCEPT", 4.0).clamp(0.0, 31.0) as u32,
            thr_hover: v("MPC_THR_HOVER", 0.5),
            thr_curve: v("MPC_THR_CURVE", 0.0) as i64,
            manthr_min: v("MPC_MANTHR_MIN", 0.08),
            thr_max: v("MPC_THR_MAX", 1.0),
            acro_max: [
                v("MC_ACRO_R_MAX", 100.0),
                v("MC_ACRO_P_MAX", 100.0),
                v("MC_ACRO_Y_MAX", 30.0),
            ],
            acro_expo: [v("MC_ACRO_EXPO", 0.69), v("MC_ACRO_EXPO_Y", 0.69)],
            acro_superexpo: [v("MC_ACRO_SUPEXPO", 0.7), v("MC_ACRO_SUPEXPOY", 0.7)],
            follow: FollowConfig {
                distance: v("FLW_TGT_DST", 8.0),
                height: v("FLW_TGT_HT", 8.0),
                angle: v("FLW_TGT_FA", 180.0).to_radians(),
                altitude: FollowAltitude::from_param(v("FLW_TGT_ALT_M", 0.0)),
                max_tangential: v("FLW_TGT_MAX_VEL", 5.0),
                responsiveness: v("FLW_TGT_RS", 0.1),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Tuning;

    #[test]
    fn every_name_fits_a_mavlink_param_id_and_defaults_read_back() {
        for p in own_params(7, 0.44) {
            assert!(
                p.name.len() <= 16,
                "{} is longer than 16 characters",
                p.name
            );
        }
        let s = Settings::from_params(&Params::new(
            own_params(7, 0.44),
            Tuning::default(),
            Vec::new(),
        ));
        assert!((s.thr_hover - 0.44).abs() < 1e-6);
        assert_eq!(s.system_id, 7);
        assert_eq!((s.takeoff_alt, s.disarm_preland), (2.5, 10.0));
        assert!(!s.failure_injection);
    }
}
