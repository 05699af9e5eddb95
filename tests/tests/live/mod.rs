//! A whole `x4 sitl` inside a test: the [`Swarm`] the binary starts (the paced SITL loop on
//! its own thread, every vehicle's MAVLink endpoints on a two-thread tokio runtime) on free
//! 127.0.0.1 ports; and a ground station on a plain UDP socket that counts what it hears.

#![allow(dead_code)]

use autopilot::link::frames::encode;
use autopilot::link::ports::PortPlan;
use autopilot::link::signing::Signing;
use mavlink::dialects::common::{self as mav, MavMessage};
use mavlink::{MavlinkReader, Message};
use sitl_plant::harness::sitl::SitlOptions;
use sitl_plant::harness::sitl::paced_loop::{LoopStats, SitlReport};
use sitl_plant::harness::sitl::swarm::{Swarm, SwarmConfig};
use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// A running swarm.
pub struct Live {
    pub plan: PortPlan,
    swarm: Swarm,
    stats: mpsc::Receiver<LoopStats>,
    /// Achieved real-time factor of each 1 s report window.
    pub windows: Arc<Mutex<Vec<f64>>>,
}

fn localhost() -> IpAddr {
    IpAddr::V4(Ipv4Addr::LOCALHOST)
}

impl Live {
    /// `n` vehicles at `speed` × real time, on the first free block of ports, assembled as
    /// `x4 sitl` assembles them (no formation leader, no signing).
    pub fn start(n: usize, speed: f64) -> Live {
        let seed = u64::from(std::process::id());
        let windows = Arc::new(Mutex::new(Vec::new()));
        let (tx, stats) = mpsc::channel();
        let (plan, swarm) = (0..200)
            .find_map(|k| {
                let offset = 20_000 + ((seed * 7 + k * 611) % 20_000) as u16;
                let plan = PortPlan::new(n, offset, localhost(), localhost()).ok()?;
                // the ground station binds the push port: it must be free too
                UdpSocket::bind(plan.vehicles[0].gcs_push).ok()?;
                let cfg = SwarmConfig {
                    plan: plan.clone(),
                    world: SitlOptions {
                        vehicles: n,
                        ..SitlOptions::default()
                    },
                    starts: None,
                    speed,
                    report_every: Duration::from_secs(1),
                    tlog: None,
                    signing: Arc::new(Signing::off()),
                    leader: None,
                    ftp_root: None,
                    log_dir: None,
                };
                let (w, tx) = (windows.clone(), tx.clone());
                let report = move |r| match r {
                    SitlReport::Stopped(st) => {
                        // the test may have stopped listening (it failed already): nothing to tell
                        tx.send(st).ok();
                    }
                    SitlReport::Rate { rtf, .. } => w.lock().unwrap().push(rtf),
                    SitlReport::Note(_) => {}
                };
                let swarm = Swarm::start(cfg, report, |_| {}).ok()?;
                Some((plan, swarm))
            })
            .expect("a free block of ports");
        Live {
            plan,
            swarm,
            stats,
            windows,
        }
    }

    /// Stops everything; the loop's totals.
    pub fn stop(self) -> LoopStats {
        self.swarm.stop().unwrap();
        self.stats.recv_timeout(Duration::from_secs(5)).unwrap()
    }
}

/// What a ground station heard, per system id.
#[derive(Default)]
pub struct Heard {
    /// Arrival times of each system's HEARTBEATs.
    pub heartbeats: HashMap<u8, Vec<Instant>>,
    /// (system, command, result) of every COMMAND_ACK.
    pub acks: Vec<(u8, u16, u8)>,
    /// Datagrams received.
    pub datagrams: u64,
}

/// A ground station on `bind` (system 255), listening on a thread of its own.
pub struct Gcs {
    pub sock: UdpSocket,
    pub heard: Arc<Mutex<Heard>>,
    done: Arc<AtomicBool>,
    seq: u8,
}

