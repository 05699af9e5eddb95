//! The formation leader's flight phases, one tick at a time: a scenario's start on the
//! ground (OFFBOARD, arm, the whole formation streamed), an engage from a ground station
//! (arm and take off whoever is on the ground, then stream the followers around the leader
//! vehicle wherever it is flown), changes in flight as [`Formation`] events, and the hold
//! at the end.

use crate::messages::setpoint;
use crate::params::FormParams;
use crate::state::{Leader, Phase, Purpose};
use autopilot::formation::{
    Formation, FormationChange, FormationEvent, FormationPlan, LeaderPath, StartSchedule,
    VehicleFix, reassign,
};
use autopilot::vehicle::FlightMode;
use mavlink::dialects::common as mav;
use nalgebra::Vector3;

/// Climb rate of the ground setpoints before scenario time 0, m/s: just enough for the
/// vehicle to count it as a wish to fly, so its motors spool up at arming while the
/// position stays on the ground.
const LIFT_NUDGE: f64 = 0.15;
/// A free leader's formation blends each change over at least this long, s.
const FREE_TRANSITION: f64 = 3.0;

/// The formation a ground station engages: `order[0]` leads wherever it is flown (a hover
/// path at its place, so no acceleration is fed forward), the other members blend from
/// where they are into their slots on the chapter's staggered start; the rest wait.
pub fn free_formation(params: &FormParams, fixes: &[VehicleFix], order: &[usize]) -> Formation {
    let holds: Vec<_> = fixes.iter().map(|f| f.position).collect();
    let origin = order
        .first()
        .and_then(|&l| holds.get(l))
        .copied()
        .unwrap_or_default();
    let path = LeaderPath::Hover {
        origin: origin.into(),
        altitude: 0.0,
        climb_time: 1.0,
    };
    let mut plan = FormationPlan::simple(params.geometry, path, StartSchedule::default(), holds);
    plan.avoidance = params.avoidance();
    plan.transition_time = FREE_TRANSITION;
    Formation::with_members(plan, order)
}

/// `fixes` seen from `frame`: positions and velocities relative to it.
fn relative(fixes: &mut [VehicleFix], frame: &VehicleFix) {
    for f in fixes {
        f.position -= frame.position;
        f.velocity -= frame.velocity;
    }
}

impl Leader {
    /// Formation time now, if flying.
    pub fn formation_time(&self) -> Option<f64> {
        match self.phase {
            Phase::Flying { t0 } => Some(self.now_s() - t0),
            _ => None,
        }
    }

    /// The vehicle leading the formation now.
    pub fn leader_index(&self) -> Option<usize> {
        match &self.formation {
            Some(f) => f.layout().members.first().copied(),
            None => self.index_of(self.params.leader),
        }
    }

    /// Schedules `change` now in the formation being flown; `false` if none is.
    pub fn change(&mut self, change: FormationChange) -> bool {
        let Some(t) = self.formation_time() else {
            return false;
        };
        match self.formation.as_mut() {
            Some(f) => {
                f.schedule(FormationEvent { at: t, change });
                true
            }
            None => false,
        }
    }

    /// Streams every streamed vehicle its reference at formation time `t`; with `nudge`, a
    /// climb-rate wish of [`LIFT_NUDGE`] on top (before scenario time 0).
    fn stream(&mut self, t: f64, nudge: bool) {
        if self.fixes.len() != self.peers.len() {
            return;
        }
        // A free leader's formation flies in the frame moving with the leader vehicle, so
        // its transitions blend from points that move with it (the leader's path is not
        // known): relative fixes in, world references out.
        let frame = self.free_frame();
        if let Some(l) = frame {
            relative(&mut self.fixes, &l);
        }
        // the leader vehicle's own trajectory-setpoint acceleration, as the headless
        // formation feeds forward the leader's commanded one (zero until it is known)
        let accel = self
            .free_leader()
            .map_or_else(Vector3::zeros, |l| self.target_accel(l));
        let Some(f) = self.formation.as_mut() else {
            return;
        };
        f.commands(t, &self.fixes, &mut self.refs);
        if let Some(l) = frame {
            for r in &mut self.refs {
                r.position += l.position;
                r.velocity += l.velocity;
                r.acceleration += accel;
            }
        }
        if nudge {
            for r in &mut self.refs {
                r.velocity.z = r.velocity.z.min(-LIFT_NUDGE);
            }
        }
        let now = self.now_s();
        for i in 0..self.refs.len() {
            let (Some(true), Some(origin), Some(r), Some(&sys)) = (
                self.streamed.get(i).copied(),
                self.peers.get(i).and_then(|p| p.origin),
                self.refs.get(i).copied(),
                self.cfg.system_ids.get(i),
            ) else {
                continue;
            };
            // stamped with the instant it is for on the vehicle's own clock (0, unstamped,
            // while that clock is not known): the vehicle evaluates it at its step time
            let boot_ms = self.vehicle_time(i, now).map_or(0, |v| {
                (v * 1e3).round().clamp(0.0, f64::from(u32::MAX)) as u32
            });
            let msg = setpoint(sys, boot_ms, &r, 0.0, &origin);
            self.send(i, msg);
        }
    }

