//! The sending side of one link, shared by its endpoint task (replies, events) and the
//! telemetry streamer thread ([`super::streamer`]): the socket, the one sequence counter of
//! the link, the addresses telemetry goes to, the telemetry log, and signing.

use super::rates::LinkKind;
use super::signing::Signing;
use super::tlog::Tlog;
use crate::vehicle::TangentPlane;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // a panicking holder leaves plain data behind: carry on with it
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// What both senders of one link share.
#[derive(Debug)]
pub struct Outlet {
    /// API or GCS.
    pub kind: LinkKind,
    /// Geodetic origin, for the positions telemetry reports.
    pub plane: TangentPlane,
    /// The swarm's signing.
    pub signing: Arc<Signing>,
    /// The link's bound socket (non-blocking: a full send buffer drops a datagram, as UDP
    /// may, rather than hold the sender).
    sock: UdpSocket,
    seq: AtomicU8,
    targets: Mutex<Vec<SocketAddr>>,
    tlog: Mutex<Option<Tlog>>,
}

impl Outlet {
    /// An outlet on `sock` (a handle on the endpoint's socket) sending telemetry to `push`
    /// until the endpoint learns more peers.
    pub fn new(
        kind: LinkKind,
        plane: TangentPlane,
        signing: Arc<Signing>,
        sock: UdpSocket,
        push: SocketAddr,
        tlog: Option<Tlog>,
    ) -> Self {
        Outlet {
            kind,
            plane,
            signing,
            sock,
            seq: AtomicU8::new(0),
            targets: Mutex::new(vec![push]),
            tlog: Mutex::new(tlog),
        }
    }

    /// The link's next MAVLink sequence number (one counter for everything the link sends).
    pub fn next_seq(&self) -> u8 {
        self.seq.fetch_add(1, Ordering::Relaxed).wrapping_add(1)
    }

    /// Where telemetry goes from now on (the endpoint's peer table changed).
    pub fn set_targets(&self, targets: impl Iterator<Item = SocketAddr>) {
        let mut t = lock(&self.targets);
        t.clear();
        t.extend(targets);
    }

    /// Runs `f` on the telemetry targets.
    pub fn with_targets<R>(&self, f: impl FnOnce(&[SocketAddr]) -> R) -> R {
        f(&lock(&self.targets))
    }

    /// Appends `frame` to the link's telemetry log, if it keeps one.
    pub fn log(&self, frame: &[u8]) {
        if let Some(t) = lock(&self.tlog).as_mut() {
            t.write(frame);
        }
    }

    /// Flushes the log if a second has passed (`now`: flush now).
    pub fn flush_log(&self, now: bool) {
        if let Some(t) = lock(&self.tlog).as_mut() {
            if now {
                t.flush();
            } else {
                t.maybe_flush();
            }
        }
    }

    /// `f` signed with the swarm key, or `None` when there is no key (send `f` as it is).
    pub fn seal(&self, f: &[u8]) -> Option<Vec<u8>> {
        let link = match self.kind {
            LinkKind::Api => 0,
            LinkKind::Gcs => 1,
        };
        self.signing.active().then(|| self.signing.seal(f, link))
    }

    /// Sends one datagram to `to` without waiting; a failure (buffer full, nobody listening)
    /// loses that datagram only.
    pub fn send_now(&self, datagram: &[u8], to: SocketAddr) {
        if let Err(e) = self.sock.send_to(datagram, to) {
            tracing::trace!("send to {to} failed: {e}");
        }
    }
}
