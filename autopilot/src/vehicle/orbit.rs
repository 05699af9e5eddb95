//! Orbit mode (MAV_CMD_DO_ORBIT), flown as PX4's orbit flight task flies it: the vehicle
//! first flies a straight leg at MPC_XY_CRUISE to the nearest point of the circle, at the
//! orbit's altitude, then circles at the commanded tangential speed, its heading set by
//! ORBIT_YAW_BEHAVIOUR.
//!
//! PX4's limits are kept: the radius within 1 m … MC_ORBIT_RAD_MAX, the speed within
//! 10 m/s, and a centripetal acceleration v²/r below 2 m/s² (a combination beyond it is flown
//! at the speed that keeps to it: a tight circle is safer than a fast one). A positive radius
//! circles clockwise seen from above, a negative one anticlockwise; a negative speed reverses
//! that again. A field left NaN keeps what the orbit in progress uses; on entry MAVLink's
//! defaults: the vehicle's position as the centre, its altitude, 1 m/s, 1 m, and
//! MC_ORBIT_YAW_MOD's heading behaviour.
//!
//! On the circle the reference is a point running round it: position, velocity and the
//! centripetal acceleration are all fed forward, and its speed ramps at MPC_ACC_HOR, so the
//! controller tracks a trajectory it can fly rather than chasing a jump.

use super::leg::{Leg, LegLimits};
use crate::control::Setpoint;
use crate::hal::TimeUs;
use nalgebra::{Vector2, Vector3};

/// Smallest orbit radius, m (PX4's).
pub const ORBIT_RADIUS_MIN: f64 = 1.0;
/// Fastest tangential speed, m/s (PX4's).
pub const ORBIT_SPEED_MAX: f64 = 10.0;
/// Largest centripetal acceleration v²/r, m/s² (PX4's).
pub const ORBIT_ACCEL_MAX: f64 = 2.0;
/// The tangential speed of an orbit commanded without one, m/s (PX4's).
pub const ORBIT_SPEED_DEFAULT: f64 = 1.0;

/// ORBIT_YAW_BEHAVIOUR: where the vehicle points while it circles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OrbitYaw {
    /// 0: its front to the centre (PX4's default, MC_ORBIT_YAW_MOD 0).
    FrontToCenter,
    /// 1: the heading it had when the orbit was commanded.
    HoldInitialHeading,
    /// 2: no heading control (here: the heading it had at entry is kept).
    Uncontrolled,
    /// 3: its front along the circle, the way it flies.
    FrontTangent,
    /// 4: the yaw stick (here, without sticks: the heading at entry).
    RcControlled,
}

impl OrbitYaw {
    /// The behaviour ORBIT_YAW_BEHAVIOUR `v` names.
    pub fn from_mav(v: f64) -> Option<OrbitYaw> {
        match v {
            0.0 => Some(OrbitYaw::FrontToCenter),
            1.0 => Some(OrbitYaw::HoldInitialHeading),
            2.0 => Some(OrbitYaw::Uncontrolled),
            3.0 => Some(OrbitYaw::FrontTangent),
            4.0 => Some(OrbitYaw::RcControlled),
            _ => None,
        }
    }

    /// Its ORBIT_YAW_BEHAVIOUR number.
    pub fn mav(self) -> u8 {
        match self {
            OrbitYaw::FrontToCenter => 0,
            OrbitYaw::HoldInitialHeading => 1,
            OrbitYaw::Uncontrolled => 2,
            OrbitYaw::FrontTangent => 3,
            OrbitYaw::RcControlled => 4,
        }
    }
}

/// What a DO_ORBIT asks for, world frame; `None` keeps the value in use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OrbitRequest {
    /// Radius, m: positive clockwise, negative anticlockwise (seen from above).
    pub radius: Option<f64>,
    /// Tangential speed, m/s (negative reverses the direction the radius gives).
    pub speed: Option<f64>,
    /// Heading behaviour.
    pub yaw: Option<OrbitYaw>,
    /// Centre, world north and east, m.
    pub center: Option<Vector2<f64>>,
    /// Altitude, world NED z, m.
    pub z: Option<f64>,
}

/// What the vehicle reports of its orbit (ORBIT_EXECUTION_STATUS).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitStatus {
    /// Radius, m, signed as MAVLink signs it (positive: clockwise).
    pub radius: f64,
    /// Centre, world NED (z: the orbit's altitude), m.
    pub center: Vector3<f64>,
    /// Heading behaviour.
    pub yaw: OrbitYaw,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Flying to the circle.
    Approach(Leg),
    /// On the circle: the reference point's angle (from north, towards east), its signed
    /// speed and its altitude (world z), at time `at`.
    Circle {
        angle: f64,
        speed: f64,
        z: f64,
        at: TimeUs,
    },
}

