//! One vehicle's clock as the leader maps it onto its own, so that every fix is used at the
//! instant it was taken and every setpoint is stamped with the instant it is for, in the
//! vehicle's time (`time_boot_ms`), whenever its datagram arrives.
//!
//! When the leader runs on the vehicles' own clock (inside the process that steps them) the
//! offset is zero and known. Otherwise it is measured as PX4 measures an offboard computer's:
//! TIMESYNC requests carry the leader's time, the vehicle answers with its boot clock, and
//! the midpoint of each short round trip gives one sample of the offset, smoothed. Until the
//! first answer, the latest telemetry stamp stands in (as if it had arrived at once).
//!
//! "Short" is judged against the link itself, as NTP's minimum-delay filter judges it: a
//! sample's error is at most half its round trip, so the quickest round trips of the last
//! [`WINDOW`] say what the link can do, and a sample is used when its round trip is within
//! [`MAX_ROUND_TRIP`] or within [`QUALITY`] times the quickest recent one. On a direct link
//! that is PX4's rule; behind a MAVLink router whose forwarding takes tens of milliseconds
//! the offset is still measured (from its quickest trips) instead of never, which would
//! leave the telemetry's stand-in, late by the router's whole latency and jittering with it.

use autopilot::hal::TimeUs;

/// A TIMESYNC round trip this short (s, on the leader's clock) is always used (PX4 takes
/// 10 ms of wall time; the leader's clock may be scaled).
const MAX_ROUND_TRIP: f64 = 0.02;
/// A longer round trip is used when it is within this factor of the quickest recent one.
const QUALITY: f64 = 1.5;
/// Round trips remembered to judge each new one: at the leader's 10 Hz, 3.2 s of them.
const WINDOW: usize = 32;
/// Weight of each new round-trip sample in the smoothed offset.
const SMOOTHING: f64 = 0.1;

/// Vehicle time minus leader time, s, and how it is known.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleClock {
    /// Measured by TIMESYNC round trips (or fixed: a shared clock).
    synced: Option<f64>,
    /// From the latest telemetry stamp, until TIMESYNC answers.
    telemetry: Option<f64>,
    /// The latest round trips, s.
    recent: RoundTrips,
}

/// The last [`WINDOW`] round trips, oldest overwritten first.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RoundTrips {
    trips: [f64; WINDOW],
    len: usize,
    next: usize,
}

impl Default for RoundTrips {
    fn default() -> Self {
        RoundTrips {
            trips: [0.0; WINDOW],
            len: 0,
            next: 0,
        }
    }
}

impl RoundTrips {
    fn push(&mut self, trip: f64) {
        self.trips[self.next] = trip;
        self.next = (self.next + 1) % WINDOW;
        self.len = (self.len + 1).min(WINDOW);
    }

