//! The peers of one link: the fixed push target plus every address that sent a valid frame,
//! each kept until it falls silent. Replies go to the asker, telemetry to all.
//!
//! Both are bounded against floods: at most [`MAX_PEERS`] learned peers (a newcomer beyond
//! that is answered but not streamed to), and every sender address gets a token bucket of
//! [`PEER_RATE`] datagrams a second ([`PEER_BURST`] at once); what exceeds it is dropped
//! before it is decoded. Addresses beyond [`MAX_BUCKETS`] share one bucket, so a flood from
//! many ports costs no more than one from a single port.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// A learned peer is dropped after this much silence. MAVSDK and QGroundControl heartbeat
/// at 1 Hz, but a pymavlink script sends nothing while it waits for a mission to finish, so
/// the expiry is long: it only frees the table of clients that are gone.
pub const PEER_EXPIRY: Duration = Duration::from_secs(300);

/// Most learned peers per link (ground stations, companions, the formation leader).
pub const MAX_PEERS: usize = 32;
/// Datagrams a second one address may send before the excess is dropped: ten times the
/// busiest legitimate sender (a 100 Hz setpoint stream with its heartbeats and commands).
pub const PEER_RATE: f64 = 1000.0;
/// Datagrams one address may send at once (a ground station's burst at connection).
pub const PEER_BURST: f64 = 500.0;
/// Most addresses with a bucket of their own; the rest share one.
pub const MAX_BUCKETS: usize = 256;

/// A token bucket.
#[derive(Debug, Clone, Copy)]
struct Bucket {
    tokens: f64,
    at: Instant,
}

impl Bucket {
    fn full(now: Instant) -> Self {
        Bucket {
            tokens: PEER_BURST,
            at: now,
        }
    }

    fn take(&mut self, now: Instant) -> bool {
        let dt = now.saturating_duration_since(self.at).as_secs_f64();
        self.tokens = (self.tokens + dt * PEER_RATE).min(PEER_BURST);
        self.at = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// What is known of a peer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Peer {
    /// Last valid frame from it (None for the push target until it speaks).
    pub last_seen: Option<Instant>,
    /// MAVLink system id it sends as.
    pub system_id: Option<u8>,
}

/// The peers of one link.
#[derive(Debug, Clone)]
pub struct PeerTable {
    push: SocketAddr,
    peers: HashMap<SocketAddr, Peer>,
    buckets: HashMap<SocketAddr, Bucket>,
    shared: Option<Bucket>,
    dropped: u64,
}

impl PeerTable {
    /// A table with only the push target `push`.
    pub fn new(push: SocketAddr) -> Self {
        PeerTable {
            push,
            peers: HashMap::new(),
            buckets: HashMap::new(),
            shared: None,
            dropped: 0,
        }
    }

    /// Whether a datagram from `addr` at `now` is within its rate (else it is dropped).
    pub fn admit(&mut self, addr: SocketAddr, now: Instant) -> bool {
        let ok = if let Some(b) = self.buckets.get_mut(&addr) {
            b.take(now)
        } else if self.buckets.len() < MAX_BUCKETS {
            let mut b = Bucket::full(now);
            let ok = b.take(now);
            self.buckets.insert(addr, b);
            ok
        } else {
            self.shared
                .get_or_insert_with(|| Bucket::full(now))
                .take(now)
        };
        if !ok {
            self.dropped += 1;
        }
        ok
    }

    /// Datagrams dropped for exceeding their sender's rate so far.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Records a valid frame from `addr` sent by `system_id` at `now`; true if the peer is new.
    /// A new peer beyond [`MAX_PEERS`] is not learned.
    pub fn heard(&mut self, addr: SocketAddr, system_id: u8, now: Instant) -> bool {
        let new = !self.peers.contains_key(&addr) && addr != self.push;
        if new && self.peers.len() >= MAX_PEERS {
            return false;
        }
        self.peers.insert(
            addr,
            Peer {
                last_seen: Some(now),
                system_id: Some(system_id),
            },
        );
        new
    }

    /// Forgets learned peers silent for longer than [`PEER_EXPIRY`]; returns how many.
    pub fn expire(&mut self, now: Instant) -> usize {
        let before = self.peers.len();
        self.peers.retain(|_, p| {
            p.last_seen
                .is_some_and(|t| now.saturating_duration_since(t) <= PEER_EXPIRY)
        });
        // a bucket refilled to the brim carries no state: forget it
        let full = std::time::Duration::from_secs_f64(PEER_BURST / PEER_RATE);
        self.buckets
            .retain(|_, b| now.saturating_duration_since(b.at) <= full);
        before - self.peers.len()
    }

    /// Every address telemetry goes to: the push target and the learned peers, once each.
    pub fn targets(&self) -> impl Iterator<Item = SocketAddr> + '_ {
        std::iter::once(self.push).chain(self.peers.keys().copied().filter(|a| *a != self.push))
    }

    /// Number of learned peers.
    pub fn learned(&self) -> usize {
        self.peers.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peers_are_learned_deduplicated_and_expire() {
        let push: SocketAddr = "127.0.0.1:14540".parse().unwrap();
        let a: SocketAddr = "127.0.0.1:50000".parse().unwrap();
        let mut t = PeerTable::new(push);
        let t0 = Instant::now();
        assert!(t.heard(a, 255, t0));
        assert!(!t.heard(a, 255, t0));
        assert!(!t.heard(push, 245, t0));
        assert_eq!(t.targets().count(), 2);
        assert_eq!(t.expire(t0 + PEER_EXPIRY + Duration::from_secs(1)), 2);
        assert_eq!(t.targets().collect::<Vec<_>>(), vec![push]);
    }

    #[test]
    fn the_table_is_capped_and_a_flood_is_cut_to_the_peer_rate() {
        let push: SocketAddr = "127.0.0.1:14550".parse().unwrap();
        let mut t = PeerTable::new(push);
        let t0 = Instant::now();
        for port in 0..1000u16 {
            t.heard(SocketAddr::from(([127, 0, 0, 1], 20_000 + port)), 255, t0);
        }
        assert_eq!(t.learned(), MAX_PEERS);
        // 50,000 datagrams in one second from one address: the burst plus one second's rate
        let a: SocketAddr = "127.0.0.1:40000".parse().unwrap();
        let passed = (0..50_000u64)
            .filter(|i| t.admit(a, t0 + Duration::from_micros(i * 20)))
            .count();
        // (the last datagram comes 20 µs before the second is up: one token short)
        assert_eq!(passed as f64, PEER_BURST + PEER_RATE - 1.0);
        // from 10,000 ports at once: the buckets stop at MAX_BUCKETS, the rest share one
        let mut t = PeerTable::new(push);
        let passed = (0..10_000u16)
            .filter(|&p| t.admit(SocketAddr::from(([127, 0, 0, 1], 10_000 + p)), t0))
            .count();
        assert_eq!(passed, MAX_BUCKETS + PEER_BURST as usize);
        t.expire(t0 + Duration::from_secs(5));
        assert!(t.buckets.is_empty());
    }
}