/// An orbit in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    center: Vector2<f64>,
    z: f64,
    radius: f64,
    /// Signed tangential speed, m/s: positive clockwise.
    speed: f64,
    yaw: OrbitYaw,
    /// The heading when the orbit was commanded, rad.
    initial_heading: f64,
    phase: Phase,
}

/// The vehicle's orbit parameters: the bound on every orbit and what one commanded without
/// a heading behaviour flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitSettings {
    /// MC_ORBIT_RAD_MAX: the largest radius, m.
    pub radius_max: f64,
    /// MC_ORBIT_YAW_MOD: the heading behaviour of an orbit commanded without one.
    pub yaw: OrbitYaw,
}

/// Radius and speed within PX4's limits (the speed is cut, never the radius grown).
fn sanitize(radius: f64, speed: f64, radius_max: f64) -> (f64, f64) {
    let r = radius.clamp(ORBIT_RADIUS_MIN, radius_max.max(ORBIT_RADIUS_MIN));
    let v = speed.clamp(-ORBIT_SPEED_MAX, ORBIT_SPEED_MAX);
    let v_max = (ORBIT_ACCEL_MAX * r).sqrt();
    (r, v.clamp(-v_max, v_max))
}

impl Orbit {
    /// Starts (`current` None) or changes an orbit on `req`, from the reference `from` with
    /// heading `heading`, within the vehicle's `settings`; what `req` leaves out is the
    /// orbit in progress, or MAVLink's defaults and `settings`' heading behaviour for a new
    /// one. The approach leg flies within `limits`.
    pub(super) fn command(
        current: Option<&Orbit>,
        req: &OrbitRequest,
        from: Vector3<f64>,
        heading: f64,
        settings: &OrbitSettings,
        limits: &LegLimits,
        now: TimeUs,
    ) -> Orbit {
        let (r0, v0, yaw0, z0) = match current {
            Some(o) => (o.radius, o.speed, o.yaw, o.z),
            None => (ORBIT_RADIUS_MIN, ORBIT_SPEED_DEFAULT, settings.yaw, from.z),
        };
        let clockwise = req.radius.map_or(v0 >= 0.0, |r| r > 0.0);
        let magnitude = req.radius.map_or(r0, f64::abs);
        let speed = req.speed.unwrap_or(v0.abs()) * if clockwise { 1.0 } else { -1.0 };
        let (radius, speed) = sanitize(magnitude, speed, settings.radius_max);
        let center = req.center.unwrap_or_else(|| match current {
            Some(o) => o.center,
            None => from.xy(),
        });
        let mut orbit = Orbit {
            center,
            z: req.z.unwrap_or(z0),
            radius,
            speed,
            yaw: req.yaw.unwrap_or(yaw0),
            initial_heading: heading,
            phase: Phase::Circle {
                angle: 0.0,
                speed: 0.0,
                z: from.z,
                at: now,
            },
        };
        // the same circle: keep flying it (the reference changes speed and altitude smoothly)
        if let Some(o) = current
            && let Phase::Circle { .. } = o.phase
            && (o.center - center).norm() < 1e-3
            && (o.radius - radius).abs() < 1e-3
        {
            orbit.phase = o.phase;
            return orbit;
        }
        let to = orbit.nearest_point(from);
        let yaw = orbit.heading_at(to, heading);
        orbit.phase = Phase::Approach(Leg::new(from, to, now, limits, yaw));
        orbit
    }

    /// The point of the circle nearest `p`, at the orbit's altitude.
    fn nearest_point(&self, p: Vector3<f64>) -> Vector3<f64> {
        let d = p.xy() - self.center;
        let dir = if d.norm() > 1e-6 {
            d / d.norm()
        } else {
            Vector2::new(1.0, 0.0)
        };
        let q = self.center + dir * self.radius;
        Vector3::new(q.x, q.y, self.z)
    }

    /// The heading the behaviour asks for at circle point `p` (`hold` where it keeps one).
    fn heading_at(&self, p: Vector3<f64>, hold: f64) -> f64 {
        let d = p.xy() - self.center;
        match self.yaw {
            OrbitYaw::FrontToCenter => (-d.y).atan2(-d.x),
            OrbitYaw::FrontTangent => {
                let s = if self.speed >= 0.0 { 1.0 } else { -1.0 };
                (s * d.x).atan2(-s * d.y)
            }
            OrbitYaw::HoldInitialHeading => self.initial_heading,
            OrbitYaw::Uncontrolled | OrbitYaw::RcControlled => hold,
        }
    }

