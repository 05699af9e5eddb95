//! Telemetry streams of one link and their rates: PX4's defaults for the link's kind,
//! changed by SET_MESSAGE_INTERVAL and REQUEST_DATA_STREAM on that link only (as PX4).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// MAVLink message ids the vehicle streams.
pub mod ids {
    /// HEARTBEAT.
    pub const HEARTBEAT: u32 = 0;
    /// SYS_STATUS.
    pub const SYS_STATUS: u32 = 1;
    /// SYSTEM_TIME.
    pub const SYSTEM_TIME: u32 = 2;
    /// GPS_RAW_INT.
    pub const GPS_RAW_INT: u32 = 24;
    /// ATTITUDE.
    pub const ATTITUDE: u32 = 30;
    /// ATTITUDE_QUATERNION.
    pub const ATTITUDE_QUATERNION: u32 = 31;
    /// LOCAL_POSITION_NED.
    pub const LOCAL_POSITION_NED: u32 = 32;
    /// GLOBAL_POSITION_INT.
    pub const GLOBAL_POSITION_INT: u32 = 33;
    /// MISSION_CURRENT.
    pub const MISSION_CURRENT: u32 = 42;
    /// VFR_HUD.
    pub const VFR_HUD: u32 = 74;
    /// POSITION_TARGET_LOCAL_NED.
    pub const POSITION_TARGET_LOCAL_NED: u32 = 85;
    /// HIGHRES_IMU.
    pub const HIGHRES_IMU: u32 = 105;
    /// ALTITUDE.
    pub const ALTITUDE: u32 = 141;
    /// BATTERY_STATUS.
    pub const BATTERY_STATUS: u32 = 147;
    /// AUTOPILOT_VERSION (on request only).
    pub const AUTOPILOT_VERSION: u32 = 148;
    /// HOME_POSITION.
    pub const HOME_POSITION: u32 = 242;
    /// EXTENDED_SYS_STATE.
    pub const EXTENDED_SYS_STATE: u32 = 245;
    /// ORBIT_EXECUTION_STATUS (in Orbit mode only).
    pub const ORBIT_EXECUTION_STATUS: u32 = 360;
}

use ids::*;

/// Which of PX4's stream profiles a link starts with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkKind {
    /// The API/offboard link (PX4 `-m onboard`).
    Api,
    /// The ground-station link (PX4 `-m normal`).
    Gcs,
}

/// Default rates (Hz) of every streamed message, per link kind.
pub fn default_rates(kind: LinkKind) -> &'static [(u32, f64)] {
    match kind {
        LinkKind::Api => &[
            (HEARTBEAT, 1.0),
            (SYS_STATUS, 5.0),
            (SYSTEM_TIME, 1.0),
            (GPS_RAW_INT, 10.0),
            (ATTITUDE, 100.0),
            (ATTITUDE_QUATERNION, 50.0),
            (LOCAL_POSITION_NED, 30.0),
            (GLOBAL_POSITION_INT, 50.0),
            (MISSION_CURRENT, 1.0),
            (VFR_HUD, 10.0),
            (POSITION_TARGET_LOCAL_NED, 10.0),
            (HIGHRES_IMU, 50.0),
            (ALTITUDE, 10.0),
            (BATTERY_STATUS, 0.5),
            (HOME_POSITION, 0.5),
            (EXTENDED_SYS_STATE, 5.0),
            (ORBIT_EXECUTION_STATUS, 5.0),
        ],
        LinkKind::Gcs => &[
            (HEARTBEAT, 1.0),
            (SYS_STATUS, 1.0),
            (SYSTEM_TIME, 1.0),
            (GPS_RAW_INT, 1.0),
            (ATTITUDE, 20.0),
            (ATTITUDE_QUATERNION, 10.0),
            (LOCAL_POSITION_NED, 10.0),
            (GLOBAL_POSITION_INT, 10.0),
            (MISSION_CURRENT, 1.0),
            (VFR_HUD, 4.0),
            (POSITION_TARGET_LOCAL_NED, 2.0),
            (HIGHRES_IMU, 0.0),
            (ALTITUDE, 1.0),
            (BATTERY_STATUS, 0.5),
            (HOME_POSITION, 0.5),
            (EXTENDED_SYS_STATE, 1.0),
            (ORBIT_EXECUTION_STATUS, 2.0),
        ],
    }
}