    /// Arms and takes off vehicle `i` if it is on the ground; `Some(true)` once it is
    /// airborne, `Some(false)` meanwhile, `None` if it refused.
    fn launch_step(&mut self, i: usize) -> Option<bool> {
        let peer = self.peers.get(i)?;
        if peer.airborne() && peer.fix.is_some() && peer.origin.is_some() {
            return Some(true);
        }
        if peer.landed == Some(mav::MavLandedState::MAV_LANDED_STATE_IN_AIR) {
            return Some(false); // still climbing
        }
        let (arm, takeoff) = (
            self.status(i, Purpose::Arm),
            self.status(i, Purpose::Takeoff),
        );
        if arm == Some(Some(false)) || takeoff == Some(Some(false)) {
            return None;
        }
        if arm.is_none() {
            self.request(
                i,
                Purpose::Arm,
                mav::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            );
        } else if arm == Some(Some(true)) && takeoff.is_none() {
            // NaN altitude: the vehicle's MIS_TAKEOFF_ALT, as MAVSDK's takeoff() asks
            self.request(
                i,
                Purpose::Takeoff,
                mav::MavCmd::MAV_CMD_NAV_TAKEOFF,
                [f32::NAN; 7],
            );
        }
        Some(false)
    }

    /// Engages the formation: arm and take off the members on the ground, then fly.
    pub fn engage(&mut self) {
        if !matches!(self.phase, Phase::Idle | Phase::Holding) {
            return;
        }
        let leader = self.index_of(self.params.leader).unwrap_or(0);
        if let Some(m) = self.members.get_mut(leader) {
            *m = true;
        }
        for i in 0..self.members.len() {
            self.cmds.forget(i, &[Purpose::Arm, Purpose::Takeoff]);
        }
        self.params.enabled = true;
        self.phase = Phase::Launch;
        self.report(format!(
            "formation leader: engaging {} of {} vehicles, vehicle {} leading",
            self.members.iter().filter(|&&m| m).count(),
            self.members.len(),
            leader + 1
        ));
    }

    /// Disengages: every streamed vehicle is put in Hold; the leader goes idle.
    pub fn disengage(&mut self) {
        if self.phase == Phase::Idle {
            return;
        }
        for i in 0..self.streamed.len() {
            if self.streamed.get(i) == Some(&true) {
                self.request_mode(i, FlightMode::Hold);
            }
        }
        self.params.enabled = false;
        self.phase = Phase::Holding;
        self.report("formation leader: disengaged, every streamed vehicle holds".into());
    }