    /// The setpoint at `now`, with MPC_ACC_HOR `accel` ramping the speed and `climb` (m/s)
    /// the fastest altitude change on the circle.
    pub(super) fn sample(&mut self, now: TimeUs, accel: f64, climb: f64) -> Setpoint {
        if let Phase::Approach(leg) = self.phase {
            if !leg.done(now) {
                return leg.sample(now);
            }
            let d = leg.end().xy() - self.center;
            self.phase = Phase::Circle {
                angle: d.y.atan2(d.x),
                speed: 0.0,
                z: leg.end().z,
                at: leg.end_time().min(now),
            };
        }
        let Phase::Circle {
            angle,
            speed,
            z,
            at,
        } = self.phase
        else {
            unreachable!("the approach became the circle above")
        };
        let dt = (now - at).as_secs_f64().max(0.0);
        let step = accel.max(0.1) * dt;
        let new_speed = speed + (self.speed - speed).clamp(-step, step);
        let tangential = if dt > 0.0 {
            (new_speed - speed) / dt
        } else {
            0.0
        };
        let angle = angle + 0.5 * (speed + new_speed) / self.radius * dt;
        // a new altitude on the same circle: reached at `climb` at most
        let dz = (self.z - z).clamp(-climb * dt, climb * dt);
        let z = z + dz;
        let climb_rate = if dt > 0.0 && dz.abs() > 0.0 {
            dz / dt
        } else {
            0.0
        };
        self.phase = Phase::Circle {
            angle,
            speed: new_speed,
            z,
            at: now,
        };
        let (sin, cos) = angle.sin_cos();
        let radial = Vector2::new(cos, sin);
        let along = Vector2::new(-sin, cos);
        let p = self.center + radial * self.radius;
        let v = along * new_speed;
        let a = -radial * (new_speed * new_speed / self.radius) + along * tangential;
        let hold = self.initial_heading;
        let position = Vector3::new(p.x, p.y, z);
        Setpoint {
            position,
            velocity: Vector3::new(v.x, v.y, climb_rate),
            acceleration: Vector3::new(a.x, a.y, 0.0),
            yaw: self.heading_at(position, hold),
        }
    }

