//! The channels between the link (tokio tasks) and the host that steps the vehicles (the SITL
//! loop on its own thread). Requests go in through one bounded channel and are applied at step
//! boundaries; telemetry comes out as a [`LatestTelemetry`] per vehicle (latest value only,
//! so a slow reader never holds the physics back) and replies and events as a `broadcast` per vehicle.
//! Nothing here blocks the host: a full channel drops, it never waits. Telemetry streams
//! are scheduled here too, on the vehicle's clock: after each step the host hands the links
//! whatever fell due ([`super::due`]).

use super::due::{Due, DueQueue, StreamTap};
use super::inbound::ReplyKind;
use super::latest::LatestTelemetry;
use super::rates::LinkKind;
use crate::hal::TimeUs;
use crate::vehicle::{Response, Telemetry, VehicleCommand, VehicleEvent};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use tokio::sync::{broadcast, mpsc};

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
    pub telemetry: LatestTelemetry,
    /// Replies and events (subscribe once per link).
    pub outbox: broadcast::Sender<Arc<Outgoing>>,
    /// Requests to the host.
    pub requests: mpsc::Sender<Request>,
    /// The stream schedules of the API and the GCS link.
    pub streams: [Arc<StreamTap>; 2],
    /// Where the host puts the telemetry due (one queue for every vehicle).
    pub due: Arc<DueQueue>,
}

impl VehicleLink {
    /// The stream schedule of the link of kind `kind`.
    pub fn tap(&self, kind: LinkKind) -> &Arc<StreamTap> {
        let [api, gcs] = &self.streams;
        match kind {
            LinkKind::Api => api,
            LinkKind::Gcs => gcs,
        }
    }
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
    telemetry: Vec<LatestTelemetry>,
    outbox: Vec<broadcast::Sender<Arc<Outgoing>>>,
    clock: SimClock,
    taps: Vec<[Arc<StreamTap>; 2]>,
    due: Arc<DueQueue>,
    /// This step's dues, handed over whole at [`HostBus::publish_time`].
    pending: Vec<Due>,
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
        taps: Vec::new(),
        due: Arc::new(DueQueue::default()),
        pending: Vec::new(),
    };
    for t in initial {
        let latest = LatestTelemetry::new(*t);
        let (bt, _) = broadcast::channel(OUTBOX_CAPACITY);
        let taps = [LinkKind::Api, LinkKind::Gcs].map(|k| Arc::new(StreamTap::new(k)));
        links.push(VehicleLink {
            telemetry: latest.clone(),
            outbox: bt.clone(),
            requests: tx.clone(),
            streams: taps.clone(),
            due: host.due.clone(),
        });
        host.telemetry.push(latest);
        host.outbox.push(bt);
        host.taps.push(taps);
    }
    (links, host)
}

impl HostBus {
    /// The next pending request, if any (never waits).
    pub fn try_next(&mut self) -> Option<Request> {
        self.requests.try_recv().ok()
    }

    /// Publishes vehicle `i`'s latest telemetry, and notes the streams of its links that
    /// fall due at its time.
    pub fn publish(&mut self, i: usize, t: &Telemetry) {
        if let Some(w) = self.telemetry.get(i) {
            w.publish(t);
        }
        if let Some(taps) = self.taps.get(i) {
            for (tap, link) in taps.iter().zip([LinkKind::Api, LinkKind::Gcs]) {
                let streams = tap.due(t.time.0);
                if !streams.is_empty() {
                    self.pending.push(Due {
                        vehicle: i,
                        link,
                        streams,
                        telemetry: *t,
                    });
                }
            }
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

    /// Publishes the time of the step whose telemetry was just published, and hands the
    /// links the step's telemetry due.
    pub fn publish_time(&mut self, t: TimeUs) {
        self.clock.publish(t);
        self.due.push_all(&mut self.pending);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::outbound::tests::tel;
    use crate::link::rates::ids;

    #[test]
    fn bunched_steps_still_give_exact_rates_in_vehicle_time() {
        // 1000 steps of 1 ms published in bursts of 250 with no sender running in between (a
        // starved host): every ATTITUDE of the API link (100 Hz) still carries the telemetry
        // of its own step, 10 ms of vehicle time after the one before
        let (links, mut host) = bus(&[tel(true)]);
        let mut got = Vec::new();
        let mut batch = Vec::new();
        for burst in 0..4u64 {
            for k in 0..250u64 {
                let mut t = tel(true);
                t.time = TimeUs((burst * 250 + k) * 1000);
                host.publish(0, &t);
                host.publish_time(t.time);
            }
            assert!(links[0].due.take(&mut batch));
            got.extend(
                batch
                    .iter()
                    .filter(|d| d.link == LinkKind::Api)
                    .filter_map(|d| {
                        d.streams
                            .ids(LinkKind::Api)
                            .any(|m| m == ids::ATTITUDE)
                            .then_some(d.telemetry.time.0)
                    }),
            );
        }
        assert_eq!(got.len(), 100);
        assert!(got.windows(2).all(|w| w[1] - w[0] == 10_000), "{got:?}");
        assert_eq!(links[0].due.dropped(), 0);
    }
}
