//! The triangular slot lattice of the chapter's figure 4, for any number of vehicles.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Where a vehicle sits in the triangle: row `row` (0 is the leader's) holds `row + 1`
/// slots, `col` 0 on the right of the track (seen from behind, NED −y side first, where
/// `paper`'s follower 1 flies) to `row` on the left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SlotIndex {
    /// Row behind the leader, 0 for the leader.
    pub row: usize,
    /// Position in the row, 0 to `row`.
    pub col: usize,
}

impl SlotIndex {
    /// The slot of vehicle `index` when rows are filled in order (0 → (0,0), 1 → (1,0),
    /// 2 → (1,1), 3 → (2,0), …).
    pub fn of_vehicle(index: usize) -> SlotIndex {
        // largest row with row(row+1)/2 ≤ index
        let mut row = (((8 * index + 1) as f64).sqrt() as usize).saturating_sub(1) / 2;
        while (row + 1) * (row + 2) / 2 <= index {
            row += 1;
        }
        while row * (row + 1) / 2 > index {
            row -= 1;
        }
        SlotIndex {
            row,
            col: index - row * (row + 1) / 2,
        }
    }

    /// The vehicle index of this slot (inverse of [`SlotIndex::of_vehicle`]).
    pub fn vehicle(self) -> usize {
        self.row * (self.row + 1) / 2 + self.col
    }
}

/// The formation's shape: every nearest-neighbour distance `spacing`, each row
/// `vertical_separation` above (or below) the one ahead of it.
///
/// The triangle is equilateral in 3-D, so the along-track offset between rows is
/// a = √(3d²/4 − h²) (2.398 m for the chapter's d = 3 m, h = 1 m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationGeometry {
    /// Distance d between neighbours, m.
    pub spacing: f64,
    /// Vertical separation h between rows, m.
    pub vertical_separation: f64,
    /// Followers fly above the leader (out of its downwash and away from the ground) when true.
    pub followers_above: bool,
}

impl Default for FormationGeometry {
    /// The chapter's formation: d = 3 m, h = 1 m, followers above.
    fn default() -> Self {
        FormationGeometry {
            spacing: 3.0,
            vertical_separation: 1.0,
            followers_above: true,
        }
    }
}

impl FormationGeometry {
    /// Checks that the triangle exists: d > 0, h ≥ 0 and h < (√3/2)·d.
    pub fn validate(&self) -> Result<(), String> {
        let ok = |x: f64| x.is_finite();
        if !ok(self.spacing) || self.spacing <= 0.0 {
            return Err(format!("spacing must be positive, got {}", self.spacing));
        }
        if !ok(self.vertical_separation) || self.vertical_separation < 0.0 {
            return Err(format!(
                "vertical_separation must be ≥ 0, got {}",
                self.vertical_separation
            ));
        }
        if 3.0 * self.spacing.powi(2) / 4.0 - self.vertical_separation.powi(2) <= 0.0 {
            return Err(format!(
                "vertical_separation {} m is too large for spacing {} m (needs h < 0.866·d)",
                self.vertical_separation, self.spacing
            ));
        }
        Ok(())
    }

    /// Along-track offset a between consecutive rows, m.
    pub fn along_track(&self) -> f64 {
        (0.75 * self.spacing.powi(2) - self.vertical_separation.powi(2))
            .max(0.0)
            .sqrt()
    }

    fn vertical(&self) -> f64 {
        if self.followers_above {
            -self.vertical_separation
        } else {
            self.vertical_separation
        }
    }

    /// Δ₁: the offset of follower 1 (right-hand slot of row 1) from the leader, NED.
    pub fn right_step(&self) -> Vector3<f64> {
        Vector3::new(-self.along_track(), -0.5 * self.spacing, self.vertical())
    }

    /// Δ₂: the offset of follower 2 (left-hand slot of row 1) from the leader, NED.
    pub fn left_step(&self) -> Vector3<f64> {
        Vector3::new(-self.along_track(), 0.5 * self.spacing, self.vertical())
    }

    /// Offset of a slot from the leader, world-aligned: (row − col)·Δ₁ + col·Δ₂.
    pub fn slot_offset(&self, slot: SlotIndex) -> Vector3<f64> {
        self.steps().slot_offset(slot)
    }

    /// Δ₁ and Δ₂ worked out once, for the offsets of many slots (each takes square roots).
    pub(super) fn steps(&self) -> LatticeSteps {
        LatticeSteps {
            right: self.right_step(),
            left: self.left_step(),
        }
    }
}

/// The lattice's two steps from a slot to the slots behind it, Δ₁ (right) and Δ₂ (left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LatticeSteps {
    /// Δ₁, [`FormationGeometry::right_step`].
    pub(super) right: Vector3<f64>,
    /// Δ₂, [`FormationGeometry::left_step`].
    pub(super) left: Vector3<f64>,
}

impl LatticeSteps {
    /// [`FormationGeometry::slot_offset`]: (row − col)·Δ₁ + col·Δ₂.
    pub(super) fn slot_offset(&self, slot: SlotIndex) -> Vector3<f64> {
        (slot.row - slot.col) as f64 * self.right + slot.col as f64 * self.left
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chapter_triangle_is_equilateral_in_3d() {
        let g = FormationGeometry::default();
        assert!((g.along_track() - 2.397_915_761_656).abs() < 1e-6);
        let (u, w) = (g.right_step(), g.left_step());
        for dist in [u.norm(), w.norm(), (u - w).norm()] {
            assert!((dist - 3.0).abs() < 1e-12);
        }
        assert_eq!(u.z, -1.0);
    }

    #[test]
    fn slot_numbering_round_trips_and_fills_rows_in_order() {
        for i in 0..5000 {
            let s = SlotIndex::of_vehicle(i);
            assert!(s.col <= s.row);
            assert_eq!(s.vehicle(), i);
        }
        assert_eq!(SlotIndex::of_vehicle(2), SlotIndex { row: 1, col: 1 });
        assert_eq!(SlotIndex::of_vehicle(6), SlotIndex { row: 3, col: 0 });
    }

    #[test]
    fn every_nearest_neighbour_of_a_large_lattice_is_at_d() {
        let g = FormationGeometry {
            spacing: 4.0,
            vertical_separation: 1.5,
            followers_above: true,
        };
        let slots: Vec<_> = (0..55)
            .map(|i| g.slot_offset(SlotIndex::of_vehicle(i)))
            .collect();
        for (i, a) in slots.iter().enumerate() {
            let nearest = slots
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, b)| (a - b).norm())
                .fold(f64::INFINITY, f64::min);
            assert!((nearest - 4.0).abs() < 1e-12, "slot {i}: nearest {nearest}");
        }
    }

    #[test]
    fn impossible_triangles_are_rejected() {
        let g = FormationGeometry {
            spacing: 1.0,
            vertical_separation: 0.9,
            followers_above: true,
        };
        assert!(g.validate().is_err());
        assert!(FormationGeometry::default().validate().is_ok());
    }
}
