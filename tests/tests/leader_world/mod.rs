//! The formation leader's core flying a [`SitlWorld`] without sockets: every message it
//! queues is framed, parsed back and handed to the vehicle as its GCS link would (the same
//! translation to vehicle commands, the same COMMAND_ACK frames), and every vehicle's
//! telemetry goes back to it at the rates it asks, all on the world's own clock. Nothing
//! waits on a thread or a socket, so every flight and every figure is deterministic.

#![allow(dead_code)]

use autopilot::hal::TimeUs;
use autopilot::link::frames::{ack_result, command_ack, encode};
use autopilot::link::heartbeats::classify;
use autopilot::link::host::HostBus;
use autopilot::link::host::{Outgoing, ReplyTo, Request, VehicleLink, bus};
use autopilot::link::inbound::{Inbound, ReplyKind, addressed_to, translate};
use autopilot::link::mav_cmd::LinkCommand;
use autopilot::link::outbound::{heartbeat, home_position, status_text, stream};
use autopilot::link::rates::{LinkKind, ids};
use autopilot::link::setpoints::SenderClock;
use autopilot::vehicle::{TangentPlane, Telemetry, VehicleCommand, VehicleEvent};
use mavlink::dialects::common::{self as mav, MavMessage};
use mavlink::{MavlinkReader, Message};
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};
use std::net::SocketAddr;
use std::sync::Arc;
use tokio::sync::broadcast;
use x4_leader::{LEADER_COMPONENT, LEADER_SYSTEM, Leader, LeaderConfig, Payload, Transmit};

/// A ground station's address, as the leader sees it.
pub const GCS: &str = "127.0.0.1:14550";

/// The vehicle-side rates of the telemetry the leader reads, in world steps of 1 ms.
const FIX_EVERY: u64 = 10;
const STATE_EVERY: u64 = 50;
const HEARTBEAT_EVERY: u64 = 1000;

/// Where vehicle `i`'s GCS socket would be (PX4's 18570+i).
pub fn vehicle_addr(i: usize) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 18570 + i as u16))
}

/// One vehicle's GCS link, without its socket.
struct Link {
    link: VehicleLink,
    outbox: broadcast::Receiver<Arc<Outgoing>>,
    seq: u8,
}

/// A swarm in the SITL world and the leader's core flying it.
pub struct LeaderWorld {
    /// The physics and the vehicles.
    pub world: SitlWorld,
    host: HostBus,
    links: Vec<Link>,
    plane: TangentPlane,
    /// The leader under test.
    pub leader: Leader,
    /// Whether the leader is ticked and heard (false: it has died).
    pub leader_alive: bool,
    /// Every message the leader sent to the ground station, in order.
    pub to_gcs: Vec<MavMessage>,
    /// Every line the leader reported.
    pub reports: Vec<String>,
    steps: u64,
    period_steps: u64,
}

impl LeaderWorld {
    /// `n` vehicles on the ground at their default starts; the leader configured by
    /// `configure` from the defaults for them (shared clock, ground station at [`GCS`]).
    pub fn new(n: usize, configure: impl FnOnce(&mut LeaderConfig)) -> Self {
        let opts = SitlOptions {
            vehicles: n,
            ..SitlOptions::default()
        };
        let mut world = SitlWorld::new(&opts);
        let (links, host) = bus(&world.initial_telemetry());
        let links = links
            .into_iter()
            .map(|link| Link {
                outbox: link.outbox.subscribe(),
                link,
                seq: 0,
            })
            .collect();
        let mut cfg =
            LeaderConfig::for_vehicles((0..n).map(vehicle_addr).collect(), (1..=n as u8).collect());
        cfg.plane = opts.plane;
        cfg.shared_clock = vec![true; n];
        cfg.gcs = Some(GCS.parse().unwrap());
        configure(&mut cfg);
        let period_steps = (1000.0 / cfg.rate_hz).round() as u64;
        LeaderWorld {
            world,
            host,
            links,
            plane: opts.plane,
            leader: Leader::new(cfg),
            leader_alive: true,
            to_gcs: Vec::new(),
            reports: Vec::new(),
            steps: 0,
            period_steps,
        }
    }

