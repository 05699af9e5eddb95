//! A vehicle's latest telemetry, as the host leaves it after every step for its links to
//! read when they answer a request. Latest value only, so a slow reader never holds the
//! host back; one short lock and a copy a step, where a notifying channel would wake or
//! scan its waiters every step (the links never wait for telemetry: their streams are
//! scheduled by the host, [`super::due`]).

use crate::vehicle::Telemetry;
use std::sync::{Arc, Mutex, MutexGuard};

/// The latest telemetry of one vehicle, shared by the host (writer) and its links (readers).
#[derive(Debug, Clone)]
pub struct LatestTelemetry(Arc<Mutex<Telemetry>>);

impl LatestTelemetry {
    /// A cell holding `t`.
    pub fn new(t: Telemetry) -> Self {
        LatestTelemetry(Arc::new(Mutex::new(t)))
    }

    /// The latest value (hold the guard briefly: the host waits for it to publish).
    pub fn borrow(&self) -> MutexGuard<'_, Telemetry> {
        // a panicking holder leaves plain data behind: carry on with it
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Replaces the value (the host, after a step).
    pub fn publish(&self, t: &Telemetry) {
        *self.borrow() = *t;
    }
}
