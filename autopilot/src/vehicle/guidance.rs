//! What each flight mode tells the controller, tick by tick: climbs, legs, holds, the landing
//! descent with touchdown detection, RTL's stages, mission items and offboard setpoints.

use super::command::{Severity, VehicleEvent};
use super::follow_target::FollowTarget;
use super::leg::Leg;
use super::manual::{AttitudeFlight, ManualFlight};
use super::mission::{
    DO_CHANGE_SPEED, NAV_LAND, NAV_LOITER_TIME, NAV_LOITER_UNLIM, NAV_RETURN_TO_LAUNCH, NAV_TAKEOFF,
};
use super::mode::{FlightMode, LandedState};
use super::orbit::Orbit;
use super::rally::{self, Destination};
use super::state::Vehicle;
use crate::control::{ControlTarget, Setpoint};
use crate::hal::TimeUs;
use nalgebra::Vector3;

/// Acceleration of the landing descent's speed ramp, m/s² (at most MPC_ACC_DOWN_MAX): gentle,
/// since the descent's setpoint carries no acceleration feed-forward.
const LAND_ACCEL: f64 = 0.5;
/// The descent setpoint runs at most this far below the vehicle, m.
pub(super) const LAND_LEAD_MAX: f64 = 0.6;
/// Touchdown: the setpoint is this far below, m, ...
pub(super) const TOUCHDOWN_LEAD: f64 = 0.3;
/// ... while the vehicle sinks slower than this, m/s, ...
pub(super) const TOUCHDOWN_SINK: f64 = 0.1;
/// ... for this long, s.
pub(super) const TOUCHDOWN_TIME: f64 = 0.5;
/// A climb is complete within this of its altitude, m.
const CLIMB_DONE: f64 = 0.15;

/// What a landing is for, so touchdown can finish it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum LandingFor {
    /// Land mode or RTL.
    Land,
    /// A mission's NAV_LAND item `seq`.
    Mission(u16),
}

/// The landing descent: a setpoint sinking at the land speed below the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Descent {
    at: Vector3<f64>,
    speed: f64,
    yaw: f64,
    slow_since: Option<TimeUs>,
    purpose: LandingFor,
}

/// After a climb.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum AfterClimb {
    /// Hold at the top (Takeoff mode).
    Hold,
    /// Fly the mission.
    Mission,
    /// A reposition that came during the take-off: fly to `to` at `speed` (m/s) facing
    /// `yaw` (rad) from the top of the climb, in Hold, so the vehicle never flies a shallow
    /// line across the ground.
    Reposition {
        /// World NED target, m.
        to: Vector3<f64>,
        /// Horizontal speed, m/s.
        speed: f64,
        /// Heading, rad.
        yaw: f64,
    },
}

/// The guidance state of the current mode. A plain copyable value, whatever its size (a
/// follow carries its target estimator): one copy a tick costs nothing beside the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub(super) enum Guide {
    /// On the ground, nothing to fly.
    Ground,
    /// Spooling up for a climb to world z (None: MIS_TAKEOFF_ALT above home), and what
    /// follows it.
    Pending(Option<f64>, AfterClimb),
    /// Climbing away from the ground.
    Climb(Leg, AfterClimb),
    /// Flying a leg, then holding at its end (Hold, reposition).
    Go(Leg),
    /// Landing.
    Descend(Descent),
    /// RTL: up to the return altitude above its destination (home or a rally point, world
    /// NED).
    RtlClimb(Leg, Vector3<f64>),
    /// RTL: back above the destination.
    RtlReturn(Leg, Vector3<f64>),
    /// RTL: down to RTL_DESCEND_ALT above the destination before landing.
    RtlDescend(Leg),
    /// A mission item's leg; `arrived` once within the acceptance radius.
    MissionLeg {
        leg: Leg,
        arrived: Option<TimeUs>,
        land: bool,
    },
    /// Following offboard setpoints.
    Offboard,
    /// Circling (Orbit mode).
    Orbit(Orbit),
    /// Flying the sticks (Position, Altitude).
    Manual(ManualFlight),
    /// Flying the sticks as attitudes or rates (Stabilized, Manual, Acro).
    Attitude(AttitudeFlight),
    /// Following a target (Follow Target mode).
    Follow(FollowTarget),
}

