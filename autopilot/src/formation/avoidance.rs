//! The collision-avoidance layer: potential-field repulsion between vehicles closer than a
//! minimum separation, with neighbours found through a spatial grid (not O(N²)).

use super::{Reference, VehicleFix};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Settings of the repulsion layer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Avoidance {
    /// Apply it (on by default; the chapter's `paper` flies without it: soft collisions are
    /// tolerated there).
    pub enabled: bool,
    /// Distance below which two vehicles push each other's commands apart, m.
    pub min_separation: f64,
    /// Fraction of the intrusion each of the two commands is moved back (1: each is
    /// commanded as far out as the other is inside the shell).
    pub gain: f64,
}

impl Default for Avoidance {
    /// 2 m shell (about three rotor spans of the X-4, with room for the vehicles' lag), full gain.
    fn default() -> Self {
        Avoidance {
            enabled: true,
            min_separation: 2.0,
            gain: 1.0,
        }
    }
}

impl Avoidance {
    /// Off: the chapter's setting.
    pub fn off() -> Self {
        Avoidance {
            enabled: false,
            ..Avoidance::default()
        }
    }
}

/// A uniform grid over 3-D space with cells of one shell size, rebuilt every step from the
/// measured positions; a query visits only the 27 cells around a point.
///
/// Keys put z in the low bits, offset so that neighbouring cells get consecutive keys: the
/// three cells of a vertical column are one contiguous run of the sorted keys, so a query
/// costs nine binary searches instead of 27 (it runs for every vehicle every step).
#[derive(Debug, Clone, Default)]
pub struct SpatialGrid {
    cell: f64,
    /// (cell key, vehicle), sorted by key (then vehicle); rebuilt in place every step.
    entries: Vec<(u64, usize)>,
    /// The keys of `entries`, alone, so the binary searches touch half the memory.
    keys: Vec<u64>,
}

fn cell_of(p: &Vector3<f64>, cell: f64) -> [i64; 3] {
    [
        floor_index(p.x / cell),
        floor_index(p.y / cell),
        floor_index(p.z / cell),
    ]
}

/// `x.floor() as i64`, without the call into libm that `floor` is on the x86-64 baseline
/// (no SSE4.1 rounding instruction): truncate, then step down for negative fractions. The
/// same value for every `x`, NaN and infinities included (the cast saturates either way).
fn floor_index(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// Bits per axis of a key.
const AXIS_BITS: u32 = 21;
const AXIS_MASK: u64 = (1 << AXIS_BITS) - 1;
/// Added to each cell index so that cells around the origin (−1, 0, 1, …) map to
/// consecutive unsigned values.
const AXIS_BIAS: i64 = 1 << (AXIS_BITS - 1);

fn axis(c: i64) -> u64 {
    c.wrapping_add(AXIS_BIAS) as u64 & AXIS_MASK
}

fn key(c: [i64; 3]) -> u64 {
    // 21 bits per axis, wrapping: distinct cells collide only 2²¹ cells (≈ 3000 km) apart.
    (axis(c[0]) << (2 * AXIS_BITS)) | (axis(c[1]) << AXIS_BITS) | axis(c[2])
}

impl SpatialGrid {
    /// Rebuilds the grid over `positions` with cells of `cell` metres (reuses its memory).
    ///
    /// The entries are re-keyed in the last build's order and sorted from there: from one
    /// step to the next few vehicles change cell, so that order is nearly sorted already
    /// and the sort is about one pass (the step's serial part, which a full sort of 300
    /// vehicles made ≈ 2 % of a run). The sorted entries are the same whatever the start.
    pub fn rebuild(&mut self, positions: impl Iterator<Item = Vector3<f64>>, cell: f64) {
        self.cell = cell;
        // `keys` holds each vehicle's key by vehicle until the entries are sorted.
        self.keys.clear();
        self.keys.extend(positions.map(|p| key(cell_of(&p, cell))));
        if self.entries.len() == self.keys.len() {
            for e in &mut self.entries {
                e.0 = self.keys[e.1];
            }
        } else {
            self.entries.clear();
            self.entries.extend(self.keys.iter().copied().zip(0..));
        }
        sort_nearly_sorted(&mut self.entries);
        self.keys.clear();
        self.keys.extend(self.entries.iter().map(|e| e.0));
    }

    /// Calls `visit` with every vehicle in the 27 cells around `p` (a superset of those
    /// within one cell size), cell by cell in (x, y, z) order and by vehicle within a cell.
    pub fn near(&self, p: &Vector3<f64>, mut visit: impl FnMut(usize)) {
        let c = cell_of(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let low = key([c[0] + dx, c[1] + dy, c[2] - 1]);
                let high = key([c[0] + dx, c[1] + dy, c[2] + 1]);
                if high == low + 2 {
                    self.visit_keys(low, high, &mut visit);
                } else {
                    // The column wraps around the key space (2²⁰ cells from the origin).
                    for dz in -1..=1 {
                        let k = key([c[0] + dx, c[1] + dy, c[2] + dz]);
                        self.visit_keys(k, k, &mut visit);
                    }
                }
            }
        }
    }

    /// Visits the entries with keys in `low..=high`, in sorted order.
    fn visit_keys(&self, low: u64, high: u64, visit: &mut impl FnMut(usize)) {
        let start = self.keys.partition_point(|&k| k < low);
        for (k, e) in self.keys[start..].iter().zip(&self.entries[start..]) {
            if *k > high {
                break;
            }
            visit(e.1);
        }
    }
}