    /// The world's time, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * 1e-3
    }

    /// Vehicle `i`'s latest telemetry.
    pub fn tel(&self, i: usize) -> Telemetry {
        *self.links[i].link.telemetry.borrow()
    }

    /// The distance between vehicles `a` and `b`, m.
    pub fn distance(&self, a: usize, b: usize) -> f64 {
        (self.tel(a).position - self.tel(b).position).norm()
    }

    /// A message from the ground station (system 255, component 190) to the leader.
    pub fn gcs_says(&mut self, msg: MavMessage) {
        let now = TimeUs(self.steps * 1000);
        let bytes = encode(255, 190, 0, &msg);
        for m in parse(&bytes) {
            self.leader
                .on_message(&m.1, GCS.parse().unwrap(), (m.0, 190), now);
        }
        self.deliver();
    }

    /// Runs the world for `seconds`; `each` sees the world after every step.
    pub fn run(&mut self, seconds: f64, mut each: impl FnMut(&LeaderWorld)) {
        let steps = (seconds * 1000.0).round() as u64;
        for _ in 0..steps {
            self.step();
            each(self);
        }
    }

    fn step(&mut self) {
        let now = TimeUs(self.steps * 1000);
        if self.leader_alive && self.steps.is_multiple_of(self.period_steps) {
            self.leader.tick(now);
            self.deliver();
        }
        self.world.step(&mut self.host);
        self.steps += 1;
        let now = TimeUs(self.steps * 1000);
        for i in 0..self.links.len() {
            for msg in self.vehicle_says(i) {
                if self.leader_alive {
                    let sys = self.tel(i).system_id;
                    self.leader.on_message(&msg, vehicle_addr(i), (sys, 1), now);
                }
            }
        }
        if self.leader_alive {
            self.deliver();
        }
    }

    /// Hands what the leader queued to its addressees.
    fn deliver(&mut self) {
        let out: Vec<Transmit> = self.leader.transmits().collect();
        self.reports.extend(self.leader.reports());
        for t in out {
            let Payload::Message(msg) = t.payload else {
                continue;
            };
            match (0..self.links.len()).find(|&i| vehicle_addr(i) == t.to) {
                Some(i) => self.vehicle_hears(i, &msg),
                None => self.to_gcs.push(*msg),
            }
        }
    }

    /// Vehicle `i`'s GCS link receives `msg` from the leader, through a real frame.
    fn vehicle_hears(&mut self, i: usize, msg: &MavMessage) {
        let bytes = encode(LEADER_SYSTEM, LEADER_COMPONENT, 0, msg);
        let t = self.tel(i);
        for (sys, msg) in parse(&bytes) {
            if !addressed_to(&msg, t.system_id) {
                continue;
            }
            let reply = |kind| ReplyTo {
                link: LinkKind::Gcs,
                peer: SocketAddr::from(([127, 0, 0, 1], 14530)),
                system: sys,
                component: LEADER_COMPONENT,
                kind,
            };
            if let MavMessage::HEARTBEAT(h) = &msg {
                if let Some(kind) = classify(h, sys, LEADER_SYSTEM) {
                    self.request(i, VehicleCommand::Heartbeat(kind), reply(ReplyKind::Silent));
                }
                continue;
            }
            match translate(&msg, SenderClock::Vehicle, &t, &self.plane) {
                Inbound::Vehicle(command, kind) => self.request(i, command, reply(kind)),
                Inbound::Link(LinkCommand::RequestMessage {
                    command,
                    message: 242,
                }) => {
                    self.ack(i, command, 0);
                    let home = home_position(&t, &self.plane);
                    self.leader_hears(i, &home);
                }
                Inbound::Link(LinkCommand::SetInterval { .. }) => {
                    self.ack(i, mav::MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL as u16, 0);
                }
                _ => {}
            }
        }
    }

    fn request(&mut self, i: usize, command: VehicleCommand, reply: ReplyTo) {
        let req = Request {
            vehicle: i,
            command,
            reply,
        };
        self.links[i].link.requests.try_send(req).unwrap();
    }

    /// A COMMAND_ACK from vehicle `i`, framed as its link frames it.
    fn ack(&mut self, i: usize, command: u16, result: u8) {
        let sys = self.tel(i).system_id;
        let l = &mut self.links[i];
        l.seq = l.seq.wrapping_add(1);
        let bytes = command_ack(
            sys,
            l.seq,
            command,
            result,
            (LEADER_SYSTEM, LEADER_COMPONENT),
        );
        let now = TimeUs(self.steps * 1000);
        for (_, m) in parse(&bytes) {
            if self.leader_alive {
                self.leader.on_message(&m, vehicle_addr(i), (sys, 1), now);
            }
        }
    }

    fn leader_hears(&mut self, i: usize, msg: &MavMessage) {
        if self.leader_alive {
            let sys = self.tel(i).system_id;
            let now = TimeUs(self.steps * 1000);
            self.leader.on_message(msg, vehicle_addr(i), (sys, 1), now);
        }
    }

    /// What vehicle `i`'s GCS link sends after the step just flown: the answers and events
    /// of the host, and the streams the leader reads.
    fn vehicle_says(&mut self, i: usize) -> Vec<MavMessage> {
        let t = self.tel(i);
        let mut out = Vec::new();
        while let Ok(o) = self.links[i].outbox.try_recv() {
            match o.as_ref() {
                Outgoing::Reply(to, resp) => {
                    if let ReplyKind::CommandAck(cmd) = to.kind {
                        let l = &mut self.links[i];
                        l.seq = l.seq.wrapping_add(1);
                        let bytes = command_ack(
                            t.system_id,
                            l.seq,
                            cmd,
                            ack_result(resp),
                            (to.system, to.component),
                        );
                        out.extend(parse(&bytes).into_iter().map(|(_, m)| m));
                    }
                }
                Outgoing::Event(VehicleEvent::StateChanged) => {
                    out.push(heartbeat(&t));
                    out.extend(stream(ids::EXTENDED_SYS_STATE, &t, &self.plane, 0));
                }
                Outgoing::Event(VehicleEvent::StatusText(sev, text)) => {
                    out.extend(status_text(*sev, text, 1));
                }
                Outgoing::Event(_) => {}
            }
        }
        let s = self.steps;
        if s.is_multiple_of(FIX_EVERY) {
            out.extend(stream(ids::LOCAL_POSITION_NED, &t, &self.plane, 0));
        }
        if s.is_multiple_of(STATE_EVERY) {
            out.extend(stream(ids::EXTENDED_SYS_STATE, &t, &self.plane, 0));
        }
        if s.is_multiple_of(HEARTBEAT_EVERY) {
            out.push(heartbeat(&t));
        }
        out
    }
}

