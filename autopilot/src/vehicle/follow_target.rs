//! Follow Target mode (PX4's AUTO.FOLLOW_TARGET), flown as PX4's follow-target flight task
//! flies it: a ground station streams FOLLOW_TARGET fixes of a target (a phone, a tracker),
//! the vehicle estimates where the target is and how it moves, and keeps FLW_TGT_DST metres
//! from it, FLW_TGT_HT above home, at FLW_TGT_FA degrees from the target's course (0 in
//! front, 90 on its right, 180 behind), facing it.
//!
//! The chain is PX4's:
//! - an alpha-beta-gamma estimator of the target's position, velocity and acceleration whose
//!   gains come from FLW_TGT_RS (lower: more responsive, less smoothing), fusing a position at
//!   most every 0.5 s and a velocity at most every 0.1 s, predicting in between, and after
//!   3 s without a fix keeping the last position but no longer moving it;
//! - a second-order filter on that estimate (1 rad/s, damping 0.71) so the setpoints the
//!   vehicle flies are kinematically smooth;
//! - the target's course, taken from the filtered velocity only while the target moves at
//!   1 m/s or more (a slower target's heading is noise: the last course is kept);
//! - the angle round the target where the vehicle belongs, course + FLW_TGT_FA, reached at
//!   a tangential speed of at most FLW_TGT_MAX_VEL and 2 m/s² along the circle, so a turn of
//!   the target or a new follow angle swings the vehicle round it rather than across it;
//! - the height: FLW_TGT_HT above home (FLW_TGT_ALT_M 0; 1, above the terrain, is the same
//!   here, the ground being flat at home's height), or above the target's own altitude (2).
//!   While the vehicle is 3 m or more off that height it only climbs or descends.
//!
//! Where PX4 hands the follow point straight to its position controller, the vehicle here
//! flies a reference that closes on it at no more than MPC_XY_CRUISE (and MPC_Z_VEL_MAX_UP /
//! _DN) and MPC_ACC_HOR, the follow point's own velocity fed forward: on entry far from the
//! follow point it flies there as a leg would, then tracks it without lag. PX4 also starts the
//! angle round the target at north; here it starts at the vehicle's own bearing from the
//! target, so the vehicle never crosses over the target to reach its side.

use crate::control::Setpoint;
use crate::control::geometry::wrap_pi;
use crate::hal::TimeUs;
use nalgebra::{Vector2, Vector3};

/// A target not heard from for this long is stale: its estimate stops moving, s (PX4's).
pub const STALE_AFTER: f64 = 3.0;
/// Least time between two position fusions, s (PX4's: a phone's GPS repeats itself).
const POS_FUSION_MIN: f64 = 0.5;
/// Least time between two velocity fusions, s (PX4's).
const VEL_FUSION_MIN: f64 = 0.1;
/// The estimated acceleration is kept below this, m/s² (PX4's 2 g).
const ACCEL_SATURATION: f64 = 20.0;
/// Natural frequency of the filter on the estimate, rad/s (PX4's).
const FILTER_FREQUENCY: f64 = 1.0;
/// Damping ratio of that filter (PX4's 0.7071).
const FILTER_DAMPING: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// Below this speed the target's course is not updated, m/s (PX4's).
const COURSE_DEADZONE: f64 = 1.0;
/// Acceleration along the circle when swinging round the target, m/s² (PX4's).
const ORBIT_ACCEL: f64 = 2.0;
/// Farther than this off the follow height, the vehicle only climbs or descends, m (PX4's).
const ALT_ACCEPTANCE: f64 = 3.0;
/// Closer than this to the target, the heading is kept, m (PX4's).
const YAW_MIN_DISTANCE: f64 = 1.0;
/// Natural frequency of the reference's tracking of the follow point, rad/s (critically
/// damped): a gap closes within a few seconds, and the acceleration it asks for is continuous.
const TRACK_FREQUENCY: f64 = 1.0;
/// Below this remaining angle the swing round the target slows linearly, 1/s: the swing
/// settles on its angle instead of chattering about it.
const SWING_GAIN: f64 = 1.0;