/// The messages of a REQUEST_DATA_STREAM stream id (ArduPilot's grouping).
pub fn data_stream(stream_id: u8) -> &'static [u32] {
    match stream_id {
        0 => &[
            SYS_STATUS,
            GPS_RAW_INT,
            ATTITUDE,
            ATTITUDE_QUATERNION,
            LOCAL_POSITION_NED,
            GLOBAL_POSITION_INT,
            MISSION_CURRENT,
            VFR_HUD,
            HIGHRES_IMU,
            ALTITUDE,
            BATTERY_STATUS,
            EXTENDED_SYS_STATE,
            SYSTEM_TIME,
        ],
        1 => &[HIGHRES_IMU, GPS_RAW_INT],
        2 => &[
            SYS_STATUS,
            EXTENDED_SYS_STATE,
            MISSION_CURRENT,
            GPS_RAW_INT,
            BATTERY_STATUS,
        ],
        6 => &[GLOBAL_POSITION_INT, LOCAL_POSITION_NED],
        10 => &[ATTITUDE, ATTITUDE_QUATERNION],
        11 => &[VFR_HUD],
        12 => &[SYSTEM_TIME, ALTITUDE, BATTERY_STATUS],
        _ => &[],
    }
}

/// Why an interval request was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateError {
    /// The message is not one this vehicle streams.
    Unsupported,
}

/// The schedule of every stream of one link, on the vehicle's clock (µs since boot, the
/// clock of every `time_boot_ms` the link sends): a stream at interval T is due when vehicle
/// time reaches its next due time, which then moves on by exactly T. The due times sit in a
/// heap, so [`Streams::next_due`] is one look and a stream that is off or not yet due costs
/// nothing however often the vehicle steps.
#[derive(Debug, Clone)]
pub struct Streams {
    kind: LinkKind,
    /// One per message of the link's profile, in [`default_rates`] order (a [`DueSet`] bit).
    slots: Vec<Slot>,
    /// (due time µs, slot, generation): the soonest first; entries of an older generation
    /// than their slot's were superseded by an interval change and are skipped.
    heap: BinaryHeap<Reverse<(u64, u8, u32)>>,
}

/// One stream's schedule.
#[derive(Debug, Clone, Copy)]
struct Slot {
    interval: Option<u64>,
    generation: u32,
}

/// The streams of one link due at one vehicle time: bits over the link's profile, in
/// [`default_rates`] order (every profile has fewer than 32 messages).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DueSet(pub u32);

impl DueSet {
    /// Whether no stream is due.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The message ids due, in profile order.
    pub fn ids(self, kind: LinkKind) -> impl Iterator<Item = u32> {
        default_rates(kind)
            .iter()
            .enumerate()
            .filter(move |(k, _)| self.0 & (1 << k) != 0)
            .map(|(_, &(id, _))| id)
    }
}

fn interval(hz: f64) -> Option<u64> {
    (hz > 0.0).then(|| (1e6 / hz).round().max(1.0) as u64)
}

impl Streams {
    /// The default profile of `kind`, every stream first due at vehicle time 0.
    pub fn new(kind: LinkKind) -> Self {
        let mut s = Streams {
            kind,
            slots: Vec::new(),
            heap: BinaryHeap::new(),
        };
        for (k, &(_, hz)) in default_rates(kind).iter().enumerate() {
            s.slots.push(Slot {
                interval: interval(hz),
                generation: 0,
            });
            if interval(hz).is_some() {
                s.heap.push(Reverse((0, k as u8, 0)));
            }
        }
        s
    }

