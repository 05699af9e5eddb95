//! The formation leader's FORM_* parameters (docs/formation-leader.md): the formation's
//! shape, its leader, its minimum separation and whether it is engaged, read and set by any
//! ground station with PX4's parameter protocol and PX4's bytewise INT32 encoding. Pure:
//! the leader's shell turns an accepted set into a formation event or an engage.

use autopilot::formation::{Avoidance, FormationGeometry};
use autopilot::vehicle::{ParamEntry, ParamKind};

/// Shortest spacing FORM_D accepts, m (a little over two rotor spans of the X-4).
pub const MIN_SPACING: f64 = 1.0;
/// Longest spacing FORM_D accepts, m.
pub const MAX_SPACING: f64 = 50.0;
/// Largest FORM_MIN_SEP, m.
pub const MAX_MIN_SEPARATION: f64 = 20.0;

/// Which parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormParam {
    /// FORM_D: spacing d between neighbours, m.
    Spacing,
    /// FORM_H: vertical separation h between rows, m.
    Vertical,
    /// FORM_PATTERN: 0 the chapter's triangle with followers above the leader, 1 the same
    /// triangle with followers below.
    Pattern,
    /// FORM_LEADER: system id of the leader vehicle.
    Leader,
    /// FORM_MIN_SEP: the repulsion layer's shell, m (0: off).
    MinSeparation,
    /// FORM_ENABLE: 1 engaged, 0 not.
    Enable,
}

/// The table, in index order: name, kind, parameter.
const TABLE: [(&str, ParamKind, FormParam); 6] = [
    ("FORM_D", ParamKind::Real32, FormParam::Spacing),
    ("FORM_H", ParamKind::Real32, FormParam::Vertical),
    ("FORM_PATTERN", ParamKind::Int32, FormParam::Pattern),
    ("FORM_LEADER", ParamKind::Int32, FormParam::Leader),
    ("FORM_MIN_SEP", ParamKind::Real32, FormParam::MinSeparation),
    ("FORM_ENABLE", ParamKind::Int32, FormParam::Enable),
];

/// How many FORM_* parameters there are.
pub const FORM_PARAM_COUNT: usize = TABLE.len();

/// The values of the FORM_* parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FormParams {
    /// The slot lattice (FORM_D, FORM_H, FORM_PATTERN).
    pub geometry: FormationGeometry,
    /// System id of the leader vehicle (FORM_LEADER).
    pub leader: u8,
    /// Repulsion shell, m; 0 is off (FORM_MIN_SEP).
    pub min_separation: f64,
    /// Engaged (FORM_ENABLE).
    pub enabled: bool,
}

/// Why a PARAM_SET was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormParamError {
    /// No FORM_* parameter of that name or index.
    #[error("no parameter {0}")]
    DoesNotExist(String),
    /// The value is outside what the formation can fly; says why, naming the parameter.
    #[error("{0}")]
    OutOfRange(String),
}

impl FormParams {
    /// The repulsion settings FORM_MIN_SEP stands for.
    pub fn avoidance(&self) -> Avoidance {
        Avoidance {
            enabled: self.min_separation > 0.0,
            min_separation: if self.min_separation > 0.0 {
                self.min_separation
            } else {
                Avoidance::default().min_separation
            },
            ..Avoidance::default()
        }
    }

    /// FORM_MIN_SEP for `a` (0 when the layer is off).
    pub fn min_separation_of(a: &Avoidance) -> f64 {
        if a.enabled { a.min_separation } else { 0.0 }
    }

    /// The index of `name`, if it is a FORM_* parameter.
    pub fn index_of(name: &str) -> Option<usize> {
        TABLE.iter().position(|(n, ..)| *n == name)
    }

    /// Parameter `index` as PARAM_VALUE describes it.
    pub fn entry(&self, index: usize) -> Option<ParamEntry> {
        let &(name, kind, which) = TABLE.get(index)?;
        let value = match which {
            FormParam::Spacing => self.geometry.spacing,
            FormParam::Vertical => self.geometry.vertical_separation,
            FormParam::Pattern => f64::from(u8::from(!self.geometry.followers_above)),
            FormParam::Leader => f64::from(self.leader),
            FormParam::MinSeparation => self.min_separation,
            FormParam::Enable => f64::from(u8::from(self.enabled)),
        };
        Some(ParamEntry {
            name: name.to_owned(),
            kind,
            value,
            index: index as u16,
        })
    }

    /// Every parameter, in index order.
    pub fn entries(&self) -> Vec<ParamEntry> {
        (0..FORM_PARAM_COUNT)
            .filter_map(|i| self.entry(i))
            .collect()
    }

