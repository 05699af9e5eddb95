//! The formation leader (DESIGN.md §5): a MAVLink component of its own that reaches the
//! vehicles only as a peer over their GCS sockets, like any ground station would. It reads
//! their telemetry, puts every vehicle in the shared world frame, runs the pure
//! [`Formation`] each tick and streams each vehicle its setpoint in its own local frame.
//! It arms, hands the vehicles to OFFBOARD, plays a timeline of parameter sets and commands
//! (wind, faults) and, when the flight ends, puts every vehicle in Hold.
//!
//! This is a thin async shell: the formation logic is [`crate::formation`], the messages are
//! [`super::leader_msgs`].

use super::leader_msgs::{
    Framer, ParamValue, command_long, heartbeat, local_fix, local_origin, param_set, setpoint,
};
use crate::formation::{Formation, Reference, VehicleFix};
use crate::vehicle::{FlightMode, TangentPlane};
use mavlink::dialects::common::{self as mav, MavMessage};
use mavlink::{MavlinkReader, Message};
use nalgebra::Vector3;
use std::net::{IpAddr, SocketAddr};
use std::time::{Duration, Instant};
use tokio::net::UdpSocket;
use tokio::sync::watch;

/// The dialect's command ids, so callers name [`LeaderAction::Command`]s without depending on
/// the MAVLink crate themselves.
pub use mavlink::dialects::common::MavCmd;

/// Something the leader tells one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub enum LeaderAction {
    /// PARAM_SET (e.g. the simulation host's SIM_* wind parameters).
    Param {
        /// Vehicle index.
        vehicle: usize,
        /// Parameter name.
        name: String,
        /// Its new value.
        value: ParamValue,
    },
    /// COMMAND_LONG, resent until ACKed (e.g. MAV_CMD_INJECT_FAILURE).
    Command {
        /// Vehicle index.
        vehicle: usize,
        /// The command.
        command: mav::MavCmd,
        /// Its seven parameters.
        params: [f32; 7],
    },
}

/// An action at a scenario time.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedAction {
    /// Scenario time, s (0 = every vehicle armed).
    pub at: f64,
    /// What.
    pub action: LeaderAction,
}

/// What the leader flies and where the vehicles are.
#[derive(Debug, Clone)]
pub struct LeaderConfig {
    /// Each vehicle's GCS socket (PX4's 18570+i), index order.
    pub vehicles: Vec<SocketAddr>,
    /// Each vehicle's system id, index order.
    pub system_ids: Vec<u8>,
    /// Where ground stations listen (14550): the leader's heartbeat goes there too, so a
    /// ground station sees the component.
    pub gcs: Option<SocketAddr>,
    /// Address of the leader's own (ephemeral) socket.
    pub bind: IpAddr,
    /// The shared world frame's geodetic origin.
    pub plane: TangentPlane,
    /// Simulated seconds per real second, to extrapolate vehicle time between telemetry.
    pub speed: f64,
    /// Setpoint rate, Hz of vehicle time (≥ 50).
    pub rate_hz: f64,
    /// Actions before arming (wind, enabling failure injection).
    pub setup: Vec<LeaderAction>,
    /// Actions during the flight, in time order.
    pub timeline: Vec<TimedAction>,
    /// Scenario length, s: afterwards every vehicle holds.
    pub duration: f64,
}

/// Why the leader could not fly.
#[derive(Debug, thiserror::Error)]
pub enum LeaderError {
    /// Its socket could not be bound.
    #[error("formation leader: binding {0}: {1}")]
    Bind(SocketAddr, std::io::Error),
    /// The configuration does not describe a flight.
    #[error("formation leader: {0}")]
    Config(String),
}

/// Telemetry rate the leader asks of each vehicle's GCS link for the fixes it needs, µs.
const FIX_INTERVAL_US: f32 = 10_000.0;
/// Extrapolation of a fix beyond this age is not trusted, s.
const MAX_EXTRAPOLATION: f64 = 0.1;
/// Rate of EXTENDED_SYS_STATE the leader asks for, to see the motors spooled up, µs.
const STATE_INTERVAL_US: f32 = 50_000.0;
/// Climb rate of the ground setpoints before scenario time 0, m/s: just enough for the
/// vehicle to count it as a wish to fly, so its motors spool up at arming while the
/// position stays on the ground.
const LIFT_NUDGE: f64 = 0.15;
/// A command not ACKed is resent after this long.
const RESEND: Duration = Duration::from_millis(300);
/// ... this many times at most.
const MAX_TRIES: u32 = 20;

#[derive(Debug, Default, Clone)]
struct Peer {
    origin: Option<Vector3<f64>>,
    fix: Option<(Vector3<f64>, Vector3<f64>, f64)>,
    /// MAV_LANDED_STATE of the latest EXTENDED_SYS_STATE.
    landed: Option<mav::MavLandedState>,
}