    /// What ORBIT_EXECUTION_STATUS reports.
    pub fn status(&self) -> OrbitStatus {
        OrbitStatus {
            radius: self.radius.copysign(self.speed),
            center: Vector3::new(self.center.x, self.center.y, self.z),
            yaw: self.yaw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::leg::PX4_LIMITS;

    /// PX4's defaults for the approach legs.
    fn limits() -> LegLimits {
        PX4_LIMITS
    }

    /// PX4's defaults: MC_ORBIT_RAD_MAX 1000 m, MC_ORBIT_YAW_MOD 0.
    const SETTINGS: OrbitSettings = OrbitSettings {
        radius_max: 1000.0,
        yaw: OrbitYaw::FrontToCenter,
    };

    /// An orbit on `req` from `from` (heading 0.3 rad) at t = 0.
    fn start(req: OrbitRequest, from: Vector3<f64>) -> Orbit {
        Orbit::command(None, &req, from, 0.3, &SETTINGS, &limits(), t(0.0))
    }

    fn t(s: f64) -> TimeUs {
        TimeUs::from_secs_f64(s)
    }

    #[test]
    fn radius_and_speed_keep_within_px4s_limits_by_cutting_the_speed() {
        assert_eq!(sanitize(10.0, 2.0, 1000.0), (10.0, 2.0));
        // 2 m/s² at 1 m: at most √2 m/s
        let (r, v) = sanitize(0.2, -5.0, 1000.0);
        assert_eq!(r, 1.0);
        assert!((v + 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(sanitize(5000.0, 50.0, 1000.0), (1000.0, 10.0));
    }

    #[test]
    fn an_orbit_flies_to_the_circle_then_round_it_clockwise_at_its_speed() {
        let from = Vector3::new(0.0, 0.0, -10.0);
        let req = OrbitRequest {
            radius: Some(10.0),
            speed: Some(2.0),
            center: Some(Vector2::new(30.0, 0.0)),
            ..Default::default()
        };
        let mut o = start(req, from);
        assert_eq!(o.status().radius, 10.0, "clockwise: positive");
        // the approach ends at the circle's nearest point, 20 m north, at the altitude kept
        let mut last = o.sample(t(0.0), 3.0, 3.0);
        let mut on_circle_at = None;
        let dt = 0.01;
        let mut angle_sum = 0.0;
        let mut prev: Option<Vector2<f64>> = None;
        for k in 1..6000 {
            let now = t(f64::from(k) * dt);
            last = o.sample(now, 3.0, 3.0);
            let d = last.position.xy() - Vector2::new(30.0, 0.0);
            if on_circle_at.is_none() && matches!(o.phase, Phase::Circle { .. }) {
                on_circle_at = Some(now.as_secs_f64());
                // within a tick of the circle's north point
                assert!((last.position - Vector3::new(20.0, 0.0, -10.0)).norm() < 1e-3);
            }
            if on_circle_at.is_some() {
                assert!((d.norm() - 10.0).abs() < 1e-9, "on the circle");
                assert_eq!(last.position.z, -10.0);
                if let Some(p) = prev {
                    // clockwise seen from above: the angle from north towards east grows
                    angle_sum += (p.x * d.y - p.y * d.x).atan2(p.dot(&d));
                }
                prev = Some(d);
            }
        }
        let start = on_circle_at.expect("the approach ends");
        assert!(start < 10.0, "20 m at 5 m/s takes {start} s");
        let speed = last.velocity.norm();
        assert!((speed - 2.0).abs() < 1e-9, "speed {speed}");
        let centripetal = last.acceleration.norm();
        assert!((centripetal - 0.4).abs() < 1e-9, "v²/r {centripetal}");
        // the ramp (2 m/s at 3 m/s², 0.67 s) costs a third of a metre of arc
        let flown = (60.0 - start) * 2.0 - 2.0 * 2.0 / (2.0 * 3.0);
        assert!(
            (angle_sum * 10.0 - flown).abs() < 0.05,
            "arc {} m, expected {flown} m",
            angle_sum * 10.0
        );
    }

    #[test]
    fn the_front_faces_the_centre_by_default_and_the_way_ahead_when_asked() {
        let from = Vector3::new(10.0, 0.0, -5.0);
        let centre = Some(Vector2::new(0.0, 0.0));
        let mut o = start(
            OrbitRequest {
                radius: Some(-10.0),
                speed: Some(1.0),
                center: centre,
                ..Default::default()
            },
            from,
        );
        assert_eq!(o.status().radius, -10.0, "anticlockwise: negative");
        let sp = o.sample(t(0.0), 3.0, 3.0);
        // at the north point the centre lies south
        assert!(
            (sp.yaw.abs() - std::f64::consts::PI).abs() < 1e-9,
            "{}",
            sp.yaw
        );
        let mut o = start(
            OrbitRequest {
                radius: Some(-10.0),
                speed: Some(1.0),
                yaw: Some(OrbitYaw::FrontTangent),
                center: centre,
                ..Default::default()
            },
            from,
        );
        let sp = o.sample(t(5.0), 3.0, 3.0);
        let along = sp.velocity.y.atan2(sp.velocity.x);
        assert!(
            (sp.yaw - along).abs() < 1e-9,
            "yaw {} along {along}",
            sp.yaw
        );
        let mut o = start(
            OrbitRequest {
                yaw: Some(OrbitYaw::HoldInitialHeading),
                ..Default::default()
            },
            from,
        );
        assert_eq!(o.sample(t(3.0), 3.0, 3.0).yaw, 0.3);
    }

    #[test]
    fn a_new_speed_or_altitude_on_the_same_circle_keeps_flying_it() {
        let from = Vector3::new(10.0, 0.0, -5.0);
        let req = OrbitRequest {
            radius: Some(10.0),
            speed: Some(1.0),
            center: Some(Vector2::zeros()),
            ..Default::default()
        };
        let mut o = start(req, from);
        let before = o.sample(t(5.0), 3.0, 3.0);
        let faster = OrbitRequest {
            speed: Some(3.0),
            z: Some(-8.0),
            ..Default::default()
        };
        let mut o = Orbit::command(
            Some(&o),
            &faster,
            before.position,
            0.0,
            &SETTINGS,
            &limits(),
            t(5.0),
        );
        let next = o.sample(t(5.01), 3.0, 3.0);
        assert!(
            (next.position.xy() - before.position.xy()).norm() < 0.05,
            "no jump"
        );
        let later = o.sample(t(10.0), 3.0, 3.0);
        assert!((later.velocity.xy().norm() - 3.0).abs() < 1e-9);
        assert!(
            (later.position.z + 8.0).abs() < 1e-9,
            "the new altitude at 3 m/s"
        );
    }
}