    /// One tick of the phase machine at the leader time of the call.
    pub(crate) fn step_phase(&mut self) {
        let now = self.now_s();
        let have = self.world_fixes();
        match self.phase {
            Phase::Idle => {}
            Phase::Setup => {
                if have {
                    self.report("formation leader: every vehicle seen, engaging".into());
                    let setup = self
                        .scenario
                        .as_mut()
                        .map(|s| std::mem::take(&mut s.setup))
                        .unwrap_or_default();
                    for a in setup {
                        self.act(&a);
                    }
                    self.formation = self.scenario.as_ref().map(|s| s.formation.clone());
                    self.streamed.fill(true);
                    for i in 0..self.streamed.len() {
                        self.request_mode(i, FlightMode::Offboard);
                    }
                    self.phase = Phase::Engaging;
                }
            }
            Phase::Engaging => self.engaging(now),
            Phase::Launch => {
                let mut all = true;
                for i in 0..self.members.len() {
                    if self.members.get(i) != Some(&true) {
                        continue;
                    }
                    if self.cfg.system_ids.get(i) == Some(&0) {
                        all = false; // not heard from yet
                        continue;
                    }
                    match self.launch_step(i) {
                        Some(up) => all &= up,
                        None => {
                            let sys = self.cfg.system_ids.get(i).copied().unwrap_or(0);
                            self.status_text(format!(
                                "formation: vehicle {sys} did not arm or take off, left out"
                            ));
                            if let Some(m) = self.members.get_mut(i) {
                                *m = false;
                            }
                        }
                    }
                }
                self.drive();
                if all && have && self.start_free(now) {
                    let text = format!(
                        "formation: engaged, leader {}, {} followers",
                        self.params.leader,
                        self.streamed.iter().filter(|&&s| s).count()
                    );
                    self.say(autopilot::vehicle::Severity::Info, text);
                }
            }
            Phase::Flying { t0 } => self.flying(now, t0, have),
            Phase::Holding => {
                self.drive();
                if self.cmds.settled(Purpose::Mode) {
                    self.streamed.fill(false);
                    self.joining.fill(false);
                    self.formation = None;
                    self.free = false;
                    self.phase = Phase::Idle;
                }
            }
        }
    }

    fn engaging(&mut self, now: f64) {
        self.stream(0.0, true);
        for i in 0..self.streamed.len() {
            if self.status(i, Purpose::Mode) == Some(Some(true))
                && self.status(i, Purpose::Arm).is_none()
            {
                self.request(
                    i,
                    Purpose::Arm,
                    mav::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                );
            }
        }
        self.drive();
        let n = self.cfg.vehicles.len();
        // scenario time 0: every vehicle armed with its motors spooled up and its
        // controller in charge (IN_AIR in OFFBOARD), the state `x4 sim` starts in
        let spooled = self
            .peers
            .iter()
            .all(|p| p.landed == Some(mav::MavLandedState::MAV_LANDED_STATE_IN_AIR));
        let armed = (0..n).all(|i| self.status(i, Purpose::Arm) == Some(Some(true)));
        if armed && spooled {
            let vehicle = self.vehicle_time(0, now).unwrap_or(now);
            self.report(format!(
                "formation leader: {n} vehicles armed in OFFBOARD, scenario time 0 = vehicle time {vehicle:.3} s"
            ));
            self.phase = Phase::Flying { t0: now };
        }
    }

    /// The leader vehicle's fix when the formation flies around a free leader.
    fn free_frame(&self) -> Option<VehicleFix> {
        self.fixes.get(self.free_leader()?).copied()
    }

    /// The vehicle the formation flies around when its leader vehicle is flown freely.
    pub fn free_leader(&self) -> Option<usize> {
        if !self.free {
            return None;
        }
        self.formation.as_ref()?.layout().members.first().copied()
    }

    /// (Re)starts the formation around the leader vehicle FORM_LEADER wherever it is flown:
    /// the members blend from where they are into their slots (the chapter's staggered
    /// start, in the leader vehicle's moving frame); the leader vehicle is left to whoever
    /// flies it (put in Hold if the leader streamed it so far), the others are streamed.
    /// `false` until every vehicle has a fix.
    pub fn start_free(&mut self, now: f64) -> bool {
        if !self.world_fixes() {
            return false;
        }
        let leader = self.index_of(self.params.leader).unwrap_or(0);
        let mut order = vec![leader];
        order.extend(
            (0..self.members.len()).filter(|&i| i != leader && self.members.get(i) == Some(&true)),
        );
        if let Some(l) = self.fixes.get(leader).copied() {
            relative(&mut self.fixes, &l);
        }
        // slots with the least travel among moves that keep clear of the leader vehicle
        let order = reassign(&self.params.geometry, order, &self.fixes, 0.0);
        self.formation = Some(free_formation(&self.params, &self.fixes, &order));
        self.free = true;
        let was = std::mem::replace(&mut self.streamed, vec![false; self.members.len()]);
        for &i in order.iter().skip(1) {
            if let Some(s) = self.streamed.get_mut(i) {
                *s = true;
            }
        }
        self.phase = Phase::Flying { t0: now };
        self.world_fixes();
        // first setpoints before OFFBOARD is asked, as PX4 requires
        self.stream(0.0, false);
        for &i in order.iter().skip(1) {
            if was.get(i) != Some(&true) {
                self.request_mode(i, FlightMode::Offboard);
            }
        }
        if was.get(leader) == Some(&true) {
            self.request_mode(leader, FlightMode::Hold);
        }
        self.drive();
        true
    }

