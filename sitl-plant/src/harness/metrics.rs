//! The figures of merit of a run, accumulated step by step: tracking error per vehicle,
//! separation error per neighbour pair, torque saturation, tilt, fault recovery.

use autopilot::formation::{SlotIndex, SpatialGrid};
use nalgebra::Vector3;
use serde::Serialize;
use std::collections::HashMap;

/// RMS and maximum of a non-negative quantity over a time window.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct WindowStat {
    /// Root mean square over the samples in the window.
    pub rms: f64,
    /// Largest sample in the window.
    pub max: f64,
    #[serde(skip)]
    sum_sq: f64,
    #[serde(skip)]
    count: u64,
}

impl WindowStat {
    /// Adds one sample.
    pub fn add(&mut self, x: f64) {
        self.sum_sq += x * x;
        self.count += 1;
        self.max = self.max.max(x);
        self.rms = (self.sum_sq / self.count as f64).sqrt();
    }

    /// Number of samples taken.
    pub fn samples(&self) -> u64 {
        self.count
    }
}

/// How a vehicle rode out a fault that started at `start`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct FaultRecovery {
    /// When the fault began, s.
    pub start: f64,
    /// Largest position error from the fault's start to the end of the run, m.
    pub peak_error: f64,
    /// Time from the fault's start until the error last left a 5 cm band, s
    /// (0 if it never did; the run's remaining length if it never came back).
    pub time_to_5cm: f64,
}

/// Per-vehicle figures.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct VehicleMetrics {
    /// Vehicle index (0 the leader).
    pub vehicle: usize,
    /// |p − p_c| over the metric window, m.
    pub position_error: WindowStat,
    /// |p − p_r| from t = 2.5 s (after the take-off) to the end, where p_r is the shaped
    /// reference the controller actually tracked (equal to p_c for smooth commands), m.
    pub tracking_error: WindowStat,
    /// Whether the vehicle came back down on the ground after it had taken off (climbed
    /// above 0.5 m).
    pub ground_contact_after_takeoff: bool,
    #[serde(skip)]
    lifted_off: bool,
    /// Total time any motor's applied torque sat at a torque limit (after t = 0.5 s), s.
    pub torque_saturation_time: f64,
    /// Largest tilt after the first 0.5 s, degrees.
    pub max_tilt_deg: f64,
    /// First time the tilt passed 90°, s, if it did.
    pub tumbled_at: Option<f64>,
    /// Fault recovery, for a vehicle with a fault.
    pub fault: Option<FaultRecovery>,
}

/// Separation error of one neighbour pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairMetrics {
    /// The two vehicles.
    pub pair: (usize, usize),
    /// The distance the formation asks for, m.
    pub nominal: f64,
    /// ||p_a − p_b| − nominal| over the metric window, m.
    pub error: WindowStat,
}

/// How the separations settled after the formation was rebuilt in flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LayoutChange {
    /// When the change happened, s.
    pub at: f64,
    /// Time from the change until every neighbour separation was last outside
    /// [`SETTLED_SEPARATION`] of its new nominal distance, s (until the next change or the
    /// end of the run).
    pub separations_settle_s: f64,
    /// Whether they were inside the band at the end of that period.
    pub settled: bool,
}

/// The band a separation must be inside to count as settled, m.
pub const SETTLED_SEPARATION: f64 = 0.2;

/// The closest two vehicles came during the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ClosestApproach {
    /// When, s.
    pub t: f64,
    /// The two vehicles.
    pub pair: (usize, usize),
    /// Their distance, m.
    pub distance: f64,
}

