//! Telemetry due on the vehicle's clock, handed from the host that steps the vehicles to the
//! thread that sends it ([`super::streamer`]).
//!
//! After every step the host asks each link's [`StreamTap`] what is due at the vehicle's new
//! time (one atomic load while nothing is), and each link with something due gets one [`Due`]:
//! the step's telemetry and the set of streams. So every message carries the telemetry of the
//! step its due time fell in, and the spacing of `time_boot_ms` is the stream's interval
//! however late the sender runs; the wall clock plays no part. The host hands the step's dues
//! to the [`DueQueue`] at once (one lock), waking the sender only when it sleeps; a queue the
//! sender cannot keep up with drops what exceeds [`DUE_CAPACITY`] rather than hold the host
//! back or grow without bound.

use super::rates::{DueSet, LinkKind, Streams};
use crate::vehicle::Telemetry;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard};

/// Dues the queue holds for a sender that has fallen behind before it drops new ones (at
/// 249 vehicles, about a quarter of a second of their telemetry).
pub const DUE_CAPACITY: usize = 16_384;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // a panicking holder leaves plain data behind: carry on with it
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The stream schedule of one link, shared by its endpoint (which changes rates) and the host
/// (which asks what is due after every step).
#[derive(Debug)]
pub struct StreamTap {
    /// The schedule's soonest due time, read without the lock.
    next_due: AtomicU64,
    streams: Mutex<Streams>,
}

impl StreamTap {
    /// PX4's default profile of `kind`.
    pub fn new(kind: LinkKind) -> Self {
        let mut streams = Streams::new(kind);
        StreamTap {
            next_due: AtomicU64::new(streams.next_due()),
            streams: Mutex::new(streams),
        }
    }

    /// Runs `f` on the schedule (an interval request), then publishes its next due time.
    pub fn with<R>(&self, f: impl FnOnce(&mut Streams) -> R) -> R {
        let mut s = lock(&self.streams);
        let r = f(&mut s);
        self.next_due.store(s.next_due(), Ordering::Release);
        r
    }

    /// The streams due at vehicle time `now_us`: one atomic load when none is.
    pub fn due(&self, now_us: u64) -> DueSet {
        if now_us < self.next_due.load(Ordering::Acquire) {
            return DueSet::default();
        }
        self.with(|s| s.due(now_us))
    }
}

/// What one link of one vehicle must send for one step.
#[derive(Debug, Clone, Copy)]
pub struct Due {
    /// Vehicle index.
    pub vehicle: usize,
    /// Which of its links.
    pub link: LinkKind,
    /// The streams due.
    pub streams: DueSet,
    /// The telemetry of the step they fell due in.
    pub telemetry: Telemetry,
}

#[derive(Debug, Default)]
struct QueueState {
    items: Vec<Due>,
    sleeping: bool,
    closed: bool,
    dropped: u64,
}

/// The dues of every link, from the host to the sender.
#[derive(Debug, Default)]
pub struct DueQueue {
    state: Mutex<QueueState>,
    ready: Condvar,
}

impl DueQueue {
    /// Appends `batch` (emptied, its capacity kept), dropping what exceeds [`DUE_CAPACITY`];
    /// wakes the sender if it sleeps. Never waits for the sender.
    pub fn push_all(&self, batch: &mut Vec<Due>) {
        if batch.is_empty() {
            return;
        }
        let mut s = lock(&self.state);
        if s.closed {
            batch.clear();
            return;
        }
        let room = DUE_CAPACITY.saturating_sub(s.items.len());
        let keep = batch.len().min(room);
        s.dropped += (batch.len() - keep) as u64;
        s.items.extend(batch.drain(..).take(keep));
        if s.sleeping {
            s.sleeping = false;
            self.ready.notify_one();
        }
    }

    /// Swaps everything queued into `into` (emptied first), waiting while there is nothing;
    /// false once the queue is closed and empty.
    pub fn take(&self, into: &mut Vec<Due>) -> bool {
        into.clear();
        let mut s = lock(&self.state);
        while s.items.is_empty() && !s.closed {
            s.sleeping = true;
            s = self.ready.wait(s).unwrap_or_else(|e| e.into_inner());
        }
        std::mem::swap(&mut s.items, into);
        !into.is_empty() || !s.closed
    }

    /// Ends the queue: the sender takes what is left, then stops; later dues are dropped.
    pub fn close(&self) {
        let mut s = lock(&self.state);
        s.closed = true;
        self.ready.notify_all();
    }

    /// Dues dropped so far because the sender was behind.
    pub fn dropped(&self) -> u64 {
        lock(&self.state).dropped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_idle_tap_is_one_look_and_a_full_queue_drops_instead_of_waiting() {
        let tap = StreamTap::new(LinkKind::Gcs);
        assert!(!tap.due(0).is_empty());
        // the GCS profile's fastest stream is ATTITUDE at 20 Hz: nothing before 50 ms
        assert!((1..50).all(|ms| tap.due(ms * 1000).is_empty()));
        assert!(!tap.due(50_000).is_empty());
        tap.with(|s| s.set_interval(super::super::rates::ids::HIGHRES_IMU, 1000.0, 50_500))
            .unwrap();
        assert!(!tap.due(50_500).is_empty());

        let q = DueQueue::default();
        let one = Due {
            vehicle: 0,
            link: LinkKind::Api,
            streams: DueSet(1),
            telemetry: crate::link::outbound::tests::tel(false),
        };
        let mut batch = vec![one; DUE_CAPACITY + 10];
        q.push_all(&mut batch);
        assert!(batch.is_empty());
        assert_eq!(q.dropped(), 10);
        let mut got = Vec::new();
        assert!(q.take(&mut got));
        assert_eq!(got.len(), DUE_CAPACITY);
        q.close();
        assert!(!q.take(&mut got));
    }
}
