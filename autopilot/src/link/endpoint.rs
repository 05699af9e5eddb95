//! One link of one vehicle: a bound UDP socket, its peers, its streams and its mission
//! transfers. Datagrams are decoded one by one (MAVLink 1 or 2, malformed bytes skipped),
//! requests go to the host without waiting, replies go to the asker, events to all. The
//! telemetry streams are sent by [`super::streamer`] on the vehicle's clock; the endpoint
//! keeps their rates ([`StreamTap`]) and tells the streamer where its peers are.

use super::due::StreamTap;
use super::frames::{command_ack, encode};
use super::heartbeats::{HeartbeatGate, classify};
use super::host::{Outgoing, ReplyTo, Request, VehicleLink};
use super::inbound::{Decoded, Inbound, ReplyKind, addressed_to, decode_datagram_with, translate};
use super::latest::LatestTelemetry;
use super::outbound::AUTOPILOT_COMPONENT;
use super::outlet::Outlet;
use super::peers::PeerTable;
use super::rates::LinkKind;
use super::setpoints::SenderClock;
use super::transfer::Transfers;
use crate::vehicle::{TangentPlane, Telemetry, VehicleCommand};
use mavlink::dialects::common::MavMessage;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::net::UdpSocket;
use tokio::sync::{broadcast, watch};

/// How often the endpoint looks after its housekeeping: transfer retries (every 500 ms),
/// silent peers, the log's flush. Telemetry does not wait on it.
const TICK: Duration = Duration::from_millis(50);

/// How often a log download sends its next replies (only while one is under way).
const LOG_TICK: Duration = Duration::from_millis(2);

/// Log replies sent per [`LOG_TICK`] at most: 8 LOG_DATA every 2 ms is 360 kB/s of log, a
/// few times the telemetry streams, which keep their rates beside it.
const LOG_BURST: usize = 8;

/// What one endpoint needs to know.
#[derive(Debug, Clone)]
pub struct EndpointConfig {
    /// Vehicle index.
    pub index: usize,
    /// API or GCS.
    pub kind: LinkKind,
    /// Where telemetry is pushed without waiting to be asked.
    pub push: SocketAddr,
    /// Geodetic origin.
    pub plane: TangentPlane,
    /// The swarm's MAVLink 2 signing (shared by every link; off without a key).
    pub signing: Arc<super::signing::Signing>,
    /// The formation leader's system id: whose heartbeats keep the leader-loss failsafe
    /// quiet.
    pub leader_system: u8,
    /// The vehicle's FTP sandbox folder and the files it serves from memory.
    pub files: Arc<VehicleFiles>,
}

/// What one vehicle serves over MAVLink FTP (both of its links alike).
#[derive(Debug, Clone)]
pub struct VehicleFiles {
    /// The sandbox folder (created at the first request that needs it).
    pub sandbox: std::path::PathBuf,
    /// The component metadata, read-only under PX4's paths.
    pub metadata: Arc<super::ftp::MemFiles>,
    /// CRC32 of the general metadata file, for COMPONENT_METADATA.
    pub general_crc: u32,
    /// The vehicle's flight log folder, served over the log protocol (PX4's `log`).
    pub logs: std::path::PathBuf,
}

/// The state of one running link.
pub(super) struct Endpoint {
    pub(super) cfg: EndpointConfig,
    pub(super) sock: UdpSocket,
    pub(super) peers: PeerTable,
    pub(super) streams: Arc<StreamTap>,
    pub(super) out: Arc<Outlet>,
    pub(super) text_id: u16,
    pub(super) transfers: Transfers,
    pub(super) last_notice: Option<Instant>,
    pub(super) beats: HeartbeatGate,
    pub(super) requests: tokio::sync::mpsc::Sender<Request>,
    pub(super) telemetry: LatestTelemetry,
    pub(super) ftp: super::ftp::FtpServer,
    pub(super) logs: super::log_transfer::LogServer<super::log_transfer::DirStore>,
    /// Who the log replies go to: the last asker's address, system and component.
    pub(super) log_peer: Option<(SocketAddr, u8, u8)>,
}