impl Guide {
    /// The landed state while flying this guidance.
    pub(super) fn landed_state(&self) -> LandedState {
        match self {
            Guide::Pending(..) | Guide::Climb(..) => LandedState::Takeoff,
            Guide::Descend(_) => LandedState::Landing,
            _ => LandedState::InAir,
        }
    }
}

impl Vehicle {
    /// What the controller tracks this tick (None: nothing to fly): offboard's setpoint of
    /// either kind, the sticks' attitude, or the trajectory of an automatic mode.
    pub(super) fn guide(&mut self, now: TimeUs) -> Option<ControlTarget> {
        if self.guide == Guide::Offboard {
            let (here, yaw) = (self.frame.position, self.yaw());
            return self.offboard.target(here, yaw, self.cfg.dt);
        }
        if let Guide::Attitude(a) = self.guide {
            return self.fly_attitude_sticks(a, now);
        }
        self.automatic(now).map(ControlTarget::Trajectory)
    }

    /// The trajectory setpoint of this tick in an automatic mode (None: nothing to fly).
    fn automatic(&mut self, now: TimeUs) -> Option<Setpoint> {
        match self.guide {
            Guide::Ground | Guide::Pending(..) => {
                self.guide = Guide::Go(Leg::hold(self.frame.position, self.yaw()));
                self.automatic(now)
            }
            Guide::Climb(leg, then) => {
                if leg.done(now) && (self.frame.position.z - leg.end().z).abs() < CLIMB_DONE {
                    match then {
                        AfterClimb::Hold => {
                            self.mode = FlightMode::Hold;
                            self.guide = Guide::Go(Leg::hold(leg.end(), leg.yaw));
                            self.say(Severity::Info, "Takeoff complete");
                        }
                        AfterClimb::Reposition { to, speed, yaw } => {
                            let limits = self.settings.leg_limits(speed);
                            self.guide = Guide::Go(Leg::new(leg.end(), to, now, &limits, yaw));
                            self.say(Severity::Info, "Takeoff complete, repositioning");
                        }
                        AfterClimb::Mission => {
                            if self
                                .mission
                                .current_item()
                                .is_some_and(|i| i.command == NAV_TAKEOFF)
                            {
                                self.item_reached(now);
                            } else {
                                self.start_item(now);
                            }
                        }
                    }
                }
                Some(leg.sample(now))
            }
            Guide::Go(leg) => Some(leg.sample(now)),
            Guide::Descend(d) => self.descend(d, now),
            Guide::RtlClimb(leg, dest) => {
                if leg.done(now) {
                    let over = Vector3::new(dest.x, dest.y, leg.end().z);
                    let limits = self.settings.leg_limits(self.cruise());
                    let back = Leg::new(leg.end(), over, now, &limits, leg.yaw);
                    self.guide = Guide::RtlReturn(back, dest);
                }
                Some(leg.sample(now))
            }
            Guide::RtlReturn(leg, dest) => {
                if leg.done(now) {
                    // PX4: over the destination, down to RTL_DESCEND_ALT first (never up),
                    // then land
                    let low = dest.z - self.settings.rtl_descend_alt;
                    if leg.end().z < low - CLIMB_DONE {
                        let to = Vector3::new(leg.end().x, leg.end().y, low);
                        let limits = self.settings.leg_limits(self.cruise());
                        self.guide =
                            Guide::RtlDescend(Leg::new(leg.end(), to, now, &limits, leg.yaw));
                    } else {
                        self.start_descent(now, LandingFor::Land);
                    }
                }
                Some(leg.sample(now))
            }
            Guide::RtlDescend(leg) => {
                if leg.done(now) {
                    self.start_descent(now, LandingFor::Land);
                }
                Some(leg.sample(now))
            }
            Guide::MissionLeg { leg, arrived, land } => self.mission_leg(leg, arrived, land, now),
            // flown by `guide`, which hands the controller an attitude instead
            Guide::Offboard | Guide::Attitude(_) => None,
            Guide::Orbit(mut orbit) => {
                let sp = orbit.sample(now, self.settings.acc_hor, self.settings.climb);
                self.guide = Guide::Orbit(orbit);
                Some(sp)
            }
            Guide::Manual(mut m) => {
                let s = self.manual.flown(now, self.settings.rc_loss);
                let f = self.frame;
                let ground = self.origins.home().z;
                let mut limits = self.settings.manual_limits(self.cfg.model.gravity, ground);
                // PX4's ground slowdown: near the ground a full-down stick sinks at the
                // landing speeds (MPC_LAND_ALT1/_ALT2, MPC_LAND_SPEED)
                let height = ground - f.position.z;
                limits.descent = limits.descent.min(self.land_speed_at(height));
                let sp = m.step(&s, &limits, f.position, f.velocity, self.cfg.dt);
                if m.landed() {
                    self.touchdown(now);
                    return None;
                }
                self.guide = Guide::Manual(m);
                Some(sp)
            }
            Guide::Follow(mut follow) => {
                let (cfg, lim) = (self.settings.follow, self.settings.follow_limits());
                let home_z = self.origins.home().z;
                let sp = follow.sample(now, self.frame.position, home_z, &cfg, &lim);
                self.guide = Guide::Follow(follow);
                Some(sp)
            }
        }
    }