/// Neighbour pairs of a triangular formation of `n` vehicles: every edge of the lattice
/// (each pair at distance d), which for three vehicles is all three pairs. O(n).
pub fn neighbour_pairs(n: usize) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for i in 0..n {
        let s = SlotIndex::of_vehicle(i);
        let candidates = [
            (s.col < s.row).then(|| SlotIndex {
                row: s.row,
                col: s.col + 1,
            }),
            Some(SlotIndex {
                row: s.row + 1,
                col: s.col,
            }),
            Some(SlotIndex {
                row: s.row + 1,
                col: s.col + 1,
            }),
        ];
        for c in candidates.into_iter().flatten() {
            let j = c.vehicle();
            if j < n {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// One vehicle's state at a step, as the metrics need it.
#[derive(Debug, Clone, Copy)]
pub struct MetricSample {
    /// True position, m.
    pub position: Vector3<f64>,
    /// Position command, m.
    pub command: Vector3<f64>,
    /// Shaped reference the controller tracked, m.
    pub reference: Vector3<f64>,
    /// Resting on the ground.
    pub on_ground: bool,
    /// Tilt of the body z axis from the vertical, rad.
    pub tilt: f64,
    /// Whether any motor torque sits at a limit this step.
    pub torque_at_limit: bool,
}

/// Accumulates all figures of a run.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    window: (f64, f64),
    dt: f64,
    /// Per-vehicle figures so far.
    pub vehicles: Vec<VehicleMetrics>,
    /// Per-pair figures so far.
    pairs: Vec<PairMetrics>,
    /// Indices into `pairs` scored at this step.
    active: Vec<usize>,
    /// Where each (pair, nominal distance bits) sits in `pairs`, so a new layout of a large
    /// swarm finds its pairs in O(P) instead of searching the list for each (O(P²)).
    pair_index: HashMap<((usize, usize), u64), usize>,
    /// Changes of the layout after the first, with their settling.
    pub changes: Vec<LayoutChange>,
    /// The closest approach of any two vehicles so far (checked every 10 ms).
    pub closest: Option<ClosestApproach>,
    layouts_seen: usize,
    grid: SpatialGrid,
    steps: u64,
}

impl MetricsRecorder {
    /// A recorder for `n` vehicles; `faults` gives each faulted vehicle and its fault start.
    /// Neighbour pairs come from [`MetricsRecorder::set_pairs`].
    pub fn new(n: usize, window: (f64, f64), dt: f64, faults: &[(usize, f64)]) -> Self {
        let vehicles = (0..n)
            .map(|i| VehicleMetrics {
                vehicle: i,
                fault: faults.iter().find(|f| f.0 == i).map(|f| FaultRecovery {
                    start: f.1,
                    ..Default::default()
                }),
                ..Default::default()
            })
            .collect();
        MetricsRecorder {
            window,
            dt,
            vehicles,
            pairs: Vec::new(),
            active: Vec::new(),
            pair_index: HashMap::new(),
            changes: Vec::new(),
            closest: None,
            layouts_seen: 0,
            grid: SpatialGrid::default(),
            steps: 0,
        }
    }

    /// The neighbour pairs scored from now on, each with its nominal distance (they change
    /// when the formation is rebuilt in flight). A pair scored before keeps its figures.
    pub fn set_pairs(&mut self, t: f64, pairs: impl Iterator<Item = (usize, usize, f64)>) {
        self.layouts_seen += 1;
        if self.layouts_seen > 1 {
            self.changes.push(LayoutChange {
                at: t,
                separations_settle_s: 0.0,
                settled: true,
            });
        }
        self.active.clear();
        for (a, b, nominal) in pairs {
            let pair = (a.min(b), a.max(b));
            // Keyed by the bits of `nominal`: the same as comparing with == for every
            // distance a layout can have (finite and, being a spacing, never −0).
            let next = self.pairs.len();
            let i = *self
                .pair_index
                .entry((pair, nominal.to_bits()))
                .or_insert(next);
            if i == next {
                self.pairs.push(PairMetrics {
                    pair,
                    nominal,
                    error: WindowStat::default(),
                });
            }
            self.active.push(i);
        }
    }

    /// The figures of every pair scored during the window, in the order first scored.
    pub fn scored_pairs(&self) -> Vec<PairMetrics> {
        self.pairs
            .iter()
            .filter(|p| p.error.samples() > 0)
            .cloned()
            .collect()
    }

    /// Takes one step's samples (one per vehicle, index order) at time `t`.
    pub fn observe(&mut self, t: f64, samples: &[MetricSample]) {
        let in_window = t >= self.window.0 - 1e-9 && t <= self.window.1 + 1e-9;
        for (m, s) in self.vehicles.iter_mut().zip(samples) {
            let e = (s.position - s.command).norm();
            if in_window {
                m.position_error.add(e);
            }
            if t >= 2.5 {
                m.tracking_error.add((s.position - s.reference).norm());
            }
            // Taken off means clear of the ground by half a metre: a hop at spool-up is not
            // a take-off, and coming back down after one is not a touchdown.
            if -s.position.z > 0.5 {
                m.lifted_off = true;
            } else if s.on_ground && m.lifted_off {
                m.ground_contact_after_takeoff = true;
            }
            if t >= 0.5 {
                m.max_tilt_deg = m.max_tilt_deg.max(s.tilt.to_degrees());
                if s.torque_at_limit {
                    m.torque_saturation_time += self.dt;
                }
            }
            if m.tumbled_at.is_none() && s.tilt > std::f64::consts::FRAC_PI_2 {
                m.tumbled_at = Some(t);
            }
            if let Some(f) = m.fault.as_mut().filter(|f| t >= f.start) {
                f.peak_error = f.peak_error.max(e);
                if e > 0.05 {
                    f.time_to_5cm = t - f.start;
                }
            }
        }
        let mut all_settled = true;
        for &i in &self.active {
            let p = &mut self.pairs[i];
            let d = (samples[p.pair.0].position - samples[p.pair.1].position).norm();
            let e = (d - p.nominal).abs();
            all_settled &= e <= SETTLED_SEPARATION;
            if in_window {
                p.error.add(e);
            }
        }
        if let Some(c) = self.changes.last_mut() {
            c.settled = all_settled;
            if !all_settled {
                c.separations_settle_s = t - c.at;
            }
        }
        if self.steps.is_multiple_of(10) && samples.len() > 1 {
            self.closest_approach(t, samples);
        }
        self.steps += 1;
    }
}

impl MetricsRecorder {
    /// Updates the closest approach with this step's positions, through a spatial grid so
    /// large swarms cost O(N): only pairs nearer than [`CLOSE_RANGE`] are examined.
    fn closest_approach(&mut self, t: f64, samples: &[MetricSample]) {
        self.grid
            .rebuild(samples.iter().map(|s| s.position), CLOSE_RANGE);
        let mut best = self.closest;
        for (i, s) in samples.iter().enumerate() {
            self.grid.near(&s.position, |j| {
                if j > i {
                    let d = (s.position - samples[j].position).norm();
                    if d < CLOSE_RANGE && best.is_none_or(|b| d < b.distance) {
                        best = Some(ClosestApproach {
                            t,
                            pair: (i, j),
                            distance: d,
                        });
                    }
                }
            });
        }
        self.closest = best;
    }
}

/// Pairs farther apart than this are not tracked for the closest approach, m.
pub const CLOSE_RANGE: f64 = 2.5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_stat_rms_and_max() {
        let mut w = WindowStat::default();
        for x in [3.0, 4.0] {
            w.add(x);
        }
        assert!((w.rms - (12.5f64).sqrt()).abs() < 1e-12);
        assert_eq!(w.max, 4.0);
    }

    #[test]
    fn three_vehicles_have_three_pairs_and_six_have_nine() {
        assert_eq!(neighbour_pairs(3), vec![(0, 1), (0, 2), (1, 2)]);
        assert_eq!(neighbour_pairs(6).len(), 9);
        assert_eq!(neighbour_pairs(1).len(), 0);
    }
}