/// Runs one link until `shutdown` turns true. `sock` is bound already; `out` shares its
/// sending side with the telemetry streamer.
pub async fn run(
    cfg: EndpointConfig,
    sock: UdpSocket,
    link: VehicleLink,
    out: Arc<Outlet>,
    mut shutdown: watch::Receiver<bool>,
) {
    let mut outbox = link.outbox.subscribe();
    let mut ep = Endpoint {
        peers: PeerTable::new(cfg.push),
        streams: link.tap(cfg.kind).clone(),
        out,
        text_id: 0,
        transfers: Transfers::default(),
        last_notice: None,
        beats: HeartbeatGate::default(),
        requests: link.requests,
        telemetry: link.telemetry,
        ftp: super::ftp::FtpServer::new(
            super::ftp::Sandbox::new(cfg.files.sandbox.clone()),
            cfg.files.metadata.clone(),
        ),
        logs: super::log_transfer::LogServer::new(super::log_transfer::DirStore::new(
            cfg.files.logs.clone(),
        )),
        log_peer: None,
        sock,
        cfg,
    };
    let mut buf = vec![0u8; 65_536];
    let mut tick = tokio::time::interval(TICK);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    let mut log_tick = tokio::time::interval(LOG_TICK);
    log_tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        tokio::select! {
            r = ep.sock.recv_from(&mut buf) => {
                if let Ok((n, from)) = r
                    && let Some(data) = buf.get(..n)
                {
                    ep.datagram(data, from).await;
                }
            }
            _ = tick.tick() => ep.tick().await,
            _ = log_tick.tick(), if ep.logs.busy() => ep.send_logs().await,
            out = outbox.recv() => match out {
                Ok(o) => ep.outgoing(&o).await,
                Err(broadcast::error::RecvError::Lagged(_)) => {}
                Err(broadcast::error::RecvError::Closed) => break,
            },
            _ = shutdown.changed() => break,
        }
    }
    ep.out.flush_log(true);
}

impl Endpoint {
    /// The vehicle's time (µs since boot): the clock the streams are scheduled on.
    pub(super) fn now_us(&self) -> u64 {
        self.telemetry.borrow().time.0
    }

    /// The link's next sequence number.
    pub(super) fn next_seq(&self) -> u8 {
        self.out.next_seq()
    }

    pub(super) fn tel(&self) -> Telemetry {
        *self.telemetry.borrow()
    }

    /// Encodes `msg` from this vehicle's autopilot component.
    pub(super) fn frame(&mut self, msg: &MavMessage) -> Vec<u8> {
        let sys = self.tel().system_id;
        encode(sys, AUTOPILOT_COMPONENT, self.next_seq(), msg)
    }

    /// Sends `msg` to `to`.
    pub(super) async fn send_to(&mut self, msg: &MavMessage, to: SocketAddr) {
        let f = self.frame(msg);
        self.raw_to(&f, to).await;
    }

    pub(super) async fn raw_to(&mut self, f: &[u8], to: SocketAddr) {
        let sealed = self.out.seal(f);
        let f = sealed.as_deref().unwrap_or(f);
        self.out.log(f);
        if let Err(e) = self.sock.send_to(f, to).await {
            // a UDP send can fail for one peer (unreachable, buffer full); the link goes on
            tracing::debug!("send to {to} failed: {e}");
        }
    }

    /// Sends `msg` to every peer.
    pub(super) async fn broadcast(&mut self, msg: &MavMessage) {
        let f = self.frame(msg);
        let f = self.out.seal(&f).unwrap_or(f);
        self.out.log(&f);
        let targets: Vec<SocketAddr> = self.peers.targets().collect();
        for to in targets {
            if let Err(e) = self.sock.send_to(&f, to).await {
                tracing::debug!("send to {to} failed: {e}");
            }
        }
    }

    async fn datagram(&mut self, data: &[u8], from: SocketAddr) {
        if !self.peers.admit(from, Instant::now()) {
            return;
        }
        self.out.log(data);
        let own = self.tel().system_id;
        let signing = self.cfg.signing.clone();
        let clock = super::signing::clock_now();
        // with a key, unsigned or badly signed frames end here: no peer learned, no reply
        let mut genuine = |whole: &[u8]| signing.verify(whole, clock);
        for f in decode_datagram_with(data, own, &mut genuine) {
            if self.peers.heard(from, f.system, Instant::now()) {
                self.out.set_targets(self.peers.targets());
            }
            match f.decoded {
                Decoded::Message(msg) => self.message(*msg, from, f.system, f.component).await,
                Decoded::UnknownCommand(cmd) => {
                    // a COMMAND_* whose id the dialect does not know: answer UNSUPPORTED
                    let ack = command_ack(own, self.next_seq(), cmd, 3, (f.system, f.component));
                    self.raw_to(&ack, from).await;
                    let why = format!("Command {cmd} is not supported");
                    self.text_to(crate::vehicle::Severity::Error, &why, from)
                        .await;
                }
                Decoded::Malformed(why) => self.notice(&why, from).await,
            }
        }
    }