#[derive(Debug, Clone)]
struct Pending {
    vehicle: usize,
    command: mav::MavCmd,
    params: [f32; 7],
    sent: Option<Instant>,
    tries: u32,
    result: Option<bool>,
}

impl Pending {
    fn new(vehicle: usize, command: mav::MavCmd, params: [f32; 7]) -> Self {
        Pending {
            vehicle,
            command,
            params,
            sent: None,
            tries: 0,
            result: None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    /// Waiting for every vehicle's home and first fix.
    Setup,
    /// Streaming ground setpoints, asking for OFFBOARD then arming.
    Engaging,
    /// Flying the formation since vehicle time `t0`.
    Flying { t0: f64 },
    /// Asking every vehicle to hold.
    Holding { t0: f64 },
    /// Idle (heartbeat only).
    Done,
}

struct Leader<R> {
    cfg: LeaderConfig,
    formation: Formation,
    socket: UdpSocket,
    framer: Framer,
    peers: Vec<Peer>,
    /// Latest vehicle time seen (s) and when.
    clock: Option<(f64, Instant)>,
    phase: Phase,
    mode: Vec<Pending>,
    arm: Vec<Pending>,
    hold: Vec<Pending>,
    timeline: Vec<Pending>,
    next_action: usize,
    fixes: Vec<VehicleFix>,
    refs: Vec<Reference>,
    report: R,
}

fn mode_params(mode: FlightMode) -> [f32; 7] {
    let (main, sub) = mode.px4();
    [1.0, f32::from(main), f32::from(sub), 0.0, 0.0, 0.0, 0.0]
}

impl<R: FnMut(String)> Leader<R> {
    fn index_of(&self, sys: u8) -> Option<usize> {
        self.cfg.system_ids.iter().position(|&s| s == sys)
    }

    fn now(&self) -> Option<f64> {
        self.clock
            .map(|(t, at)| t + at.elapsed().as_secs_f64() * self.cfg.speed)
    }

    async fn send(&mut self, vehicle: usize, msg: &MavMessage) {
        let f = self.framer.frame(msg);
        if let Some(addr) = self.cfg.vehicles.get(vehicle).copied()
            && let Err(e) = self.socket.send_to(&f, addr).await
        {
            tracing::debug!("formation leader: send to {addr}: {e}");
        }
    }

    async fn datagram(&mut self, data: &[u8]) {
        let mut reader = MavlinkReader::new(data);
        for _ in 0..64 {
            let Ok(raw) = reader.read_any_raw_message::<MavMessage>() else {
                break;
            };
            let Ok(sys) = u8::try_from(raw.system_id()) else {
                continue;
            };
            let Some(i) = self.index_of(sys) else {
                continue;
            };
            let Ok(msg) = MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) else {
                continue;
            };
            self.message(i, msg);
        }
    }

    fn message(&mut self, i: usize, msg: MavMessage) {
        match msg {
            MavMessage::LOCAL_POSITION_NED(l) => {
                let t = f64::from(l.time_boot_ms) * 1e-3;
                if let Some((p, v)) = local_fix(&l) {
                    self.peers[i].fix = Some((p, v, t));
                }
                if self.clock.is_none_or(|(c, _)| t >= c) {
                    self.clock = Some((t, Instant::now()));
                }
            }
            MavMessage::EXTENDED_SYS_STATE(x) => self.peers[i].landed = Some(x.landed_state),
            MavMessage::HOME_POSITION(h) => match local_origin(&h, &self.cfg.plane) {
                Some(o) => self.peers[i].origin = Some(o),
                None => (self.report)(format!(
                    "formation leader: vehicle {} sent a HOME_POSITION that is not a number, ignored",
                    i + 1
                )),
            },
            MavMessage::COMMAND_ACK(a) => {
                let ok = a.result == mav::MavResult::MAV_RESULT_ACCEPTED;
                let temporary = matches!(
                    a.result,
                    mav::MavResult::MAV_RESULT_TEMPORARILY_REJECTED
                        | mav::MavResult::MAV_RESULT_IN_PROGRESS
                );
                for list in [
                    &mut self.mode,
                    &mut self.arm,
                    &mut self.hold,
                    &mut self.timeline,
                ] {
                    for p in list
                        .iter_mut()
                        .filter(|p| p.vehicle == i && p.command == a.command && p.result.is_none())
                    {
                        if ok {
                            p.result = Some(true);
                        } else if !temporary {
                            p.result = Some(false);
                            (self.report)(format!(
                                "formation leader: vehicle {} refused {:?} ({:?})",
                                i + 1,
                                a.command,
                                a.result
                            ));
                        }
                    }
                }
            }
            MavMessage::STATUSTEXT(s) => {
                let text = s
                    .text
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_owned();
                if s.severity as u8 <= mav::MavSeverity::MAV_SEVERITY_WARNING as u8 {
                    (self.report)(format!("vehicle {}: {text}", i + 1));
                }
            }
            _ => {}
        }
    }

    /// Sends what is due of `list` (first send, or a resend after [`RESEND`]).
    async fn drive(&mut self, which: fn(&mut Self) -> &mut Vec<Pending>) {
        let mut out = Vec::new();
        for p in which(self).iter_mut() {
            if p.result.is_some() || p.sent.is_some_and(|s| s.elapsed() < RESEND) {
                continue;
            }
            if p.tries >= MAX_TRIES {
                p.result = Some(false);
                continue;
            }
            p.tries += 1;
            p.sent = Some(Instant::now());
            out.push((p.vehicle, p.command, p.params));
        }
        for (v, c, params) in out {
            let sys = self.cfg.system_ids[v];
            self.send(v, &command_long(sys, c, params)).await;
        }
    }

    async fn act(&mut self, a: &LeaderAction) {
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
            } => self
                .timeline
                .push(Pending::new(*vehicle, *command, *params)),
        }
    }

    /// Every vehicle's world-frame fix at vehicle time `now`, extrapolated from its latest
    /// telemetry; `None` until every vehicle has a home and a fix.
    fn world_fixes(&mut self, now: f64) -> bool {
        self.fixes.clear();
        for p in &self.peers {
            let (Some(o), Some((pos, vel, t))) = (p.origin, p.fix) else {
                return false;
            };
            let age = (now - t).clamp(0.0, MAX_EXTRAPOLATION);
            self.fixes.push(VehicleFix {
                position: o + pos + vel * age,
                velocity: vel,
            });
        }
        true
    }

    /// Streams every vehicle its reference at scenario time `t` (vehicle time `now`); with
    /// `nudge`, a climb-rate wish of [`LIFT_NUDGE`] on top (before scenario time 0).
    async fn stream(&mut self, t: f64, now: f64, nudge: bool) {
        let fixes = std::mem::take(&mut self.fixes);
        self.formation.commands(t, &fixes, &mut self.refs);
        self.fixes = fixes;
        if nudge {
            for r in &mut self.refs {
                r.velocity.z = r.velocity.z.min(-LIFT_NUDGE);
            }
        }
        let boot_ms = (now * 1e3).max(0.0) as u32;
        for i in 0..self.refs.len() {
            let Some(origin) = self.peers[i].origin else {
                continue;
            };
            let msg = setpoint(self.cfg.system_ids[i], boot_ms, &self.refs[i], 0.0, &origin);
            self.send(i, &msg).await;
        }
    }

    async fn tick(&mut self) {
        let Some(now) = self.now() else { return };
        let have = self.world_fixes(now);
        match self.phase {
            Phase::Setup => {
                if have {
                    (self.report)("formation leader: every vehicle seen, engaging".into());
                    for a in std::mem::take(&mut self.cfg.setup) {
                        self.act(&a).await;
                    }
                    self.phase = Phase::Engaging;
                }
            }
            Phase::Engaging => {
                self.stream(0.0, now, true).await;
                self.drive(|s| &mut s.mode).await;
                let ready: Vec<usize> = (0..self.mode.len())
                    .filter(|&i| self.mode[i].result == Some(true))
                    .filter(|&i| !self.arm.iter().any(|p| p.vehicle == i))
                    .collect();
                for i in ready {
                    self.arm.push(Pending::new(
                        i,
                        mav::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    ));
                }
                self.drive(|s| &mut s.arm).await;
                let n = self.cfg.vehicles.len();
                // scenario time 0: every vehicle armed with its motors spooled up and its
                // controller in charge (IN_AIR in OFFBOARD), the state `x4 sim` starts in
                let spooled = self
                    .peers
                    .iter()
                    .all(|p| p.landed == Some(mav::MavLandedState::MAV_LANDED_STATE_IN_AIR));
                if self.arm.len() == n && self.arm.iter().all(|p| p.result == Some(true)) && spooled
                {
                    (self.report)(format!(
                        "formation leader: {n} vehicles armed in OFFBOARD, scenario time 0 = vehicle time {now:.3} s"
                    ));
                    self.phase = Phase::Flying { t0: now };
                }
            }
            Phase::Flying { t0 } => {
                let t = now - t0;
                while let Some(a) = self.cfg.timeline.get(self.next_action).cloned() {
                    if a.at > t {
                        break;
                    }
                    self.act(&a.action).await;
                    self.next_action += 1;
                }
                self.drive(|s| &mut s.timeline).await;
                if have {
                    self.stream(t, now, false).await;
                }
                if t >= self.cfg.duration {
                    (self.report)("formation leader: scenario over, every vehicle holds".into());
                    self.hold = (0..self.cfg.vehicles.len())
                        .map(|i| {
                            Pending::new(
                                i,
                                mav::MavCmd::MAV_CMD_DO_SET_MODE,
                                mode_params(FlightMode::Hold),
                            )
                        })
                        .collect();
                    self.phase = Phase::Holding { t0 };
                }
            }
            Phase::Holding { t0 } => {
                self.drive(|s| &mut s.timeline).await;
                self.drive(|s| &mut s.hold).await;
                if self.hold.iter().all(|p| p.result.is_some()) {
                    self.phase = Phase::Done;
                } else if have {
                    self.stream(now - t0, now, false).await;
                }
            }
            Phase::Done => {}
        }
    }

    async fn housekeeping(&mut self) {
        let hb = self.framer.frame(&heartbeat());
        if let Some(g) = self.cfg.gcs {
            let _ = self.socket.send_to(&hb, g).await;
        }
        for i in 0..self.cfg.vehicles.len() {
            let sys = self.cfg.system_ids[i];
            self.send(i, &heartbeat()).await;
            if self.phase == Phase::Setup {
                let (no_fix, no_origin) =
                    (self.peers[i].fix.is_none(), self.peers[i].origin.is_none());
                if no_fix || self.clock.is_none() {
                    for (id, us) in [(32.0, FIX_INTERVAL_US), (245.0, STATE_INTERVAL_US)] {
                        let msg = command_long(
                            sys,
                            mav::MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                            [id, us, 0.0, 0.0, 0.0, 0.0, 0.0],
                        );
                        self.send(i, &msg).await;
                    }
                }
                if no_origin {
                    let msg = command_long(
                        sys,
                        mav::MavCmd::MAV_CMD_REQUEST_MESSAGE,
                        [242.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    );
                    self.send(i, &msg).await;
                }
            }
        }
    }
}

