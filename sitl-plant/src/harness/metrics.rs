//! The figures of merit of a run, accumulated step by step: tracking error per vehicle,
//! separation error per neighbour pair, torque saturation, tilt, fault recovery.

use autopilot::formation::SlotIndex;
use nalgebra::Vector3;
use serde::Serialize;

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
        }
    }

    /// The neighbour pairs scored from now on, each with its nominal distance (they change
    /// when the formation is rebuilt in flight). A pair scored before keeps its figures.
    pub fn set_pairs(&mut self, pairs: impl Iterator<Item = (usize, usize, f64)>) {
        self.active.clear();
        for (a, b, nominal) in pairs {
            let pair = (a.min(b), a.max(b));
            let i = match self
                .pairs
                .iter()
                .position(|p| p.pair == pair && p.nominal == nominal)
            {
                Some(i) => i,
                None => {
                    self.pairs.push(PairMetrics {
                        pair,
                        nominal,
                        error: WindowStat::default(),
                    });
                    self.pairs.len() - 1
                }
            };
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
        if in_window {
            for &i in &self.active {
                let p = &mut self.pairs[i];
                let d = (samples[p.pair.0].position - samples[p.pair.1].position).norm();
                p.error.add((d - p.nominal).abs());
            }
        }
    }
}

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
