//! The peers of one link: the fixed push target plus every address that sent a valid frame,
//! each kept until it falls silent. Replies go to the asker, telemetry to all.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// A learned peer is dropped after this much silence. MAVSDK and QGroundControl heartbeat
/// at 1 Hz, but a pymavlink script sends nothing while it waits for a mission to finish, so
/// the expiry is long: it only frees the table of clients that are gone.
pub const PEER_EXPIRY: Duration = Duration::from_secs(300);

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
}

impl PeerTable {
    /// A table with only the push target `push`.
    pub fn new(push: SocketAddr) -> Self {
        PeerTable {
            push,
            peers: HashMap::new(),
        }
    }

    /// Records a valid frame from `addr` sent by `system_id` at `now`; true if the peer is new.
    pub fn heard(&mut self, addr: SocketAddr, system_id: u8, now: Instant) -> bool {
        let new = !self.peers.contains_key(&addr) && addr != self.push;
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
}