/// FLW_TGT_ALT_M: which altitude the vehicle keeps its follow height above.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FollowAltitude {
    /// 0: home's altitude (the target is assumed to walk at home's height).
    Home,
    /// 1: the terrain below (flat at home's height here, so as 0).
    Terrain,
    /// 2: the target's own altitude from its fixes (3D tracking).
    Target,
}

impl FollowAltitude {
    /// The mode FLW_TGT_ALT_M `v` names (PX4 treats anything else as 0).
    pub fn from_param(v: f64) -> FollowAltitude {
        match v {
            1.0 => FollowAltitude::Terrain,
            2.0 => FollowAltitude::Target,
            _ => FollowAltitude::Home,
        }
    }
}

/// The FLW_TGT_* parameters, as the mode reads them every tick (a change applies in flight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowConfig {
    /// FLW_TGT_DST: horizontal distance to the target, m.
    pub distance: f64,
    /// FLW_TGT_HT: height above home (or the target), m.
    pub height: f64,
    /// FLW_TGT_FA: angle from the target's course, clockwise, rad.
    pub angle: f64,
    /// FLW_TGT_ALT_M.
    pub altitude: FollowAltitude,
    /// FLW_TGT_MAX_VEL: fastest tangential speed round the target, m/s.
    pub max_tangential: f64,
    /// FLW_TGT_RS: the estimator's responsiveness, 0 … 1 (lower follows fixes more closely).
    pub responsiveness: f64,
}

/// How the reference may move towards the follow point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowLimits {
    /// Closing speed horizontally (MPC_XY_CRUISE), m/s.
    pub speed_xy: f64,
    /// Climb speed (MPC_Z_VEL_MAX_UP), m/s.
    pub speed_up: f64,
    /// Descent speed (MPC_Z_VEL_MAX_DN), m/s.
    pub speed_down: f64,
    /// Horizontal acceleration (MPC_ACC_HOR), m/s².
    pub accel_xy: f64,
    /// Vertical acceleration (the smaller of MPC_ACC_UP_MAX and MPC_ACC_DOWN_MAX), m/s².
    pub accel_z: f64,
    /// Jerk (MPC_JERK_AUTO), m/s³.
    pub jerk: f64,
}

/// One FOLLOW_TARGET fix in the world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetFix {
    /// Position, world NED, m.
    pub position: Vector3<f64>,
    /// Velocity, NED, m/s, if every component was a number (PX4 fuses it whenever it is).
    pub velocity: Option<Vector3<f64>>,
}

/// The estimator's gains for responsiveness `rs` (PX4's alpha-beta-gamma derivation).
/// Returns (G_p, H_p, K_p, G_v, H_v).
fn gains(rs: f64) -> (f64, f64, f64, f64, f64) {
    let beta_p = rs.clamp(0.1, 1.0).cbrt();
    let beta_v = 0.9 * beta_p;
    (
        1.0 - beta_p.powi(3),
        1.5 * (1.0 - beta_p).powi(2) * (1.0 + beta_p),
        0.5 * (1.0 - beta_p).powi(3),
        1.0 - beta_v * beta_v,
        (1.0 - beta_v).powi(2),
    )
}

/// The estimator's state once a first fix came in.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kinematics {
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    acc: Vector3<f64>,
}

/// PX4's target estimator: predicts the target between fixes and fuses each fix.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TargetEstimator {
    state: Option<Kinematics>,
    predicted_at: Option<TimeUs>,
    heard_at: Option<TimeUs>,
    pos_fused: Option<(TimeUs, Vector3<f64>)>,
    vel_fused: Option<(TimeUs, Vector3<f64>)>,
}

