//! The formation leader's state: what it knows of each vehicle (from its telemetry), the
//! commands it has asked of them (resent until ACKed), and its socket. The flight phases
//! are [`super::leader_flight`], the ground-station side [`super::leader_gcs`].

use super::frames::command_header;
use super::leader::{LeaderAction, LeaderConfig, ScenarioFlight};
use super::leader_msgs::{
    Framer, GCS_LINK, LEADER_SYSTEM, command_long, heartbeat, local_fix, local_origin, param_set,
    target_acceleration, vehicle_link,
};
use super::leader_params::FormParams;
pub(super) use super::leader_requests::Purpose;
use super::leader_requests::Requests;
use crate::formation::{Avoidance, Formation, FormationGeometry, Reference, VehicleFix};
use crate::vehicle::FlightMode;
use mavlink::dialects::common::{self as mav, MavMessage};
use mavlink::{MavlinkReader, Message};
use nalgebra::Vector3;
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use tokio::net::UdpSocket;

/// Telemetry rate the leader asks of each vehicle's GCS link for the fixes it needs, µs.
const FIX_INTERVAL_US: f32 = 10_000.0;
/// Extrapolation of a fix beyond this age is not trusted, s.
const MAX_EXTRAPOLATION: f64 = 0.1;
/// Message ids the leader asks rates of (as MAV_CMD_SET_MESSAGE_INTERVAL's float param1).
const LOCAL_POSITION_NED: f32 = 32.0;
const POSITION_TARGET_LOCAL_NED: f32 = 85.0;
const EXTENDED_SYS_STATE: f32 = 245.0;
/// Rate of EXTENDED_SYS_STATE the leader asks for, to see take-offs and spool-ups, µs.
const STATE_INTERVAL_US: f32 = 50_000.0;
/// A ground station silent this long is forgotten.
const GCS_TIMEOUT: Duration = Duration::from_secs(10);

/// What the leader knows of one vehicle.
#[derive(Debug, Default, Clone)]
pub(super) struct Peer {
    /// Where its local frame starts in the world frame (from HOME_POSITION).
    pub origin: Option<Vector3<f64>>,
    /// Local position, velocity and when they arrived.
    pub fix: Option<(Vector3<f64>, Vector3<f64>, Instant)>,
    /// MAV_LANDED_STATE of the latest EXTENDED_SYS_STATE.
    pub landed: Option<mav::MavLandedState>,
    /// Flight mode of the latest HEARTBEAT.
    pub mode: Option<FlightMode>,
    /// Acceleration of its latest POSITION_TARGET_LOCAL_NED (its trajectory setpoint's,
    /// m/s², NED) and when it arrived: a free leader vehicle's, fed forward to the followers.
    pub target_accel: Option<(Vector3<f64>, Instant)>,
}

impl Peer {
    /// In the air and done climbing (take-off over).
    pub fn airborne(&self) -> bool {
        self.landed == Some(mav::MavLandedState::MAV_LANDED_STATE_IN_AIR)
            && self.mode != Some(FlightMode::Takeoff)
    }
}

/// Where the leader is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Phase {
    /// Nothing engaged: heartbeat and answers only.
    Idle,
    /// A scenario waits for every vehicle's home and first fix.
    Setup,
    /// A scenario streams ground setpoints, asks for OFFBOARD, then arms.
    Engaging,
    /// An engage from a ground station: vehicles on the ground arm and take off.
    Launch,
    /// Flying the formation since vehicle time `t0`.
    Flying {
        /// Vehicle time of formation time 0, s.
        t0: f64,
    },
    /// Asking the streamed vehicles to hold, then idle.
    Holding,
}

/// The leader.
pub(super) struct Leader<R> {
    pub cfg: LeaderConfig,
    pub socket: UdpSocket,
    pub framer: Framer,
    pub peers: Vec<Peer>,
    /// Latest vehicle time seen (s) and when.
    pub clock: Option<(f64, Instant)>,
    pub phase: Phase,
    pub cmds: Requests,
    pub scenario: Option<ScenarioFlight>,
    pub formation: Option<Formation>,
    pub params: FormParams,
    /// Vehicles the ground station wants in the formation.
    pub members: Vec<bool>,
    /// Vehicles that get setpoints.
    pub streamed: Vec<bool>,
    /// Vehicles added in flight, still taking off before they join.
    pub joining: Vec<bool>,
    /// The leader vehicle is flown by someone else (engaged from a ground station): only
    /// the followers are streamed, their slots relative to its measured fix.
    pub free: bool,
    /// The vehicle asked for POSITION_TARGET_LOCAL_NED at the fix rate (the free leader
    /// vehicle), to be put back to its default rate when it no longer leads.
    pub fast_target: Option<usize>,
    /// A free leader's formation is to start again around a new leader vehicle.
    pub restart: bool,
    pub next_action: usize,
    pub fixes: Vec<VehicleFix>,
    pub refs: Vec<Reference>,
    /// Ground stations heard from, and when.
    pub gcs: Vec<(SocketAddr, Instant)>,
    pub text_id: u16,
    pub report: R,
}

