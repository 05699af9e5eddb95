//! The telemetry sender: one thread for every link of the swarm, woken by the host when a
//! step leaves telemetry due ([`super::due`]). Each message is built from the telemetry of
//! the step it fell due in, encoded once into a reused buffer (no allocation, no task and no
//! channel message per MAVLink message), and the same bytes go to every peer of the link.
//! It runs beside the endpoints' tasks so that streaming costs them nothing: they only
//! answer what clients send.

use super::due::{Due, DueQueue};
use super::outbound::{AUTOPILOT_COMPONENT, stream};
use super::outlet::Outlet;
use super::rates::LinkKind;
use mavlink::{MAVLinkV2MessageRaw, MavHeader};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often the links' telemetry logs are offered a flush (they flush once a second).
const LOG_CHECK: Duration = Duration::from_millis(200);

/// The outlets of one vehicle: (API, GCS).
pub type VehicleOutlets = [Arc<Outlet>; 2];

/// Starts the sender on `queue` for the vehicles of `outlets` (indexed by vehicle index; a
/// vehicle without outlets has its telemetry dropped). It stops once the queue is closed.
pub fn spawn(
    queue: Arc<DueQueue>,
    outlets: Vec<Option<VehicleOutlets>>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("mavlink-telemetry".into())
        .spawn(move || run(&queue, &outlets))
}

fn run(queue: &DueQueue, outlets: &[Option<VehicleOutlets>]) {
    let mut batch = Vec::new();
    let mut raw = MAVLinkV2MessageRaw::new();
    let mut checked = Instant::now();
    while queue.take(&mut batch) {
        let unix = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_micros() as u64);
        for d in &batch {
            let Some([api, gcs]) = outlets.get(d.vehicle).and_then(Option::as_ref) else {
                continue;
            };
            let out = match d.link {
                LinkKind::Api => api,
                LinkKind::Gcs => gcs,
            };
            send(d, out, unix, &mut raw);
        }
        if checked.elapsed() > LOG_CHECK {
            checked = Instant::now();
            outlets
                .iter()
                .flatten()
                .flatten()
                .for_each(|o| o.flush_log(false));
        }
    }
    outlets
        .iter()
        .flatten()
        .flatten()
        .for_each(|o| o.flush_log(true));
}

/// Every message of `d` to every peer of `out`, encoded once each.
fn send(d: &Due, out: &Outlet, unix: u64, raw: &mut MAVLinkV2MessageRaw) {
    let t = &d.telemetry;
    out.with_targets(|targets| {
        for id in d.streams.ids(out.kind) {
            let Some(m) = stream(id, t, &out.plane, unix) else {
                continue;
            };
            let header = MavHeader {
                system_id: t.system_id.into(),
                component_id: AUTOPILOT_COMPONENT,
                sequence: out.next_seq(),
            };
            raw.serialize_message(header, &m);
            let sealed = out.seal(raw.raw_bytes());
            let f = sealed.as_deref().unwrap_or(raw.raw_bytes());
            out.log(f);
            for &to in targets {
                out.send_now(f, to);
            }
        }
    });
}