/// Whether a measurement `m` may be fused at `now`, given the last fusion: at least `min` s
/// after it, and either different from it or more than twice `min` s old (PX4's throttle).
fn fusable(last: Option<(TimeUs, Vector3<f64>)>, m: Vector3<f64>, now: TimeUs, min: f64) -> bool {
    match last {
        None => true,
        Some((t, old)) => {
            let age = (now - t).as_secs_f64();
            age > min && ((m - old).norm() > 1e-6 || age > 2.0 * min)
        }
    }
}

impl TargetEstimator {
    /// Moves the estimate forward to `now`; a stale target keeps its position, at rest.
    pub fn predict(&mut self, now: TimeUs) {
        let dt = self
            .predicted_at
            .map_or(0.0, |t| (now - t).as_secs_f64().clamp(0.0, 2.0));
        self.predicted_at = Some(now);
        let stale = self.stale(now);
        if let Some(k) = &mut self.state {
            k.pos += k.vel * dt + 0.5 * k.acc * dt * dt;
            k.vel += k.acc * dt;
            if stale {
                k.vel = Vector3::zeros();
                k.acc = Vector3::zeros();
            }
        }
    }

    /// Fuses `fix`, heard at `now`, with responsiveness `rs`.
    pub fn fuse(&mut self, fix: &TargetFix, rs: f64, now: TimeUs) {
        self.predict(now);
        let (gp, hp, kp, gv, hv) = gains(rs);
        let k = self.state.get_or_insert(Kinematics {
            pos: fix.position,
            vel: fix.velocity.unwrap_or_else(Vector3::zeros),
            acc: Vector3::zeros(),
        });
        self.heard_at = Some(now);
        if fusable(self.pos_fused, fix.position, now, POS_FUSION_MIN) {
            let dt = self
                .pos_fused
                .map_or(20.0, |(t, _)| (now - t).as_secs_f64().clamp(1e-3, 20.0));
            let e = fix.position - k.pos;
            k.pos += gp * e;
            k.vel += hp / dt * e;
            k.acc += 2.0 * kp / (dt * dt) * e;
            self.pos_fused = Some((now, fix.position));
        }
        if let Some(v) = fix.velocity
            && fusable(self.vel_fused, v, now, VEL_FUSION_MIN)
        {
            let dt = self
                .vel_fused
                .map_or(20.0, |(t, _)| (now - t).as_secs_f64().clamp(1e-3, 20.0));
            let e = v - k.vel;
            k.vel += gv * e;
            k.acc += hv / dt * e;
            self.vel_fused = Some((now, v));
        }
        if k.acc.norm() > ACCEL_SATURATION {
            k.acc *= ACCEL_SATURATION / k.acc.norm();
        }
    }

    /// Whether the last fix is older than [`STALE_AFTER`] (true before any fix).
    pub fn stale(&self, now: TimeUs) -> bool {
        self.heard_at
            .is_none_or(|t| (now - t).as_secs_f64() >= STALE_AFTER)
    }

    /// The estimated position and velocity, once a fix came in.
    pub fn estimate(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.state.map(|k| (k.pos, k.vel))
    }
}

/// A second-order filter on a position with its rate fed in (PX4's
/// second-order reference model on the estimate).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Smoothed {
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    acc: Vector3<f64>,
}

impl Smoothed {
    fn update(&mut self, dt: f64, pos: Vector3<f64>, vel: Vector3<f64>) {
        let w = FILTER_FREQUENCY;
        self.acc = w * w * (pos - self.pos) + 2.0 * FILTER_DAMPING * w * (vel - self.vel);
        self.vel += self.acc * dt;
        self.pos += self.vel * dt;
    }
}

/// The follow point's angle round the target (from north, clockwise seen from above) and its
/// rate, swung towards course + FLW_TGT_FA within the tangential limits.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrbitAngle {
    angle: f64,
    rate: f64,
}