    fn slot_of(&self, id: u32) -> Option<usize> {
        default_rates(self.kind).iter().position(|(m, _)| *m == id)
    }

    /// SET_MESSAGE_INTERVAL at vehicle time `now`: `interval_us` −1 stops the stream, 0
    /// restores its default, positive sets it (at least 1 ms, the vehicle's step). A running
    /// stream is next due at `now`, as PX4 sends the first message of a new interval at once.
    pub fn set_interval(&mut self, id: u32, interval_us: f64, now: u64) -> Result<(), RateError> {
        let k = self.slot_of(id).ok_or(RateError::Unsupported)?;
        let default = default_rates(self.kind)
            .get(k)
            .and_then(|&(_, hz)| interval(hz));
        let new = if !interval_us.is_finite() || interval_us < 0.0 {
            None
        } else if interval_us == 0.0 {
            default
        } else {
            Some((interval_us.round() as u64).max(1000))
        };
        let Some(slot) = self.slots.get_mut(k) else {
            return Err(RateError::Unsupported);
        };
        slot.interval = new;
        slot.generation = slot.generation.wrapping_add(1);
        if new.is_some() {
            self.heap.push(Reverse((now, k as u8, slot.generation)));
        }
        Ok(())
    }

    /// The interval of stream `id` in µs (None: off or unknown), for MESSAGE_INTERVAL.
    pub fn interval_of(&self, id: u32) -> Option<u64> {
        self.slot_of(id)
            .and_then(|k| self.slots.get(k))
            .and_then(|s| s.interval)
    }

    /// REQUEST_DATA_STREAM: every message of `stream_id` at `hz` (0 or `stop` turns it off).
    pub fn request_data_stream(&mut self, stream_id: u8, hz: u16, start: bool, now: u64) -> usize {
        let ids = data_stream(stream_id);
        for &id in ids {
            let us = if start && hz > 0 {
                1e6 / f64::from(hz)
            } else {
                -1.0
            };
            if let Err(RateError::Unsupported) = self.set_interval(id, us, now) {
                // a message of the group this link does not stream: the others still change
            }
        }
        ids.len()
    }

    /// The soonest due time of any running stream (vehicle µs), `u64::MAX` when all are off.
    pub fn next_due(&mut self) -> u64 {
        self.drop_superseded();
        self.heap.peek().map_or(u64::MAX, |Reverse((t, ..))| *t)
    }

    fn drop_superseded(&mut self) {
        while let Some(&Reverse((_, k, g))) = self.heap.peek() {
            if self
                .slots
                .get(usize::from(k))
                .is_some_and(|s| s.generation == g)
            {
                return;
            }
            self.heap.pop();
        }
    }