    /// The quickest remembered round trip, s.
    fn quickest(&self) -> f64 {
        self.trips[..self.len]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

impl VehicleClock {
    /// The vehicle runs on the leader's own clock.
    pub fn shared() -> Self {
        VehicleClock {
            synced: Some(0.0),
            ..VehicleClock::default()
        }
    }

    /// Vehicle time minus leader time, s, if known.
    pub fn offset(&self) -> Option<f64> {
        self.synced.or(self.telemetry)
    }

    /// A telemetry stamp `vehicle_s` (its `time_boot_ms`) arrived at leader time `now`.
    pub fn telemetry(&mut self, vehicle_s: f64, now: TimeUs) {
        self.telemetry = Some(vehicle_s - now.as_secs_f64());
    }

    /// A TIMESYNC answer: `tc1` the vehicle's time and `ts1` the leader's request time, ns;
    /// `now` when it arrived. Answers to no request of ours (none of ours is answered
    /// before it is sent, or a second after), and round trips too long for the link's
    /// quickest, are not used.
    pub fn answer(&mut self, tc1: i64, ts1: i64, now: TimeUs) {
        let sent = ts1 as f64 * 1e-9;
        let arrived = now.as_secs_f64();
        let round_trip = arrived - sent;
        if tc1 <= 0 || ts1 <= 0 || !(0.0..=1.0).contains(&round_trip) {
            return;
        }
        self.recent.push(round_trip);
        if round_trip > MAX_ROUND_TRIP.max(QUALITY * self.recent.quickest()) {
            return;
        }
        let sample = tc1 as f64 * 1e-9 - 0.5 * (sent + arrived);
        self.synced = Some(match self.synced {
            Some(o) => o + SMOOTHING * (sample - o),
            None => sample,
        });
    }

    /// Leader time of a vehicle stamp `vehicle_s`, if the offset is known.
    pub fn to_leader(self, vehicle_s: f64) -> Option<f64> {
        self.offset().map(|o| vehicle_s - o)
    }

    /// Vehicle time of leader time `leader_s`, if the offset is known.
    pub fn to_vehicle(self, leader_s: f64) -> Option<f64> {
        self.offset().map(|o| leader_s + o)
    }
}

/// A TIMESYNC request's `ts1`: the leader's time in ns, never 0 (0 is for answers' `tc1`).
pub fn request_stamp(now: TimeUs) -> i64 {
    i64::try_from(now.0)
        .unwrap_or(i64::MAX)
        .saturating_mul(1000)
        .max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_give_the_offset_and_long_ones_are_ignored() {
        // the vehicle's clock is 7.25 s ahead of the leader's; each answer takes 4 ms to
        // come back, 1 ms out and 3 ms back (the midpoint is off by 1 ms at most)
        let mut c = VehicleClock::default();
        assert_eq!(c.offset(), None);
        c.telemetry(17.0, TimeUs::from_secs_f64(9.8));
        assert!(
            (c.offset().unwrap() - 7.2).abs() < 1e-9,
            "telemetry stands in"
        );
        assert!(c.synced.is_none());
        for k in 0..50 {
            let sent = TimeUs::from_millis(10_000 + 100 * k);
            let vehicle_ns = ((sent.as_secs_f64() + 0.001 + 7.25) * 1e9) as i64;
            c.answer(
                vehicle_ns,
                request_stamp(sent),
                sent + TimeUs::from_millis(4),
            );
        }
        assert!(c.synced.is_some());
        assert!(
            (c.offset().unwrap() - 7.249).abs() < 1e-6,
            "{:?}",
            c.offset()
        );
        // a 50 ms round trip, and an answer from before the request, change nothing
        let before = c.offset();
        let sent = TimeUs::from_millis(20_000);
        c.answer(1, request_stamp(sent), sent + TimeUs::from_millis(50));
        c.answer(
            30_000_000_000,
            request_stamp(sent),
            TimeUs::from_millis(19_000),
        );
        assert_eq!(c.offset(), before);
        let t = 12.5;
        assert!((c.to_leader(c.to_vehicle(t).unwrap()).unwrap() - t).abs() < 1e-12);
        assert_eq!(VehicleClock::shared().to_vehicle(3.0), Some(3.0));
    }

    #[test]
    fn behind_a_slow_router_the_quickest_round_trips_still_give_the_offset() {
        // a router whose forwarding takes 12-60 ms each way, unevenly (never under 20 ms
        // of round trip): the vehicle's clock is 3.5 s behind the leader's
        let truth = -3.5;
        let mut c = VehicleClock::default();
        let mut seed: u64 = 7;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..100 {
            let sent = 20.0 + 0.1 * f64::from(k);
            let out = 0.012 + 0.048 * uniform() * uniform();
            let back = 0.012 + 0.048 * uniform() * uniform();
            let vehicle_ns = ((sent + out + truth) * 1e9) as i64;
            c.answer(
                vehicle_ns,
                request_stamp(TimeUs::from_secs_f64(sent)),
                TimeUs::from_secs_f64(sent + out + back),
            );
        }
        let error = c.offset().unwrap() - truth;
        // each used sample is off by half its trips' difference; the quickest ones differ
        // by a few ms, where the telemetry's stand-in would be off by a whole one-way trip
        assert!(error.abs() < 0.005, "offset error {error} s");
        assert!(c.synced.is_some(), "measured, not the telemetry's stand-in");
    }
}