impl OrbitAngle {
    /// One step of `dt` s towards `goal` (rad) on a circle of `radius` m.
    fn step(&mut self, goal: f64, radius: f64, max_tangential: f64, dt: f64) {
        let r = radius.max(YAW_MIN_DISTANCE);
        let remaining = wrap_pi(goal - self.angle);
        let (rate_max, accel) = (max_tangential.max(0.0) / r, ORBIT_ACCEL / r);
        let wanted = remaining.signum()
            * rate_max
                .min((2.0 * accel * remaining.abs()).sqrt())
                .min(SWING_GAIN * remaining.abs());
        let change = (wanted - self.rate).clamp(-accel * dt, accel * dt);
        let before = self.rate;
        self.rate += change;
        self.angle = wrap_pi(self.angle + 0.5 * (before + self.rate) * dt);
    }
}

/// What the vehicle reports of its follow (tests and the console read it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowStatus {
    /// The filtered target position, world NED, m (None: no fix yet).
    pub target: Option<Vector3<f64>>,
    /// The target's course in use, rad from north.
    pub course: f64,
    /// The follow point's angle round the target, rad from north.
    pub orbit_angle: f64,
    /// Whether the target's fixes have stopped (older than `STALE_AFTER`, 3 s as PX4).
    pub stale: bool,
}

/// A follow in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowTarget {
    estimator: TargetEstimator,
    smoothed: Option<Smoothed>,
    /// The target's course, rad from north (PX4 starts at north).
    course: f64,
    orbit: Option<OrbitAngle>,
    /// The reference flown: position, velocity, acceleration, heading.
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    acc: Vector3<f64>,
    yaw: f64,
    at: TimeUs,
}

/// `v` shortened to at most `max` long.
fn limit(v: Vector2<f64>, max: f64) -> Vector2<f64> {
    let n = v.norm();
    if n > max { v * (max / n) } else { v }
}

impl FollowTarget {
    /// A follow starting from the reference `from` (moving at `vel`) with heading `yaw`.
    pub fn start(from: Vector3<f64>, vel: Vector3<f64>, yaw: f64, now: TimeUs) -> Self {
        FollowTarget {
            estimator: TargetEstimator::default(),
            smoothed: None,
            course: 0.0,
            orbit: None,
            pos: from,
            vel,
            acc: Vector3::zeros(),
            yaw,
            at: now,
        }
    }

    /// A FOLLOW_TARGET fix heard at `now`.
    pub fn fix(&mut self, fix: &TargetFix, cfg: &FollowConfig, now: TimeUs) {
        self.estimator.fuse(fix, cfg.responsiveness, now);
    }

    /// What the follow is doing.
    pub fn status(&self, now: TimeUs) -> FollowStatus {
        FollowStatus {
            target: self.smoothed.map(|s| s.pos),
            course: self.course,
            orbit_angle: self.orbit.map_or(f64::NAN, |o| o.angle),
            stale: self.estimator.stale(now),
        }
    }

