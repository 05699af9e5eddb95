//! Follow Target, as PX4's commander and MAVLink receiver take it: the mode switch (main
//! AUTO, sub FOLLOW_TARGET) is accepted in any state a mode change is, and arming in it is
//! refused, as for Orbit; FOLLOW_TARGET fixes feed the mode's target estimator while it flies
//! and are dropped otherwise (PX4's estimator runs only inside the mode).

use super::MAX_REACH;
use crate::hal::TimeUs;
use crate::vehicle::command::{Response, TargetPosition};
use crate::vehicle::follow_target::{FollowStatus, FollowTarget, TargetFix};
use crate::vehicle::guidance::Guide;
use crate::vehicle::mode::FlightMode;
use crate::vehicle::state::Vehicle;

impl Vehicle {
    /// Switches to Follow Target: in the air the follow starts from the setpoint flown, and
    /// holds there until the first fix; on the ground only the mode is set.
    pub(super) fn follow_target(&mut self, now: TimeUs) -> Response {
        if self.mode == FlightMode::FollowTarget && matches!(self.guide, Guide::Follow(_)) {
            return Response::Accepted;
        }
        self.mode = FlightMode::FollowTarget;
        self.offboard.reset();
        self.alarms.clear_failsafe();
        if self.flying() {
            let (from, vel, yaw) = match self.last_setpoint {
                Some(sp) => (sp.position, sp.velocity, sp.yaw),
                None => (self.frame.position, self.frame.velocity, self.yaw()),
            };
            self.guide = Guide::Follow(FollowTarget::start(from, vel, yaw, now));
        }
        Response::Accepted
    }

    /// One FOLLOW_TARGET fix: fused while following, dropped otherwise. A position that is
    /// not one, or a target farther than the reposition limit, is refused.
    pub(super) fn follow_target_fix(&mut self, fix: TargetPosition, now: TimeUs) -> Response {
        let g = fix.at;
        if !(g.lat_deg.is_finite() && g.lon_deg.is_finite() && g.alt_m.is_finite())
            || g.lat_deg.abs() > 90.0
            || g.lon_deg.abs() > 180.0
        {
            return Response::Denied(
                "Follow target: fix ignored, latitude, longitude or altitude out of range".into(),
            );
        }
        let position = self.cfg.plane.to_ned(&g);
        if (position.xy() - self.here().xy()).norm() > MAX_REACH {
            return Response::Denied(format!(
                "Follow target: fix ignored, target more than {MAX_REACH} m away"
            ));
        }
        let cfg = self.settings.follow;
        if let Guide::Follow(f) = &mut self.guide {
            f.fix(
                &TargetFix {
                    position,
                    velocity: fix.velocity,
                },
                &cfg,
                now,
            );
        }
        Response::Accepted
    }

    /// What Follow Target is doing, while it flies.
    pub fn follow_status(&self, now: TimeUs) -> Option<FollowStatus> {
        match (self.mode, &self.guide) {
            (FlightMode::FollowTarget, Guide::Follow(f)) => Some(f.status(now)),
            _ => None,
        }
    }
}