/// The messages of a datagram and their senders' system ids.
fn parse(bytes: &[u8]) -> Vec<(u8, MavMessage)> {
    let mut reader = MavlinkReader::new(bytes);
    let mut out = Vec::new();
    while let Ok(raw) = reader.read_any_raw_message::<MavMessage>() {
        if let Ok(m) = MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
            out.push((raw.system_id() as u8, m));
        }
    }
    out
}

/// COMMAND_LONG `command` with `param1` from the ground station to the leader.
pub fn leader_command(command: mav::MavCmd, param1: f32) -> MavMessage {
    MavMessage::COMMAND_LONG(mav::COMMAND_LONG_DATA {
        command,
        param1,
        target_system: LEADER_SYSTEM,
        target_component: LEADER_COMPONENT,
        ..Default::default()
    })
}

/// PARAM_SET of the leader's real parameter `name`.
pub fn leader_param(name: &str, value: f32) -> MavMessage {
    MavMessage::PARAM_SET(mav::PARAM_SET_DATA {
        param_value: value,
        target_system: LEADER_SYSTEM,
        target_component: LEADER_COMPONENT,
        param_id: name.into(),
        param_type: mav::MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

/// The ACK results the ground station got for `command`.
pub fn acks(world: &LeaderWorld, command: mav::MavCmd) -> Vec<mav::MavResult> {
    world
        .to_gcs
        .iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_ACK(a) if a.command == command => Some(a.result),
            _ => None,
        })
        .collect()
}