/// Insertion sort, for entries that are nearly in order (cost: one pass plus one swap per
/// inversion); falls back to a full sort once the swaps exceed a few per entry.
fn sort_nearly_sorted(v: &mut [(u64, usize)]) {
    let mut budget = 4 * v.len();
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            if budget == 0 {
                v.sort_unstable();
                return;
            }
            v.swap(j - 1, j);
            j -= 1;
            budget -= 1;
        }
    }
}

impl Avoidance {
    /// Pushes each command away from every other vehicle measured within the shell:
    /// [`Avoidance::prepare`], then [`Avoidance::repel`] for each vehicle in index order.
    pub fn apply(&self, fixes: &[VehicleFix], grid: &mut SpatialGrid, commands: &mut [Reference]) {
        if !self.prepare(fixes, grid) {
            return;
        }
        for (i, c) in commands.iter_mut().enumerate() {
            self.repel(i, fixes, grid, c);
        }
    }

    /// The serial part of the layer, once per step: rebuilds `grid` over the measured
    /// positions. `false` if the layer is off (then there is nothing to repel).
    ///
    /// After it, each vehicle's [`Avoidance::repel`] reads only `fixes` and `grid`, so a
    /// caller may run them on several threads and get exactly what [`Avoidance::apply`]
    /// gives.
    pub fn prepare(&self, fixes: &[VehicleFix], grid: &mut SpatialGrid) -> bool {
        if !self.enabled || self.min_separation <= 0.0 {
            return false;
        }
        grid.rebuild(fixes.iter().map(|f| f.position), self.min_separation);
        true
    }

    /// Pushes vehicle `i`'s command `c` away from every other vehicle measured within the
    /// shell, through the `grid` that [`Avoidance::prepare`] built over these `fixes`.
    ///
    /// The offset from neighbour j is o = gain·(d_min − r)·r̂ (r̂ from j to this vehicle).
    /// While the two close in, half their measured closing speed is also added to the
    /// velocity feed-forward, away from each other: a slow position loop alone reacts too
    /// late to two vehicles closing at 2 m/s. The velocity term acts only while they close
    /// (feeding back the full relative velocity both ways would make a loop of gain one with
    /// the vehicles' own motion). Vehicles farther apart than d_min are untouched.
    pub fn repel(&self, i: usize, fixes: &[VehicleFix], grid: &SpatialGrid, c: &mut Reference) {
        let Some(me) = fixes.get(i) else {
            return;
        };
        let d = self.min_separation;
        let (mut push, mut rate) = (Vector3::zeros(), Vector3::zeros());
        grid.near(&me.position, |j| {
            if j == i {
                return;
            }
            let r = me.position - fixes[j].position;
            let dist = r.norm();
            if dist >= d || dist < 1e-9 {
                return;
            }
            let n = r / dist;
            // Closing speed along the line between them (positive when approaching).
            let closing = -n.dot(&(me.velocity - fixes[j].velocity));
            push += n * (self.gain * (d - dist));
            rate += n * (0.5 * self.gain * closing.max(0.0));
        });
        c.position += push;
        c.velocity += rate;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_index_is_floor_for_every_kind_of_number() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            -1e-300,
            f64::MIN_POSITIVE,
            2f64.powi(52) + 0.5,
            -(2f64.powi(52) + 0.5),
            2f64.powi(53),
            2f64.powi(63),
            -(2f64.powi(63)),
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        xs.extend((0..20_000).map(|i| (i as f64 * 0.618_033_988_7).sin() * 10f64.powi(i % 19 - 6)));
        for x in xs {
            assert_eq!(floor_index(x), x.floor() as i64, "{x:e}");
        }
    }