/// Flies `formation` with the vehicles of `cfg` until the flight is over and `stop` turns
/// true (the leader keeps its heartbeat until then); `report` gets what happened, for the
/// console.
pub async fn fly(
    cfg: LeaderConfig,
    formation: Formation,
    mut stop: watch::Receiver<bool>,
    report: impl FnMut(String),
) -> Result<(), LeaderError> {
    let n = cfg.vehicles.len();
    if n == 0 || cfg.system_ids.len() != n {
        return Err(LeaderError::Config(format!(
            "{n} vehicle sockets but {} system ids",
            cfg.system_ids.len()
        )));
    }
    if !(cfg.rate_hz.is_finite() && cfg.rate_hz > 0.0 && cfg.speed.is_finite() && cfg.speed > 0.0) {
        return Err(LeaderError::Config(format!(
            "rate {} Hz and speed {} must be positive",
            cfg.rate_hz, cfg.speed
        )));
    }
    let here = SocketAddr::new(cfg.bind, 0);
    let socket = UdpSocket::bind(here)
        .await
        .map_err(|e| LeaderError::Bind(here, e))?;
    let period =
        Duration::from_secs_f64(1.0 / (cfg.rate_hz * cfg.speed)).max(Duration::from_micros(500));
    let mut leader = Leader {
        mode: (0..n)
            .map(|i| {
                Pending::new(
                    i,
                    mav::MavCmd::MAV_CMD_DO_SET_MODE,
                    mode_params(FlightMode::Offboard),
                )
            })
            .collect(),
        cfg,
        formation,
        socket,
        framer: Framer::default(),
        peers: vec![Peer::default(); n],
        clock: None,
        phase: Phase::Setup,
        arm: Vec::new(),
        hold: Vec::new(),
        timeline: Vec::new(),
        next_action: 0,
        fixes: Vec::with_capacity(n),
        refs: Vec::with_capacity(n),
        report,
    };
    let mut ticks = tokio::time::interval(period);
    ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut house = tokio::time::interval(Duration::from_secs(1));
    let mut buf = vec![0u8; 65_536];
    loop {
        tokio::select! {
            r = leader.socket.recv_from(&mut buf) => match r {
                Ok((len, _)) => {
                    let data = buf[..len].to_vec();
                    leader.datagram(&data).await;
                }
                Err(e) => tracing::debug!("formation leader: receive: {e}"),
            },
            _ = ticks.tick() => leader.tick().await,
            _ = house.tick() => leader.housekeeping().await,
            r = stop.changed() => {
                if r.is_err() || *stop.borrow() {
                    return Ok(());
                }
            }
        }
    }
}
