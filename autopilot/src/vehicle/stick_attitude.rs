//! The attitude stick modes (Stabilized, Manual, Acro) tick by tick: the sticks' attitude or
//! rates and thrust to the controller, and the landing PX4's land detector sees when the
//! vehicle rests on the ground on a low throttle.

use super::guidance::Guide;
use super::manual::AttitudeFlight;
use super::state::Vehicle;
use crate::control::ControlTarget;
use crate::hal::TimeUs;

impl Vehicle {
    /// What the controller tracks this tick in an attitude stick mode (None: landed).
    pub(super) fn fly_attitude_sticks(
        &mut self,
        mut a: AttitudeFlight,
        now: TimeUs,
    ) -> Option<ControlTarget> {
        let s = self.manual.flown(now, self.settings.rc_loss);
        let l = self.settings.attitude_limits();
        let dt = self.cfg.dt;
        let cmd = a.step(&s, &l, self.yaw(), dt);
        let f = self.frame;
        let height = self.origins.home().z - f.position.z;
        if a.landed(height, f.velocity.norm(), cmd.thrust, &l, dt) {
            self.touchdown(now);
            return None;
        }
        self.guide = Guide::Attitude(a);
        Some(ControlTarget::Attitude(cmd))
    }
}

#[cfg(test)]
#[path = "stick_attitude_tests.rs"]
mod tests;