    /// Applies PARAM_SET `name` = `raw` (wire type `mav_type`), with `vehicles` the system ids
    /// the leader flies. On success the parameter and its new value are returned; `self` is
    /// unchanged on refusal.
    pub fn set(
        &mut self,
        name: &str,
        mav_type: u8,
        raw: f32,
        vehicles: &[u8],
    ) -> Result<(FormParam, ParamEntry), FormParamError> {
        let index =
            Self::index_of(name).ok_or_else(|| FormParamError::DoesNotExist(name.to_owned()))?;
        let Some(&(_, kind, which)) = TABLE.get(index) else {
            return Err(FormParamError::DoesNotExist(name.to_owned()));
        };
        let range = match which {
            FormParam::Spacing => (MIN_SPACING, MAX_SPACING),
            FormParam::Vertical => (0.0, MAX_SPACING),
            FormParam::Pattern | FormParam::Enable => (0.0, 1.0),
            FormParam::Leader => (1.0, 249.0),
            FormParam::MinSeparation => (0.0, MAX_MIN_SEPARATION),
        };
        let out = |why: String| FormParamError::OutOfRange(format!("{name}: {why}"));
        let v = kind
            .decode(mav_type, raw, range)
            .ok_or_else(|| out(format!("{raw} is not a number")))?;
        if !(range.0..=range.1).contains(&v) {
            return Err(out(format!("{v} is outside [{}, {}]", range.0, range.1)));
        }
        let mut next = *self;
        match which {
            FormParam::Spacing => next.geometry.spacing = v,
            FormParam::Vertical => next.geometry.vertical_separation = v,
            FormParam::Pattern => next.geometry.followers_above = v == 0.0,
            FormParam::Leader => {
                let id = v as u8;
                if !vehicles.contains(&id) {
                    return Err(out(format!(
                        "system {id} is not a vehicle of the formation ({})",
                        list(vehicles)
                    )));
                }
                next.leader = id;
            }
            FormParam::MinSeparation => next.min_separation = v,
            FormParam::Enable => next.enabled = v != 0.0,
        }
        next.geometry.validate().map_err(|e| {
            out(format!(
                "FORM_D {} m with FORM_H {} m: {e}",
                next.geometry.spacing, next.geometry.vertical_separation
            ))
        })?;
        if next.min_separation >= next.geometry.spacing {
            return Err(out(format!(
                "FORM_MIN_SEP {} m must stay below FORM_D {} m, or the repulsion fights the slots",
                next.min_separation, next.geometry.spacing
            )));
        }
        *self = next;
        let entry = self
            .entry(index)
            .ok_or_else(|| FormParamError::DoesNotExist(name.to_owned()))?;
        Ok((which, entry))
    }
}

/// "1, 2, 3" of the system ids.
pub fn list(ids: &[u8]) -> String {
    ids.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::vehicle::{MAV_PARAM_TYPE_INT32, MAV_PARAM_TYPE_REAL32};

    fn params() -> FormParams {
        FormParams {
            geometry: FormationGeometry::default(),
            leader: 1,
            min_separation: 0.0,
            enabled: false,
        }
    }

    #[test]
    fn the_table_reads_the_chapters_formation() {
        let p = params();
        let e = p.entries();
        let names: Vec<&str> = e.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "FORM_D",
                "FORM_H",
                "FORM_PATTERN",
                "FORM_LEADER",
                "FORM_MIN_SEP",
                "FORM_ENABLE"
            ]
        );
        assert_eq!((e[0].value, e[1].value, e[3].value), (3.0, 1.0, 1.0));
        assert_eq!(e[2].kind, ParamKind::Int32);
        assert!(p.entry(6).is_none());
    }

    #[test]
    fn a_spacing_in_range_is_taken_and_nonsense_is_refused_by_name() {
        let mut p = params();
        let (which, e) = p
            .set("FORM_D", MAV_PARAM_TYPE_REAL32, 4.0, &[1, 2, 3])
            .unwrap();
        assert_eq!((which, e.value), (FormParam::Spacing, 4.0));
        assert_eq!(p.geometry.spacing, 4.0);
        for bad in [0.5, 1e9, f32::NAN, f32::INFINITY] {
            let before = p;
            let err = p.set("FORM_D", MAV_PARAM_TYPE_REAL32, bad, &[1, 2, 3]);
            assert!(
                matches!(&err, Err(FormParamError::OutOfRange(s)) if s.starts_with("FORM_D")),
                "{bad}: {err:?}"
            );
            assert_eq!(p, before);
        }
        // h must stay below 0.866·d
        let err = p
            .set("FORM_H", MAV_PARAM_TYPE_REAL32, 3.5, &[1])
            .unwrap_err();
        assert!(err.to_string().contains("FORM_H"), "{err}");
        assert!(matches!(
            p.set("FORM_X", MAV_PARAM_TYPE_REAL32, 1.0, &[1]),
            Err(FormParamError::DoesNotExist(_))
        ));
    }

    #[test]
    fn the_leader_must_be_a_vehicle_and_the_shell_below_the_spacing() {
        let mut p = params();
        // bytewise INT32, as QGroundControl and MAVSDK send it
        let two = f32::from_bits(2);
        p.set("FORM_LEADER", MAV_PARAM_TYPE_INT32, two, &[1, 2, 3])
            .unwrap();
        assert_eq!(p.leader, 2);
        let err = p
            .set("FORM_LEADER", MAV_PARAM_TYPE_INT32, 7.0, &[1, 2, 3])
            .unwrap_err();
        assert!(err.to_string().contains("system 7"), "{err}");
        let err = p
            .set("FORM_MIN_SEP", MAV_PARAM_TYPE_REAL32, 3.0, &[1])
            .unwrap_err();
        assert!(err.to_string().contains("FORM_MIN_SEP"), "{err}");
        p.set("FORM_MIN_SEP", MAV_PARAM_TYPE_REAL32, 1.5, &[1])
            .unwrap();
        assert!(p.avoidance().enabled && p.avoidance().min_separation == 1.5);
        p.set("FORM_PATTERN", MAV_PARAM_TYPE_INT32, 1.0, &[1])
            .unwrap();
        assert!(!p.geometry.followers_above);
        assert!(
            p.set("FORM_ENABLE", MAV_PARAM_TYPE_INT32, 2.0, &[1])
                .is_err()
        );
    }
}