    /// The controller has just taken over after the spool-up: start the mode's flight.
    pub(super) fn begin_flight(&mut self, now: TimeUs) {
        let here = self.frame.position;
        let yaw = self.yaw();
        let default_z = self.origins.home().z - self.settings.takeoff_alt;
        if self.begin_manual_flight() {
            return;
        }
        match self.mode {
            FlightMode::Offboard => self.guide = Guide::Offboard,
            FlightMode::Mission => {
                let item_z = self
                    .mission
                    .current_item()
                    .filter(|i| i.command == NAV_TAKEOFF)
                    .and_then(|i| self.item_target(i))
                    .map(|t| t.z);
                let top = Vector3::new(
                    here.x,
                    here.y,
                    item_z.unwrap_or(default_z).min(here.z - 0.5),
                );
                let limits = self.settings.takeoff_limits();
                self.guide =
                    Guide::Climb(Leg::new(here, top, now, &limits, yaw), AfterClimb::Mission);
            }
            _ => {
                let (z, then) = match self.guide {
                    Guide::Pending(z, then) => (z.unwrap_or(default_z), then),
                    _ => (default_z, AfterClimb::Hold),
                };
                // a reposition during the spool-up made it Hold already
                if then == AfterClimb::Hold {
                    self.mode = FlightMode::Takeoff;
                }
                let top = Vector3::new(here.x, here.y, z.min(here.z - 0.5));
                let limits = self.settings.takeoff_limits();
                self.guide = Guide::Climb(Leg::new(here, top, now, &limits, yaw), then);
            }
        }
    }

    /// Hold: at `target` (flown to at `speed`), or where the vehicle is.
    pub(super) fn enter_hold(&mut self, now: TimeUs, target: Option<(Vector3<f64>, f64, f64)>) {
        self.mode = FlightMode::Hold;
        self.offboard.reset();
        if self.flying() {
            let here = self.here();
            let leg = match target {
                Some((to, speed, yaw)) => {
                    Leg::new(here, to, now, &self.settings.leg_limits(speed), yaw)
                }
                None => Leg::hold(self.frame.position, self.yaw()),
            };
            self.guide = Guide::Go(leg);
        }
    }

    /// Starts the landing descent where the vehicle is.
    pub(super) fn start_descent(&mut self, _now: TimeUs, purpose: LandingFor) {
        let at = self.here();
        self.guide = Guide::Descend(Descent {
            at,
            speed: self.last_setpoint.map_or(0.0, |s| s.velocity.z.max(0.0)),
            yaw: self.last_setpoint.map_or(self.yaw(), |s| s.yaw),
            slow_since: None,
            purpose,
        });
    }