    /// The setpoint at `now` for a vehicle at `vehicle` (world NED) whose home is at
    /// world z `home_z`.
    pub fn sample(
        &mut self,
        now: TimeUs,
        vehicle: Vector3<f64>,
        home_z: f64,
        cfg: &FollowConfig,
        lim: &FollowLimits,
    ) -> Setpoint {
        let dt = (now - self.at).as_secs_f64().clamp(0.0, 0.1);
        self.at = now;
        self.estimator.predict(now);
        let Some((est_pos, est_vel)) = self.estimator.estimate() else {
            // no fix yet: hold where the vehicle is headed, as PX4 holds
            return self.steer(None, None, dt, lim);
        };
        let s = self.smoothed.get_or_insert(Smoothed {
            pos: est_pos,
            vel: est_vel,
            acc: Vector3::zeros(),
        });
        s.update(dt, est_pos, est_vel);
        let (target, target_vel, target_acc) = (s.pos, s.vel, s.acc);
        if target_vel.xy().norm() >= COURSE_DEADZONE && est_vel.xy().norm() >= COURSE_DEADZONE {
            self.course = target_vel.y.atan2(target_vel.x);
        }
        let d = cfg.distance.max(YAW_MIN_DISTANCE);
        let orbit = self.orbit.get_or_insert_with(|| {
            let away = vehicle.xy() - target.xy();
            OrbitAngle {
                angle: if away.norm() > 1e-6 {
                    away.y.atan2(away.x)
                } else {
                    wrap_pi(self.course + cfg.angle)
                },
                rate: 0.0,
            }
        });
        orbit.step(wrap_pi(self.course + cfg.angle), d, cfg.max_tangential, dt);
        let (c, sn) = (orbit.angle.cos(), orbit.angle.sin());
        let radial = Vector2::new(c, sn);
        let tangent = Vector2::new(-sn, c);
        let z = match cfg.altitude {
            FollowAltitude::Home | FollowAltitude::Terrain => home_z - cfg.height,
            FollowAltitude::Target => target.z - cfg.height,
        };
        let point = target.xy() + radial * d;
        let point_vel = target_vel.xy() + tangent * orbit.rate * d;
        // the centripetal part of swinging round the target, with the target's own
        let point_acc = target_acc.xy() - radial * orbit.rate * orbit.rate * d;
        // the heading from the reference, not the measured position: a heading that moved
        // with every error of the position would feed that error back through the yaw
        let away = target.xy() - self.pos.xy();
        if away.norm() > YAW_MIN_DISTANCE {
            self.yaw = away.y.atan2(away.x);
        }
        if (z - vehicle.z).abs() >= ALT_ACCEPTANCE {
            // the follow height first, as PX4: no horizontal move until within 3 m of it
            return self.steer(None, Some(z), dt, lim);
        }
        let goal = Goal {
            pos: point,
            vel: point_vel,
            acc: point_acc,
        };
        self.steer(Some(goal), Some(z), dt, lim)
    }

    /// Moves the reference towards `goal` horizontally (None: comes to rest) and to world z
    /// `z` (None: holds its height), as a critically damped tracker whose acceleration is
    /// continuous: the closing speed is kept within the cruise, climb and descent speeds,
    /// the acceleration within MPC_ACC_*, its change within MPC_JERK_AUTO.
    fn steer(
        &mut self,
        goal: Option<Goal>,
        z: Option<f64>,
        dt: f64,
        lim: &FollowLimits,
    ) -> Setpoint {
        let (k_pos, k_vel) = (TRACK_FREQUENCY / 2.0, 2.0 * TRACK_FREQUENCY);
        let acc_xy = match goal {
            None => -k_vel * self.vel.xy(),
            Some(g) => {
                let closing = limit((g.pos - self.pos.xy()) * k_pos, lim.speed_xy);
                g.acc + k_vel * (g.vel + closing - self.vel.xy())
            }
        };
        let acc_xy = limit(acc_xy, lim.accel_xy);
        let acc_z = match z {
            None => -k_vel * self.vel.z,
            Some(z) => {
                // NED: a negative gap is a climb
                let closing = ((z - self.pos.z) * k_pos).clamp(-lim.speed_up, lim.speed_down);
                k_vel * (closing - self.vel.z)
            }
        }
        .clamp(-lim.accel_z, lim.accel_z);
        let wanted = Vector3::new(acc_xy.x, acc_xy.y, acc_z);
        let step = lim.jerk.max(0.1) * dt;
        let change = wanted - self.acc;
        let change = if change.norm() > step {
            change * (step / change.norm())
        } else {
            change
        };
        let (v0, a0) = (self.vel, self.acc);
        self.acc += change;
        self.vel += 0.5 * (a0 + self.acc) * dt;
        self.pos += 0.5 * (v0 + self.vel) * dt;
        Setpoint {
            position: self.pos,
            velocity: self.vel,
            acceleration: self.acc,
            yaw: self.yaw,
        }
    }
}

/// Where the reference is heading: the follow point and its motion, horizontal.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Goal {
    pos: Vector2<f64>,
    vel: Vector2<f64>,
    acc: Vector2<f64>,
}

#[cfg(test)]
#[path = "follow_target_tests.rs"]
mod tests;