impl Gcs {
    pub fn new(bind: SocketAddr) -> Gcs {
        // a big receive buffer, as watch_formation.py uses: on a loaded two-core machine this
        // thread is not always scheduled in time for 4,000 datagrams a second
        let s = socket2::Socket::new(
            socket2::Domain::IPV4,
            socket2::Type::DGRAM,
            Some(socket2::Protocol::UDP),
        )
        .unwrap();
        s.set_recv_buffer_size(8 << 20)
            .expect("the kernel grants a larger receive buffer");
        s.bind(&bind.into()).unwrap();
        let sock: UdpSocket = s.into();
        sock.set_read_timeout(Some(Duration::from_millis(50)))
            .unwrap();
        let heard = Arc::new(Mutex::new(Heard::default()));
        let done = Arc::new(AtomicBool::new(false));
        let (r, h, d) = (sock.try_clone().unwrap(), heard.clone(), done.clone());
        std::thread::spawn(move || {
            let mut buf = vec![0u8; 65_536];
            while !d.load(Ordering::Relaxed) {
                let Ok((n, _)) = r.recv_from(&mut buf) else {
                    continue;
                };
                let mut reader = MavlinkReader::new(&buf[..n]);
                let mut h = h.lock().unwrap();
                h.datagrams += 1;
                while let Ok(raw) = reader.read_any_raw_message::<MavMessage>() {
                    let sys = raw.system_id() as u8;
                    match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
                        Ok(MavMessage::HEARTBEAT(_)) => {
                            h.heartbeats.entry(sys).or_default().push(Instant::now())
                        }
                        Ok(MavMessage::COMMAND_ACK(a)) => {
                            h.acks.push((sys, a.command as u16, a.result as u8))
                        }
                        _ => {}
                    }
                }
            }
        });
        Gcs {
            sock,
            heard,
            done,
            seq: 0,
        }
    }

    /// Sends `msg` from system 255 to `to`.
    pub fn send(&mut self, msg: &MavMessage, to: SocketAddr) {
        self.seq = self.seq.wrapping_add(1);
        self.sock
            .send_to(&encode(255, 190, self.seq, msg), to)
            .expect("a datagram to 127.0.0.1 is sent");
    }

    pub fn heartbeat(&mut self, to: SocketAddr) {
        let hb = MavMessage::HEARTBEAT(mav::HEARTBEAT_DATA {
            mavtype: mav::MavType::MAV_TYPE_GCS,
            autopilot: mav::MavAutopilot::MAV_AUTOPILOT_INVALID,
            ..Default::default()
        });
        self.send(&hb, to);
    }

    /// COMMAND_LONG `cmd` with param1 `p1` to system `sys` at `to`.
    pub fn command(&mut self, sys: u8, cmd: mav::MavCmd, p1: f32, to: SocketAddr) {
        let c = MavMessage::COMMAND_LONG(mav::COMMAND_LONG_DATA {
            target_system: sys,
            target_component: 1,
            command: cmd,
            param1: p1,
            param7: f32::NAN,
            param4: f32::NAN,
            ..Default::default()
        });
        self.send(&c, to);
    }

    /// Sends `cmd` to every (system, address) of `to` and re-sends to those that have not
    /// acknowledged it within 0.5 s, five times at most (the MAVLink command protocol's
    /// retransmission); how many accepted.
    pub fn command_all(&mut self, cmd: mav::MavCmd, p1: f32, to: &[(u8, SocketAddr)]) -> usize {
        let acked = |g: &Gcs, sys: u8| {
            g.heard
                .lock()
                .unwrap()
                .acks
                .iter()
                .any(|a| a.0 == sys && a.1 == cmd as u16)
        };
        for _ in 0..5 {
            let pending: Vec<_> = to.iter().filter(|(sys, _)| !acked(self, *sys)).collect();
            if pending.is_empty() {
                break;
            }
            for &&(sys, addr) in &pending {
                self.command(sys, cmd, p1, addr);
            }
            std::thread::sleep(Duration::from_millis(500));
        }
        let h = self.heard.lock().unwrap();
        to.iter()
            .filter(|(sys, _)| {
                h.acks
                    .iter()
                    .any(|a| a.0 == *sys && a.1 == cmd as u16 && a.2 == 0)
            })
            .count()
    }

    /// Waits up to `timeout` for system `sys`'s COMMAND_ACK of `cmd`; its result.
    pub fn ack(&self, sys: u8, cmd: mav::MavCmd, timeout: Duration) -> Option<u8> {
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if let Some(a) = self
                .heard
                .lock()
                .unwrap()
                .acks
                .iter()
                .find(|a| a.0 == sys && a.1 == cmd as u16)
            {
                return Some(a.2);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }
}

impl Drop for Gcs {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
    }
}

/// Resident memory of this process, kB (Linux).
pub fn rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}