    /// RTL from where the vehicle is: up (never down) to RTL_RETURN_ALT above the
    /// destination RTL_TYPE picks (home or a rally point), over it, land.
    pub(super) fn start_rtl(&mut self, now: TimeUs) {
        let here = self.here();
        let home = self.origins.home();
        let points = self.rally.points(&self.cfg.plane, &home);
        let (to, dest) = rally::choose(self.settings.rtl_type, &here, &home, &points);
        if let Destination::Rally(k) = to {
            let d = (dest - here).xy().norm();
            self.say(
                Severity::Info,
                format!("RTL: returning to rally point {k}, {d:.0} m away"),
            );
        }
        let z = here.z.min(dest.z - self.settings.rtl_alt);
        let limits = self.settings.leg_limits(self.cruise());
        let up = Leg::new(
            here,
            Vector3::new(here.x, here.y, z),
            now,
            &limits,
            self.yaw(),
        );
        self.guide = Guide::RtlClimb(up, dest);
    }

    fn descend(&mut self, mut d: Descent, now: TimeUs) -> Option<Setpoint> {
        let dt = self.cfg.dt;
        let f = self.frame;
        let target = self.land_speed_at(self.origins.home().z - f.position.z);
        let step = LAND_ACCEL.min(self.settings.acc_down) * dt;
        d.speed = if d.speed < target {
            (d.speed + step).min(target)
        } else {
            (d.speed - step).max(target)
        };
        d.at.z = (d.at.z + d.speed * dt).min(f.position.z + LAND_LEAD_MAX);
        let slow = f.velocity.z < TOUCHDOWN_SINK && d.at.z > f.position.z + TOUCHDOWN_LEAD;
        d.slow_since = if slow {
            d.slow_since.or(Some(now))
        } else {
            None
        };
        if d.slow_since
            .is_some_and(|t| (now - t).as_secs_f64() >= TOUCHDOWN_TIME)
        {
            self.touchdown(now);
            if let LandingFor::Mission(seq) = d.purpose {
                self.events.push(VehicleEvent::MissionItemReached(seq));
                self.mission.advance();
            }
            return None;
        }
        self.guide = Guide::Descend(d);
        Some(Setpoint {
            position: d.at,
            velocity: Vector3::new(0.0, 0.0, d.speed),
            acceleration: Vector3::zeros(),
            yaw: d.yaw,
        })
    }

    /// PX4's landing speed at `height` above home: MPC_Z_VEL_MAX_DN above MPC_LAND_ALT1,
    /// MPC_LAND_SPEED below MPC_LAND_ALT2, interpolated between.
    pub(super) fn land_speed_at(&self, height: f64) -> f64 {
        let s = &self.settings;
        let (fast, slow) = (s.descent.max(s.land_speed), s.land_speed);
        let (hi, lo) = (s.land_alt1.max(s.land_alt2), s.land_alt2);
        if height >= hi {
            fast
        } else if height <= lo || hi - lo < 1e-6 {
            slow
        } else {
            slow + (fast - slow) * (height - lo) / (hi - lo)
        }
    }

    fn item_target(&self, item: &super::mission::MissionItem) -> Option<Vector3<f64>> {
        item.target(
            &self.cfg.plane,
            &self.origins.home(),
            &self.origins.local(),
            &self.here(),
        )
    }