    /// The streams due at vehicle time `now`, each moved on by one interval from the due
    /// time it had (so the spacing in vehicle time is exact whatever the stepping), or to one
    /// interval after `now` when it has fallen a whole interval behind (a stream whose
    /// interval is shorter than the step, or a clock that jumped), never a burst.
    pub fn due(&mut self, now: u64) -> DueSet {
        let mut set = 0u32;
        loop {
            self.drop_superseded();
            let Some(&Reverse((t, k, g))) = self.heap.peek() else {
                break;
            };
            if t > now {
                break;
            }
            self.heap.pop();
            let Some(iv) = self.slots.get(usize::from(k)).and_then(|s| s.interval) else {
                continue;
            };
            set |= 1 << k;
            let next = if now >= t + iv { now + iv } else { t + iv };
            self.heap.push(Reverse((next, k, g)));
        }
        DueSet(set)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `steps` 1 ms steps from 0 and returns the vehicle times (µs) at which `id` was due.
    fn times_due(s: &mut Streams, id: u32, steps: u64) -> Vec<u64> {
        (0..steps)
            .map(|k| k * 1000)
            .filter(|&t| s.due(t).ids(LinkKind::Api).any(|m| m == id))
            .collect()
    }

    #[test]
    fn an_interval_set_is_kept_and_a_stall_does_not_burst() {
        let mut s = Streams::new(LinkKind::Gcs);
        s.set_interval(ATTITUDE, 100_000.0, 0).unwrap();
        assert_eq!(s.set_interval(9999, 1e5, 0), Err(RateError::Unsupported));
        let mut n = 0;
        for t in (0..1_000_000).step_by(5_000) {
            n += s
                .due(t)
                .ids(LinkKind::Gcs)
                .filter(|&m| m == ATTITUDE)
                .count();
        }
        assert_eq!(n, 10);
        assert!(s.due(5_000_000).ids(LinkKind::Gcs).any(|m| m == ATTITUDE));
        assert!(!s.due(5_000_001).ids(LinkKind::Gcs).any(|m| m == ATTITUDE));
        s.set_interval(ATTITUDE, -1.0, 0).unwrap();
        assert_eq!(s.interval_of(ATTITUDE), None);
        s.set_interval(ATTITUDE, 0.0, 0).unwrap();
        assert_eq!(s.interval_of(ATTITUDE), Some(50_000));
        assert_eq!(s.request_data_stream(10, 4, true, 0), 2);
        assert_eq!(s.interval_of(ATTITUDE_QUATERNION), Some(250_000));
    }

    #[test]
    fn due_times_are_exact_in_vehicle_time() {
        // ATTITUDE at PX4's 100 Hz on the API link: one second of 1 ms steps gives 100
        // samples exactly 10 ms apart, whatever the wall clock did meanwhile
        let mut s = Streams::new(LinkKind::Api);
        let t = times_due(&mut s, ATTITUDE, 1000);
        assert_eq!(t.len(), 100);
        assert!(t.windows(2).all(|w| w[1] - w[0] == 10_000), "{t:?}");
        // 30 Hz does not divide the 1 ms step: 33 or 34 ms apart, 30 in a second, no drift
        let mut s = Streams::new(LinkKind::Api);
        let t = times_due(&mut s, LOCAL_POSITION_NED, 10_000);
        assert_eq!(t.len(), 300);
        assert!(t.windows(2).all(|w| matches!(w[1] - w[0], 33_000 | 34_000)));
        assert_eq!(t[299], 9_967_000); // 299 intervals of 33 333 µs, rounded up to a step
    }

    #[test]
    fn the_next_due_time_skips_what_is_off_and_a_new_interval_starts_now() {
        let mut s = Streams::new(LinkKind::Gcs);
        assert_eq!(s.next_due(), 0);
        let first = s.due(0);
        // every stream of the GCS profile that is on, HIGHRES_IMU (0 Hz) not among them
        assert!(!first.ids(LinkKind::Gcs).any(|m| m == HIGHRES_IMU));
        assert!(first.ids(LinkKind::Gcs).any(|m| m == HEARTBEAT));
        assert_eq!(s.next_due(), 50_000); // ATTITUDE at 20 Hz
        assert!(s.due(49_999).is_empty());
        s.set_interval(HIGHRES_IMU, 2_000.0, 60_500).unwrap();
        assert_eq!(s.next_due(), 50_000);
        s.due(50_000);
        assert_eq!(s.next_due(), 60_500);
        let t: Vec<u64> = (60..70)
            .map(|k| k * 1000)
            .filter(|&t| s.due(t).ids(LinkKind::Gcs).any(|m| m == HIGHRES_IMU))
            .collect();
        // due at 60.5 ms (seen at the 61 ms step), then every 2 ms of vehicle time
        assert_eq!(t, vec![61_000, 63_000, 65_000, 67_000, 69_000]);
        // every stream off: nothing is ever due
        for &(id, _) in default_rates(LinkKind::Gcs) {
            s.set_interval(id, -1.0, 0).unwrap();
        }
        assert_eq!(s.next_due(), u64::MAX);
        assert!(s.due(u64::MAX - 1).is_empty());
    }
}
