//! The channels between the link (tokio tasks) and the host that steps the vehicles (the SITL
//! loop on its own thread). Requests go in through one bounded channel and are applied at step
//! boundaries; telemetry comes out as a `watch` per vehicle (latest value only, so a slow
//! reader never holds the physics back) and replies and events as a `broadcast` per vehicle.
//! Nothing here blocks the host: a full channel drops, it never waits.

use super::inbound::ReplyKind;
use super::rates::LinkKind;
use crate::hal::TimeUs;
use crate::vehicle::{Response, Telemetry, VehicleCommand, VehicleEvent};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use tokio::sync::{broadcast, mpsc, watch};

/// Requests the host may hold unapplied before the link answers "busy".
pub const REQUEST_CAPACITY: usize = 4096;
/// Replies and events a slow link may lag behind before it loses the oldest.
pub const OUTBOX_CAPACITY: usize = 1024;

/// Where and how to answer a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplyTo {
    /// The link it came in on.
    pub link: LinkKind,
    /// The address it came from.
    pub peer: SocketAddr,
    /// Sender's system id.
    pub system: u8,
    /// Sender's component id.
    pub component: u8,
    /// What to send back.
    pub kind: ReplyKind,
}

/// A command for vehicle `vehicle`.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Vehicle index.
    pub vehicle: usize,
    /// The command.
    pub command: VehicleCommand,
    /// How to answer.
    pub reply: ReplyTo,
}

/// What the host sends a vehicle's links.
#[derive(Debug, Clone, PartialEq)]
pub enum Outgoing {
    /// The answer to one request.
    Reply(ReplyTo, Response),
    /// Something for every listener.
    Event(VehicleEvent),
}

/// The link's ends of one vehicle's channels.
#[derive(Debug)]
pub struct VehicleLink {
    /// Latest telemetry.
    pub telemetry: watch::Receiver<Telemetry>,
    /// Replies and events (subscribe once per link).
    pub outbox: broadcast::Sender<Arc<Outgoing>>,
    /// Requests to the host.
    pub requests: mpsc::Sender<Request>,
}

/// The simulation's clock as the host publishes it: the time of the step whose telemetry
/// the vehicles last published. A component in the same process (the formation leader
/// inside `x4 sitl`) runs on it instead of on wall time, so its setpoints are stamped and
/// its fixes aged in the vehicles' own time, whatever the scheduling of the threads.
#[derive(Debug, Clone, Default)]
pub struct SimClock(Arc<AtomicU64>);

impl SimClock {
    /// The latest step's time.
    pub fn now(&self) -> TimeUs {
        TimeUs(self.0.load(Ordering::Acquire))
    }

    /// Publishes the time of the step just completed.
    pub fn publish(&self, t: TimeUs) {
        self.0.store(t.0, Ordering::Release);
    }
}

/// The host's ends of every vehicle's channels.
#[derive(Debug)]
pub struct HostBus {
    requests: mpsc::Receiver<Request>,
    telemetry: Vec<watch::Sender<Telemetry>>,
    outbox: Vec<broadcast::Sender<Arc<Outgoing>>>,
    clock: SimClock,
}

/// Channels for vehicles starting with telemetry `initial` (one per vehicle).
pub fn bus(initial: &[Telemetry]) -> (Vec<VehicleLink>, HostBus) {
    let (tx, rx) = mpsc::channel(REQUEST_CAPACITY);
    let mut links = Vec::new();
    let mut host = HostBus {
        requests: rx,
        telemetry: Vec::new(),
        outbox: Vec::new(),
        clock: SimClock::default(),
    };
    for t in initial {
        let (wt, wr) = watch::channel(*t);
        let (bt, _) = broadcast::channel(OUTBOX_CAPACITY);
        links.push(VehicleLink {
            telemetry: wr,
            outbox: bt.clone(),
            requests: tx.clone(),
        });
        host.telemetry.push(wt);
        host.outbox.push(bt);
    }
    (links, host)
}

impl HostBus {
    /// The next pending request, if any (never waits).
    pub fn try_next(&mut self) -> Option<Request> {
        self.requests.try_recv().ok()
    }

    /// Publishes vehicle `i`'s latest telemetry.
    pub fn publish(&self, i: usize, t: &Telemetry) {
        if let Some(w) = self.telemetry.get(i) {
            w.send_replace(*t);
        }
    }

    /// Sends vehicle `i`'s links a reply or an event (dropped if no link listens).
    pub fn send(&self, i: usize, out: Outgoing) {
        if let Some(b) = self.outbox.get(i)
            && b.send(Arc::new(out)).is_err()
        {
            // no link of vehicle i listens (none bound, or all closed): no one to tell
        }
    }

    /// Publishes the time of the step whose telemetry was just published.
    pub fn publish_time(&self, t: TimeUs) {
        self.clock.publish(t);
    }

    /// A handle on the simulation's clock, for components in the same process.
    pub fn clock(&self) -> SimClock {
        self.clock.clone()
    }

    /// Whether every link has gone (the network side shut down).
    pub fn closed(&self) -> bool {
        self.requests.is_closed()
    }
}