fn mode_params(mode: FlightMode) -> [f32; 7] {
    let (main, sub) = mode.px4();
    [1.0, f32::from(main), f32::from(sub), 0.0, 0.0, 0.0, 0.0]
}

impl<R: FnMut(String)> Leader<R> {
    pub fn new(mut cfg: LeaderConfig, socket: UdpSocket, report: R) -> Self {
        let n = cfg.vehicles.len();
        let scenario = cfg.scenario.take();
        let (geometry, min_separation) = match &scenario {
            Some(s) => (
                s.formation.layout().geometry,
                FormParams::min_separation_of(&s.formation.plan().avoidance),
            ),
            // engaged from a ground station: the repulsion layer on by default, so a
            // follower closing up never flies into a vehicle that left and holds
            None => (cfg.geometry, Avoidance::default().min_separation),
        };
        let leader_index = scenario
            .as_ref()
            .and_then(|s| s.formation.layout().members.first().copied())
            .unwrap_or(0);
        let params = FormParams {
            geometry: FormationGeometry { ..geometry },
            leader: cfg.system_ids.get(leader_index).copied().unwrap_or(1),
            min_separation,
            enabled: scenario.is_some(),
        };
        let engage = cfg.engage && scenario.is_none();
        let framer = Framer::signed(cfg.signing.clone());
        let mut leader = Leader {
            phase: if scenario.is_some() {
                Phase::Setup
            } else {
                Phase::Idle
            },
            cfg,
            socket,
            framer,
            peers: vec![Peer::default(); n],
            clock: None,
            cmds: Requests::default(),
            scenario,
            formation: None,
            params,
            members: vec![true; n],
            streamed: vec![false; n],
            joining: vec![false; n],
            free: false,
            fast_target: None,
            restart: false,
            next_action: 0,
            fixes: Vec::with_capacity(n),
            refs: Vec::with_capacity(n),
            gcs: Vec::new(),
            text_id: 0,
            report,
        };
        if engage {
            leader.engage();
        }
        leader
    }

    /// Index of the vehicle with system id `sys`.
    pub fn index_of(&self, sys: u8) -> Option<usize> {
        (sys != 0)
            .then(|| self.cfg.system_ids.iter().position(|&s| s == sys))
            .flatten()
    }

    /// The system ids known so far.
    pub fn known_ids(&self) -> Vec<u8> {
        self.cfg
            .system_ids
            .iter()
            .copied()
            .filter(|&s| s != 0)
            .collect()
    }

    /// Vehicle time now, extrapolated from the latest telemetry.
    pub fn now(&self) -> Option<f64> {
        self.clock
            .map(|(t, at)| t + at.elapsed().as_secs_f64() * self.cfg.speed)
    }

    pub async fn send(&mut self, vehicle: usize, msg: &MavMessage) {
        let f = self.framer.frame(msg, vehicle_link(vehicle));
        if let Some(addr) = self.cfg.vehicles.get(vehicle).copied()
            && let Err(e) = self.socket.send_to(&f, addr).await
        {
            tracing::debug!("formation leader: send to {addr}: {e}");
        }
    }