    fn flying(&mut self, now: f64, t0: f64, have: bool) {
        if self.restart {
            // a new leader for a formation around a free leader vehicle
            self.restart = !self.start_free(now);
            return;
        }
        let t = now - t0;
        if self.scenario.is_some() && !self.free {
            while let Some(a) = self
                .scenario
                .as_ref()
                .and_then(|s| s.timeline.get(self.next_action))
                .cloned()
            {
                if a.at > t {
                    break;
                }
                self.act(&a.action);
                self.next_action += 1;
            }
        }
        self.join_step(t);
        if have {
            self.stream(t, false);
        }
        self.drive();
        let over = self
            .scenario
            .as_ref()
            .is_some_and(|s| !self.free && t >= s.duration);
        if over {
            self.report("formation leader: scenario over, every vehicle holds".into());
            self.scenario = None;
            self.disengage();
        }
    }

    /// Vehicles added in flight take off first, then join from where they hover.
    fn join_step(&mut self, t: f64) {
        for i in 0..self.joining.len() {
            if self.joining.get(i) != Some(&true) {
                continue;
            }
            match self.launch_step(i) {
                Some(true) => {
                    let Some(mut p) = self.fixes.get(i).map(|f| f.position) else {
                        continue;
                    };
                    if let Some(l) = self.free_frame() {
                        p -= l.position;
                    }
                    if let Some(f) = self.formation.as_mut() {
                        f.park(i, p);
                        f.schedule(FormationEvent {
                            at: t,
                            change: FormationChange::Join { vehicle: i },
                        });
                    }
                    if let Some(s) = self.streamed.get_mut(i) {
                        *s = true;
                    }
                    if let Some(j) = self.joining.get_mut(i) {
                        *j = false;
                    }
                    self.request_mode(i, FlightMode::Offboard);
                }
                Some(false) => {}
                None => {
                    if let Some(j) = self.joining.get_mut(i) {
                        *j = false;
                    }
                    if let Some(m) = self.members.get_mut(i) {
                        *m = false;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::formation::{FormationGeometry, SlotIndex};
    use nalgebra::Vector3;

    #[test]
    fn an_engaged_formation_puts_the_followers_around_the_leader_vehicle_where_it_flies() {
        let params = FormParams {
            geometry: FormationGeometry::default(),
            leader: 2,
            min_separation: 0.0,
            enabled: true,
        };
        let at = |n: f64, e: f64| VehicleFix {
            position: Vector3::new(n, e, -2.5),
            velocity: Vector3::zeros(),
        };
        let mut fixes = vec![at(0.0, 0.0), at(3.0, 0.0), at(0.0, 3.0)];
        // vehicle 1 leads; vehicle 2 is not a member
        let mut f = free_formation(&params, &fixes, &[1, 0]);
        let mut out = Vec::new();
        // the leader vehicle is flown elsewhere, 10 m north-east at 2 m/s
        fixes[1] = VehicleFix {
            position: Vector3::new(13.0, 10.0, -4.0),
            velocity: Vector3::new(2.0, 0.0, 0.0),
        };
        f.commands(0.5, &fixes, &mut out);
        assert_eq!(
            out[0].position, fixes[0].position,
            "waits at its hold first"
        );
        f.commands(20.0, &fixes, &mut out);
        let slot = FormationGeometry::default().slot_offset(SlotIndex::of_vehicle(1));
        assert!((out[0].position - (fixes[1].position + slot)).norm() < 1e-9);
        assert_eq!(out[0].velocity, fixes[1].velocity);
        assert_eq!(out[0].acceleration, Vector3::zeros());
        assert_eq!(
            out[2].position,
            Vector3::new(0.0, 3.0, -2.5),
            "not a member: parked"
        );
    }
}