    async fn message(&mut self, msg: MavMessage, from: SocketAddr, sys: u8, comp: u8) {
        if !addressed_to(&msg, self.tel().system_id) {
            return;
        }
        if let MavMessage::SETUP_SIGNING(s) = &msg {
            self.setup_signing(s, from).await;
            return;
        }
        if let MavMessage::FILE_TRANSFER_PROTOCOL(f) = &msg {
            self.file_transfer(&f.payload, from, sys).await;
            return;
        }
        if let Some(req) = super::log_transfer::request_of(&msg) {
            self.log_request(req, from, sys, comp).await;
            return;
        }
        if let MavMessage::HEARTBEAT(h) = &msg {
            if let Some(kind) = classify(h, sys, self.cfg.leader_system)
                && self.beats.pass(kind, Instant::now())
            {
                let reply = ReplyTo {
                    link: self.cfg.kind,
                    peer: from,
                    system: sys,
                    component: comp,
                    kind: ReplyKind::Silent,
                };
                self.request(VehicleCommand::Heartbeat(kind), reply).await;
            }
            return;
        }
        let t = self.tel();
        // only the formation leader stamps its setpoints on this vehicle's clock (it maps
        // its own onto it by TIMESYNC)
        let clock = if sys == self.cfg.leader_system {
            SenderClock::Vehicle
        } else {
            SenderClock::Own
        };
        let inbound = translate(&msg, clock, &t, &self.cfg.plane);
        let reply = |kind| ReplyTo {
            link: self.cfg.kind,
            peer: from,
            system: sys,
            component: comp,
            kind,
        };
        match inbound {
            Inbound::Ignore => {}
            Inbound::Vehicle(command, kind) => self.request(command, reply(kind)).await,
            Inbound::Link(c) => self.link_command(c, reply(ReplyKind::Silent)).await,
            Inbound::MissionCount {
                count,
                mission_type,
            } => {
                self.mission_count(
                    count,
                    mission_type,
                    reply(ReplyKind::MissionAck(mission_type)),
                )
                .await
            }
            Inbound::MissionItem {
                seq,
                item,
                mission_type,
            } => {
                self.mission_item(
                    seq,
                    item,
                    mission_type,
                    reply(ReplyKind::MissionAck(mission_type)),
                )
                .await
            }
            Inbound::MissionRequest {
                seq,
                int,
                mission_type,
            } => {
                self.mission_request(seq, int, mission_type, reply(ReplyKind::Silent))
                    .await
            }
            Inbound::MissionAck => self.transfers.download_done(from),
            Inbound::Notice(why) => self.notice(&why, from).await,
        }
    }

    /// One FTP request: every reply (one, or the packets of a burst) goes to the asker, as
    /// PX4 addresses them (its system, any component).
    async fn file_transfer(&mut self, payload: &[u8; 251], from: SocketAddr, sys: u8) {
        for p in self.ftp.handle(payload) {
            let m = MavMessage::FILE_TRANSFER_PROTOCOL(
                mavlink::dialects::common::FILE_TRANSFER_PROTOCOL_DATA {
                    target_network: 0,
                    target_system: sys,
                    target_component: 0,
                    payload: p,
                },
            );
            self.send_to(&m, from).await;
        }
    }

    /// One log request: its replies go to the asker, `LOG_BURST` at a time (the rest at the
    /// next ticks).
    async fn log_request(
        &mut self,
        req: super::log_transfer::LogRequest,
        from: SocketAddr,
        sys: u8,
        comp: u8,
    ) {
        self.log_peer = Some((from, sys, comp));
        if let Err(why) = self.logs.handle(req) {
            self.notice(&why, from).await;
        }
        self.send_logs().await;
    }

    /// Sends up to `LOG_BURST` waiting log replies to the last asker.
    async fn send_logs(&mut self) {
        let Some((to, _, _)) = self.log_peer else {
            return;
        };
        for r in self.logs.poll(LOG_BURST) {
            let m = super::log_transfer::message_of(r);
            self.send_to(&m, to).await;
        }
    }

    /// Says `why` to `from` as a STATUSTEXT, at most once a second (a flood of bad messages
    /// must not become a flood of answers).
    async fn notice(&mut self, why: &str, from: SocketAddr) {
        let now = Instant::now();
        if self
            .last_notice
            .is_none_or(|t| now - t > Duration::from_secs(1))
        {
            self.last_notice = Some(now);
            self.text_to(crate::vehicle::Severity::Warning, why, from)
                .await;
        }
    }

    /// Hands `command` to the host without waiting; a full queue answers "busy".
    pub(super) async fn request(&mut self, command: VehicleCommand, reply: ReplyTo) {
        let req = Request {
            vehicle: self.cfg.index,
            command,
            reply,
        };
        if self.requests.try_send(req).is_err()
            && let ReplyKind::CommandAck(cmd) = reply.kind
        {
            let own = self.tel().system_id;
            let f = command_ack(
                own,
                self.next_seq(),
                cmd,
                1,
                (reply.system, reply.component),
            );
            self.raw_to(&f, reply.peer).await;
        }
    }

    async fn tick(&mut self) {
        if self.peers.expire(Instant::now()) > 0 {
            self.out.set_targets(self.peers.targets());
        }
        self.transfer_timeouts().await;
        self.out.flush_log(false);
    }

    async fn outgoing(&mut self, o: &Arc<Outgoing>) {
        match o.as_ref() {
            Outgoing::Reply(to, resp) if to.link == self.cfg.kind => self.answer(to, resp).await,
            Outgoing::Reply(..) => {}
            Outgoing::Event(e) => self.event(e).await,
        }
    }
}