    /// A datagram from `from`: a vehicle's telemetry, or a ground station's request.
    pub async fn datagram(&mut self, data: &[u8], from: SocketAddr) {
        let vehicle = self.cfg.vehicles.iter().position(|&a| a == from);
        let mut reader = MavlinkReader::new(data);
        for _ in 0..64 {
            let Ok(raw) = reader.read_any_raw_message::<MavMessage>() else {
                break;
            };
            let whole: &[u8] = match &raw {
                mavlink::MAVLinkMessageRaw::V2(r) => r.raw_bytes(),
                mavlink::MAVLinkMessageRaw::V1(_) => &[],
            };
            // with the swarm's key, only frames signed with it are read (vehicles' and
            // ground stations' alike), before anything in them is trusted
            if !self.framer.verify(whole) {
                continue;
            }
            let Ok(sys) = u8::try_from(raw.system_id()) else {
                continue;
            };
            let comp = raw.component_id();
            let Ok(msg) = MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) else {
                if vehicle.is_none()
                    && let Some((cmd, LEADER_SYSTEM, _)) =
                        command_header(raw.message_id(), raw.payload())
                {
                    let ack = self.framer.unsupported(cmd, (sys, comp));
                    let _ = self.socket.send_to(&ack, from).await;
                }
                continue;
            };
            match vehicle {
                Some(i) => self.vehicle_message(i, sys, comp, msg),
                None => self.gcs_message(from, sys, comp, msg).await,
            }
        }
    }

    fn vehicle_message(&mut self, i: usize, sys: u8, comp: u8, msg: MavMessage) {
        let Some(&known) = self.cfg.system_ids.get(i) else {
            return;
        };
        if known == 0 {
            // an external vehicle names itself with its autopilot's heartbeat
            if let MavMessage::HEARTBEAT(h) = &msg
                && comp == 1
                && h.autopilot != mav::MavAutopilot::MAV_AUTOPILOT_INVALID
                && !self.cfg.system_ids.contains(&sys)
                && let Some(s) = self.cfg.system_ids.get_mut(i)
            {
                *s = sys;
                if i == 0 && self.params.leader == 0 {
                    self.params.leader = sys;
                }
                (self.report)(format!(
                    "formation leader: {} is system {sys}",
                    self.cfg
                        .vehicles
                        .get(i)
                        .map(|a| a.to_string())
                        .unwrap_or_default()
                ));
            }
            return;
        }
        if sys != known {
            return;
        }
        let Some(peer) = self.peers.get_mut(i) else {
            return;
        };
        match msg {
            MavMessage::LOCAL_POSITION_NED(l) => {
                let t = f64::from(l.time_boot_ms) * 1e-3;
                if let Some((p, v)) = local_fix(&l) {
                    peer.fix = Some((p, v, Instant::now()));
                }
                if self.clock.is_none_or(|(c, _)| t >= c) {
                    self.clock = Some((t, Instant::now()));
                }
            }
            MavMessage::POSITION_TARGET_LOCAL_NED(p) => {
                peer.target_accel = target_acceleration(&p).map(|a| (a, Instant::now()));
            }
            MavMessage::HEARTBEAT(h) if comp == 1 => {
                let main = ((h.custom_mode >> 16) & 0xff) as u8;
                let sub = (h.custom_mode >> 24) as u8;
                peer.mode = FlightMode::from_px4(main, sub);
            }
            MavMessage::EXTENDED_SYS_STATE(x) => peer.landed = Some(x.landed_state),
            MavMessage::HOME_POSITION(h) => match local_origin(&h, &self.cfg.plane) {
                Some(o) => peer.origin = Some(o),
                None => (self.report)(format!(
                    "formation leader: system {known} sent a HOME_POSITION that is not a number, ignored"
                )),
            },
            MavMessage::COMMAND_ACK(a) => self.acked(i, known, &a),
            MavMessage::STATUSTEXT(s) => {
                let text = s
                    .text
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_owned();
                if s.severity as u8 <= mav::MavSeverity::MAV_SEVERITY_WARNING as u8 {
                    (self.report)(format!("vehicle {known}: {text}"));
                }
            }
            _ => {}
        }
    }

    fn acked(&mut self, i: usize, sys: u8, a: &mav::COMMAND_ACK_DATA) {
        if self.cmds.acked(i, a) {
            (self.report)(format!(
                "formation leader: vehicle {sys} refused {:?} ({:?})",
                a.command, a.result
            ));
        }
    }

    /// Asks `command` of vehicle `vehicle`, resent until ACKed (see [`Requests::ask`]).
    pub fn request(
        &mut self,
        vehicle: usize,
        purpose: Purpose,
        command: mav::MavCmd,
        params: [f32; 7],
    ) {
        self.cmds.ask(vehicle, purpose, command, params);
    }

    /// DO_SET_MODE `mode` on vehicle `vehicle`.
    pub fn request_mode(&mut self, vehicle: usize, mode: FlightMode) {
        self.request(
            vehicle,
            Purpose::Mode,
            mav::MavCmd::MAV_CMD_DO_SET_MODE,
            mode_params(mode),
        );
    }

    /// The outcome of the latest `purpose` request to `vehicle` (see [`Requests::status`]).
    pub fn status(&self, vehicle: usize, purpose: Purpose) -> Option<Option<bool>> {
        self.cmds.status(vehicle, purpose)
    }

    /// Sends the requests that are due.
    pub async fn drive(&mut self) {
        for (v, c, params) in self.cmds.due() {
            let sys = self.cfg.system_ids.get(v).copied().unwrap_or(0);
            self.send(v, &command_long(sys, c, params)).await;
        }
    }

    pub async fn act(&mut self, a: &LeaderAction) {
        match a {
            LeaderAction::Param {
                vehicle,
                name,
                value,
            } => {
                if let Some(&sys) = self.cfg.system_ids.get(*vehicle) {
                    self.send(*vehicle, &param_set(sys, name, *value)).await;
                }
            }
            LeaderAction::Command {
                vehicle,
                command,
                params,
            } => self.request(*vehicle, Purpose::Timeline, *command, *params),
        }
    }

    /// Vehicle time since `at` (wall time × the swarm's speed), s.
    fn age(&self, at: Instant) -> f64 {
        at.elapsed().as_secs_f64() * self.cfg.speed
    }

    /// Vehicle `i`'s trajectory-setpoint acceleration if it arrived within
    /// [`MAX_EXTRAPOLATION`] (zero otherwise: nothing is fed forward that is not known).
    pub fn target_accel(&self, i: usize) -> Vector3<f64> {
        match self.peers.get(i).and_then(|p| p.target_accel) {
            Some((a, at)) if self.age(at) <= MAX_EXTRAPOLATION => a,
            _ => Vector3::zeros(),
        }
    }

    /// Every vehicle's world-frame fix now, extrapolated from its latest telemetry; `false`
    /// until every vehicle has a home and a fix.
    pub fn world_fixes(&mut self) -> bool {
        self.fixes.clear();
        for p in &self.peers {
            let (Some(o), Some((pos, vel, at))) = (p.origin, p.fix) else {
                return false;
            };
            let age = self.age(at).min(MAX_EXTRAPOLATION);
            self.fixes.push(VehicleFix {
                position: o + pos + vel * age,
                velocity: vel,
            });
        }
        true
    }

    /// Asks vehicle `i` for message `id` every `us` µs (0: its default rate).
    async fn message_interval(&mut self, i: usize, id: f32, us: f32) {
        let Some(&sys) = self.cfg.system_ids.get(i).filter(|&&s| s != 0) else {
            return;
        };
        let msg = command_long(
            sys,
            mav::MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            [id, us, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        self.send(i, &msg).await;
    }

    /// Once a second: the heartbeat to every vehicle and ground station, the telemetry the
    /// leader needs while it flies, forgotten ground stations and answered commands.
    pub async fn housekeeping(&mut self) {
        let hb = self.framer.frame(&heartbeat(), GCS_LINK);
        self.gcs.retain(|(_, at)| at.elapsed() < GCS_TIMEOUT);
        for to in self.gcs_targets() {
            let _ = self.socket.send_to(&hb, to).await;
        }
        self.cmds.prune();
        let flying = self.phase != Phase::Idle;
        let lead = self.free_leader().filter(|_| flying);
        if let Some(old) = self.fast_target.filter(|&o| Some(o) != lead) {
            // its default rate again
            self.message_interval(old, POSITION_TARGET_LOCAL_NED, 0.0)
                .await;
        }
        self.fast_target = lead;
        if let Some(l) = lead {
            self.message_interval(l, POSITION_TARGET_LOCAL_NED, FIX_INTERVAL_US)
                .await;
        }
        for i in 0..self.cfg.vehicles.len() {
            let sys = self.cfg.system_ids.get(i).copied().unwrap_or(0);
            self.send(i, &heartbeat()).await;
            if sys == 0 {
                continue;
            }
            if flying {
                for (id, us) in [
                    (LOCAL_POSITION_NED, FIX_INTERVAL_US),
                    (EXTENDED_SYS_STATE, STATE_INTERVAL_US),
                ] {
                    self.message_interval(i, id, us).await;
                }
            }
            if self.peers.get(i).is_some_and(|p| p.origin.is_none()) {
                let msg = command_long(
                    sys,
                    mav::MavCmd::MAV_CMD_REQUEST_MESSAGE,
                    [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                );
                self.send(i, &msg).await;
            }
        }
    }

    /// Where the leader's own messages go: every ground station heard from, and 14550.
    pub fn gcs_targets(&self) -> Vec<SocketAddr> {
        let mut to: Vec<SocketAddr> = self.gcs.iter().map(|(a, _)| *a).collect();
        if let Some(g) = self.cfg.gcs
            && !to.contains(&g)
        {
            to.push(g);
        }
        to
    }
}