    #[test]
    fn the_grid_finds_exactly_the_neighbours_brute_force_finds() {
        let pts: Vec<Vector3<f64>> = (0..400)
            .map(|i| {
                let f = i as f64;
                Vector3::new(
                    (f * 0.37).sin() * 10.0,
                    (f * 0.91).cos() * 10.0,
                    -(f * 0.13).sin() * 3.0,
                )
            })
            .collect();
        let mut grid = SpatialGrid::default();
        grid.rebuild(pts.iter().copied(), 1.5);
        for (i, p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            grid.near(p, |j| {
                if j != i && (p - pts[j]).norm() < 1.5 {
                    found.push(j)
                }
            });
            found.sort_unstable();
            let brute: Vec<usize> = (0..pts.len())
                .filter(|&j| j != i && (p - pts[j]).norm() < 1.5)
                .collect();
            assert_eq!(found, brute, "vehicle {i}");
        }
    }

    /// A grid rebuilt after the vehicles moved, a little (nearly in order) or a lot (the
    /// full sort), holds exactly what a fresh grid over the same positions holds.
    #[test]
    fn a_rebuilt_grid_is_a_fresh_one() {
        let at = |shift: f64| -> Vec<Vector3<f64>> {
            (0..300)
                .map(|i| {
                    let f = i as f64;
                    Vector3::new(
                        (f * 0.37 + shift).sin() * 20.0,
                        (f * 0.91 - shift).cos() * 20.0,
                        -(f * 0.13).sin() * 6.0,
                    )
                })
                .collect()
        };
        let mut grid = SpatialGrid::default();
        for shift in [0.0, 0.001, 0.002, 0.05, 2.0, 2.001] {
            grid.rebuild(at(shift).into_iter(), 2.0);
            let mut fresh = SpatialGrid::default();
            fresh.rebuild(at(shift).into_iter(), 2.0);
            assert_eq!(grid.entries, fresh.entries, "shift {shift}");
            assert_eq!(grid.keys, fresh.keys, "shift {shift}");
            assert!(grid.entries.is_sorted());
        }
        grid.rebuild(at(0.0).into_iter().take(10), 2.0);
        assert_eq!(grid.entries.len(), 10);
        assert!(grid.entries.is_sorted());
    }

    #[test]
    fn neighbours_come_cell_by_cell_in_xyz_order_even_where_keys_wrap() {
        // Columns straddling the origin and the wrap of the key space, in z, y or both.
        let far = (AXIS_BIAS - 1) as f64 * 2.0;
        for (y0, z0) in [(0.0, 0.0), (0.0, far), (far, 0.0), (far, far)] {
            let pts: Vec<Vector3<f64>> = (0..60)
                .map(|i| {
                    let f = i as f64;
                    Vector3::new(
                        (f * 0.37).sin() * 3.0,
                        y0 + (f * 0.91).cos() * 3.0,
                        z0 + (f * 0.13).sin() * 3.0,
                    )
                })
                .collect();
            let mut grid = SpatialGrid::default();
            grid.rebuild(pts.iter().copied(), 2.0);
            for p in &pts {
                let mut got = Vec::new();
                grid.near(p, |j| got.push(j));
                let c = cell_of(p, 2.0);
                let mut want = Vec::new();
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            let k = key([c[0] + dx, c[1] + dy, c[2] + dz]);
                            want.extend(
                                (0..pts.len()).filter(|&j| key(cell_of(&pts[j], 2.0)) == k),
                            );
                        }
                    }
                }
                assert_eq!(got, want);
            }
        }
    }

    #[test]
    fn two_intruders_are_commanded_back_to_the_shell() {
        let pos = [
            Vector3::new(0.0, 0.0, -2.0),
            Vector3::new(1.0, 0.0, -2.0),
            Vector3::new(9.0, 0.0, -2.0),
        ];
        // vehicles 0 and 1 close at 1 m/s
        let vel = [
            Vector3::new(0.5, 0.0, 0.0),
            Vector3::new(-0.5, 0.0, 0.0),
            Vector3::zeros(),
        ];
        let fixes: Vec<VehicleFix> = pos
            .iter()
            .zip(&vel)
            .map(|(&position, &velocity)| VehicleFix { position, velocity })
            .collect();
        let mut cmds: Vec<Reference> = pos.iter().map(|&p| Reference::hold(p)).collect();
        Avoidance::default().apply(&fixes, &mut SpatialGrid::default(), &mut cmds);
        // each is commanded 1 m out (the intrusion into the 2 m shell), so 3 m apart ...
        assert!((cmds[1].position.x - cmds[0].position.x - 3.0).abs() < 1e-12);
        // ... and told to move apart at half the speed they close
        assert!(
            (cmds[0].velocity.x + 0.5).abs() < 1e-12,
            "{}",
            cmds[0].velocity.x
        );
        assert_eq!(cmds[2].position, pos[2]);
        let mut off: Vec<Reference> = pos.iter().map(|&p| Reference::hold(p)).collect();
        Avoidance::off().apply(&fixes, &mut SpatialGrid::default(), &mut off);
        assert_eq!(off[1].position, pos[1]);
    }
}