    /// Starts the current mission item (DO items take effect at once).
    pub(super) fn start_item(&mut self, now: TimeUs) {
        loop {
            let Some(item) = self.mission.current_item().copied() else {
                self.finish_mission(now);
                return;
            };
            let here = self.here();
            let yaw = if item.params[3].is_finite() && item.command != DO_CHANGE_SPEED {
                f64::from(item.params[3]).to_radians()
            } else {
                self.last_setpoint.map_or(self.yaw(), |s| s.yaw)
            };
            match item.command {
                DO_CHANGE_SPEED => {
                    if item.params[1] > 0.0 {
                        let v = self.clamp_speed(f64::from(item.params[1]), "Mission speed");
                        self.speed_override = Some(v);
                    }
                    self.events
                        .push(VehicleEvent::MissionItemReached(self.mission.current()));
                    if self.mission.advance() {
                        self.finish_mission(now);
                        return;
                    }
                }
                NAV_RETURN_TO_LAUNCH => {
                    // PX4 hands over to RTL without a MISSION_ITEM_REACHED for this item, and
                    // MAVSDK's is_mission_finished() counts on that
                    self.mission.advance();
                    self.mode = FlightMode::Rtl;
                    self.start_rtl(now);
                    return;
                }
                _ => {
                    let target = self.item_target(&item).unwrap_or(here);
                    let (to, land) = match item.command {
                        NAV_TAKEOFF => (Vector3::new(here.x, here.y, target.z), false),
                        NAV_LAND => (Vector3::new(target.x, target.y, here.z), true),
                        _ => (target, false),
                    };
                    let limits = if item.command == NAV_TAKEOFF {
                        self.settings.takeoff_limits()
                    } else {
                        self.settings.leg_limits(self.cruise())
                    };
                    let leg = Leg::new(here, to, now, &limits, yaw);
                    self.guide = Guide::MissionLeg {
                        leg,
                        arrived: None,
                        land,
                    };
                    return;
                }
            }
        }
    }

    fn mission_leg(
        &mut self,
        leg: Leg,
        arrived: Option<TimeUs>,
        land: bool,
        now: TimeUs,
    ) -> Option<Setpoint> {
        let sp = leg.sample(now);
        let Some(item) = self.mission.current_item().copied() else {
            self.finish_mission(now);
            return Some(sp);
        };
        let radius = if item.params[1] > 0.0 && item.command != NAV_LOITER_TIME {
            f64::from(item.params[1])
        } else {
            self.settings.acceptance
        };
        if !leg.done(now) || (self.frame.position - leg.end()).norm() > radius.max(0.05) {
            return Some(sp);
        }
        if land {
            let seq = self.mission.current();
            self.start_descent(now, LandingFor::Mission(seq));
            return Some(sp);
        }
        let t0 = arrived.unwrap_or(now);
        self.guide = Guide::MissionLeg {
            leg,
            arrived: Some(t0),
            land,
        };
        let hold = match item.command {
            NAV_LOITER_UNLIM => f64::INFINITY,
            _ => f64::from(item.params[0]).max(0.0),
        };
        if (now - t0).as_secs_f64() >= hold {
            self.item_reached(now);
        }
        Some(sp)
    }

    /// `v` (m/s) within MPC_XY_VEL_MAX: a faster request is flown at the limit and said so,
    /// as PX4 caps it (`what` names the request in the warning).
    pub(super) fn clamp_speed(&mut self, v: f64, what: &str) -> f64 {
        let max = self.settings.xy_vel_max;
        if v > max {
            self.say(
                Severity::Warning,
                format!("{what} {v} m/s above MPC_XY_VEL_MAX, flying {max} m/s"),
            );
            max
        } else {
            v
        }
    }

    fn item_reached(&mut self, now: TimeUs) {
        let seq = self.mission.current();
        let autocontinue = self.mission.current_item().is_none_or(|i| i.autocontinue);
        self.events.push(VehicleEvent::MissionItemReached(seq));
        if self.mission.advance() {
            self.finish_mission(now);
        } else if autocontinue {
            self.start_item(now);
        } else {
            self.guide = Guide::Go(Leg::hold(self.here(), self.yaw()));
        }
    }

    fn finish_mission(&mut self, _now: TimeUs) {
        let here = self.here();
        let yaw = self.last_setpoint.map_or(self.yaw(), |s| s.yaw);
        if self.flying() {
            self.guide = Guide::Go(Leg::hold(here, yaw));
        }
        self.say(Severity::Info, "Mission finished, holding at the last item");
    }
}

#[cfg(test)]
#[path = "guidance_tests.rs"]
mod tests;
