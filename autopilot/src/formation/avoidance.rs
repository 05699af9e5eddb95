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
#[derive(Debug, Clone, Default)]
pub struct SpatialGrid {
    cell: f64,
    /// (cell key, vehicle), sorted by key.
    entries: Vec<(u64, usize)>,
}

fn cell_of(p: &Vector3<f64>, cell: f64) -> [i64; 3] {
    [
        (p.x / cell).floor() as i64,
        (p.y / cell).floor() as i64,
        (p.z / cell).floor() as i64,
    ]
}

fn key(c: [i64; 3]) -> u64 {
    // 21 bits per axis, wrapping: distinct cells collide only 2²¹ cells (≈ 3000 km) apart.
    let m = (1u64 << 21) - 1;
    ((c[0] as u64 & m) << 42) | ((c[1] as u64 & m) << 21) | (c[2] as u64 & m)
}

impl SpatialGrid {
    /// Rebuilds the grid over `positions` with cells of `cell` metres (reuses its memory).
    pub fn rebuild(&mut self, positions: impl Iterator<Item = Vector3<f64>>, cell: f64) {
        self.cell = cell;
        self.entries.clear();
        self.entries.extend(
            positions
                .enumerate()
                .map(|(i, p)| (key(cell_of(&p, cell)), i)),
        );
        self.entries.sort_unstable();
    }

    /// Calls `visit` with every vehicle in the 27 cells around `p` (a superset of those
    /// within one cell size).
    pub fn near(&self, p: &Vector3<f64>, mut visit: impl FnMut(usize)) {
        let c = cell_of(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = key([c[0] + dx, c[1] + dy, c[2] + dz]);
                    let start = self.entries.partition_point(|e| e.0 < k);
                    for e in self.entries[start..].iter().take_while(|e| e.0 == k) {
                        visit(e.1);
                    }
                }
            }
        }
    }
}

impl Avoidance {
    /// Pushes each command away from every other vehicle measured within the shell.
    ///
    /// The offset from neighbour j is o = gain·(d_min − r)·r̂ (r̂ from j to this vehicle).
    /// While the two close in, half their measured closing speed is also added to the
    /// velocity feed-forward, away from each other: a slow position loop alone reacts too
    /// late to two vehicles closing at 2 m/s. The velocity term acts only while they close
    /// (feeding back the full relative velocity both ways would make a loop of gain one with
    /// the vehicles' own motion). Vehicles farther apart than d_min are untouched.
    pub fn apply(&self, fixes: &[VehicleFix], grid: &mut SpatialGrid, commands: &mut [Reference]) {
        if !self.enabled || self.min_separation <= 0.0 {
            return;
        }
        let d = self.min_separation;
        grid.rebuild(fixes.iter().map(|f| f.position), d);
        for (i, (me, c)) in fixes.iter().zip(commands.iter_mut()).enumerate() {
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
