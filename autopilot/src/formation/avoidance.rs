//! The collision-avoidance layer: potential-field repulsion between vehicles closer than a
//! minimum separation, with neighbours found through a spatial grid (not O(N²)).

use super::Reference;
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
    /// Fraction of the intrusion a command is moved per neighbour (1 moves it back to the
    /// edge of the shell, split between the two).
    pub gain: f64,
}

impl Default for Avoidance {
    /// 1.5 m shell (about two and a half rotor spans of the X-4), full gain.
    fn default() -> Self {
        Avoidance {
            enabled: true,
            min_separation: 1.5,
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
    /// Moves each command away from every other vehicle measured within the shell: by
    /// `gain`·(d_min − r)/2 along the line between them, so that two intruding vehicles
    /// are commanded back to the shell's edge. Commands of vehicles far apart are untouched.
    pub fn apply(
        &self,
        positions: &[Vector3<f64>],
        grid: &mut SpatialGrid,
        commands: &mut [Reference],
    ) {
        if !self.enabled || self.min_separation <= 0.0 {
            return;
        }
        let d = self.min_separation;
        grid.rebuild(positions.iter().copied(), d);
        for (i, (p, c)) in positions.iter().zip(commands.iter_mut()).enumerate() {
            let mut push = Vector3::zeros();
            grid.near(p, |j| {
                if j != i {
                    let r = p - positions[j];
                    let dist = r.norm();
                    if dist < d && dist > 1e-9 {
                        push += r * (0.5 * self.gain * (d - dist) / dist);
                    }
                }
            });
            c.position += push;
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
        let pos = vec![
            Vector3::new(0.0, 0.0, -2.0),
            Vector3::new(1.0, 0.0, -2.0),
            Vector3::new(9.0, 0.0, -2.0),
        ];
        let mut cmds: Vec<Reference> = pos.iter().map(|&p| Reference::hold(p)).collect();
        Avoidance::default().apply(&pos, &mut SpatialGrid::default(), &mut cmds);
        assert!((cmds[1].position.x - cmds[0].position.x - 1.5).abs() < 1e-12);
        assert_eq!(cmds[2].position, pos[2]);
        let mut off: Vec<Reference> = pos.iter().map(|&p| Reference::hold(p)).collect();
        Avoidance::off().apply(&pos, &mut SpatialGrid::default(), &mut off);
        assert_eq!(off[1].position, pos[1]);
    }
}
