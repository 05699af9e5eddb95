//! The vehicle's parameters with PX4's names and PX4's bytewise wire encoding.
//!
//! Three kinds live in one list, so a ground station sees one consistent table with stable
//! indices: the vehicle's own (PX4 names such as MIS_TAKEOFF_ALT), the SMDO tuning (live views
//! of [`Tuning`], see [`super::tuning_params`]), and the host's simulation parameters (SIM_*),
//! which the vehicle stores and echoes but never interprets: a change becomes an opaque
//! request to its host.

use super::tuning_params::{
    TUNING_PARAM_COUNT, set_tuning_value, tuning_param_names, tuning_range, tuning_value,
};
use crate::control::Tuning;
use serde::{Deserialize, Serialize};

/// MAV_PARAM_TYPE_INT32.
pub const MAV_PARAM_TYPE_INT32: u8 = 6;
/// MAV_PARAM_TYPE_REAL32.
pub const MAV_PARAM_TYPE_REAL32: u8 = 9;

/// How a parameter is typed on the wire (PX4 uses only these two).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParamKind {
    /// A 32-bit integer, sent bytewise in the float field.
    Int32,
    /// A 32-bit float.
    Real32,
}

impl ParamKind {
    /// The MAV_PARAM_TYPE number.
    pub fn mav_type(self) -> u8 {
        match self {
            ParamKind::Int32 => MAV_PARAM_TYPE_INT32,
            ParamKind::Real32 => MAV_PARAM_TYPE_REAL32,
        }
    }

    /// PX4's bytewise encoding of `value` into PARAM_VALUE.param_value.
    pub fn encode(self, value: f64) -> f32 {
        match self {
            ParamKind::Int32 => f32::from_bits(value as i32 as u32),
            ParamKind::Real32 => value as f32,
        }
    }

    /// The value a PARAM_SET of wire type `mav_type` carrying `raw` means for a parameter of
    /// this kind. Generous where PX4 is strict: a REAL32 set of an INT32 parameter is read as
    /// the number it shows, and so is an INT32 set whose float field holds a plain integral
    /// float (what pymavlink sends) rather than the bytewise integer.
    pub fn decode(self, mav_type: u8, raw: f32, range: (f64, f64)) -> Option<f64> {
        match (self, mav_type) {
            (ParamKind::Real32, _) => Some(f64::from(raw)).filter(|v| v.is_finite()),
            (ParamKind::Int32, MAV_PARAM_TYPE_INT32) => {
                let bytewise = f64::from(raw.to_bits() as i32);
                let plain = f64::from(raw);
                let in_range = |v: f64| v >= range.0 && v <= range.1;
                if in_range(bytewise)
                    || !(plain.is_finite() && plain.fract() == 0.0 && in_range(plain))
                {
                    Some(bytewise)
                } else {
                    Some(plain)
                }
            }
            (ParamKind::Int32, _) => {
                let v = f64::from(raw);
                (v.is_finite()).then(|| v.round())
            }
        }
    }
}

/// Who acts on a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParamOwner {
    /// The vehicle itself (modes, failsafes).
    Vehicle,
    /// The simulation host: a change is passed on as an opaque request.
    Host,
}

/// A parameter the vehicle stores: its definition and current value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamDef {
    /// PX4-style name, at most 16 characters.
    pub name: String,
    /// Wire type.
    pub kind: ParamKind,
    /// Current value.
    pub value: f64,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// Who acts on it.
    pub owner: ParamOwner,
}

impl ParamDef {
    /// A REAL32 parameter of the vehicle.
    pub fn real(name: &str, value: f64, min: f64, max: f64) -> Self {
        ParamDef {
            name: name.into(),
            kind: ParamKind::Real32,
            value,
            min,
            max,
            owner: ParamOwner::Vehicle,
        }
    }

    /// An INT32 parameter of the vehicle.
    pub fn int(name: &str, value: i32, min: i32, max: i32) -> Self {
        ParamDef {
            name: name.into(),
            kind: ParamKind::Int32,
            value: value.into(),
            min: min.into(),
            max: max.into(),
            owner: ParamOwner::Vehicle,
        }
    }

    /// The same parameter owned by the host.
    pub fn for_host(mut self) -> Self {
        self.owner = ParamOwner::Host;
        self
    }
}

/// One parameter as the wire shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamEntry {
    /// Name.
    pub name: String,
    /// Wire type.
    pub kind: ParamKind,
    /// Value (for INT32 an integral number).
    pub value: f64,
    /// Index in the list.
    pub index: u16,
}

/// Why a parameter set was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// No parameter of that name or index.
    #[error("no parameter {0}")]
    DoesNotExist(String),
    /// The value is not a number or outside the parameter's range.
    #[error("{name}: {reason}")]
    OutOfRange {
        /// Parameter name.
        name: String,
        /// What is wrong with the value.
        reason: String,
    },
}

/// Every parameter of a vehicle, in a fixed order: own, then tuning, then host.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    own: Vec<ParamDef>,
    tuning_names: Vec<String>,
    tuning: Tuning,
    host: Vec<ParamDef>,
}

impl Params {
    /// A table of the vehicle's `own` parameters, the live `tuning` and the `host`'s.
    pub fn new(own: Vec<ParamDef>, tuning: Tuning, host: Vec<ParamDef>) -> Self {
        Params {
            own,
            tuning_names: tuning_param_names(),
            tuning,
            host,
        }
    }

    /// Number of parameters (PARAM_VALUE.param_count).
    pub fn count(&self) -> usize {
        self.own.len() + TUNING_PARAM_COUNT + self.host.len()
    }

    /// The flight controller's tuning as the parameters set it.
    pub fn tuning(&self) -> &Tuning {
        &self.tuning
    }

    /// The index of the parameter named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        let own = self.own.len();
        if let Some(i) = self.own.iter().position(|p| p.name == name) {
            return Some(i);
        }
        if let Some(i) = self.tuning_names.iter().position(|n| n == name) {
            return Some(own + i);
        }
        self.host
            .iter()
            .position(|p| p.name == name)
            .map(|i| own + TUNING_PARAM_COUNT + i)
    }

    /// Parameter `index` as the wire shows it.
    pub fn get(&self, index: usize) -> Option<ParamEntry> {
        let own = self.own.len();
        let (name, kind, value) = if index < own {
            let p = &self.own[index];
            (p.name.clone(), p.kind, p.value)
        } else if index < own + TUNING_PARAM_COUNT {
            let i = index - own;
            (
                self.tuning_names[i].clone(),
                ParamKind::Real32,
                tuning_value(&self.tuning, i)?,
            )
        } else {
            let p = self.host.get(index - own - TUNING_PARAM_COUNT)?;
            (p.name.clone(), p.kind, p.value)
        };
        Some(ParamEntry {
            name,
            kind,
            value,
            index: u16::try_from(index).ok()?,
        })
    }

    /// The value of the parameter named `name` (NaN if there is none: callers use constants).
    pub fn value(&self, name: &str) -> f64 {
        self.find(name)
            .and_then(|i| self.get(i))
            .map_or(f64::NAN, |e| e.value)
    }

    /// Whether parameter `index` belongs to the host.
    pub fn owner(&self, index: usize) -> ParamOwner {
        if index >= self.own.len() + TUNING_PARAM_COUNT {
            ParamOwner::Host
        } else {
            ParamOwner::Vehicle
        }
    }

    /// Wire type and range of parameter `index` (tuning values are REAL32, positive).
    pub fn kind_and_range(&self, index: usize) -> Option<(ParamKind, (f64, f64))> {
        let own = self.own.len();
        if index < own {
            let p = &self.own[index];
            Some((p.kind, (p.min, p.max)))
        } else if index < own + TUNING_PARAM_COUNT {
            Some((ParamKind::Real32, tuning_range(index - own)?))
        } else {
            let p = self.host.get(index - own - TUNING_PARAM_COUNT)?;
            Some((p.kind, (p.min, p.max)))
        }
    }

    /// Sets parameter `index` to `value`; returns the indices whose value changed (a
    /// tuning settling time also moves its reaching gain).
    pub fn set(&mut self, index: usize, value: f64) -> Result<Vec<usize>, ParamError> {
        let own = self.own.len();
        let name = self
            .get(index)
            .ok_or_else(|| ParamError::DoesNotExist(format!("index {index}")))?
            .name;
        let bad = |reason: String| ParamError::OutOfRange {
            name: name.clone(),
            reason,
        };
        if !value.is_finite() {
            return Err(bad(format!("{value} is not a finite number")));
        }
        if (own..own + TUNING_PARAM_COUNT).contains(&index) {
            let before: Vec<f64> = (own..own + TUNING_PARAM_COUNT)
                .map(|i| self.get(i).map_or(f64::NAN, |e| e.value))
                .collect();
            set_tuning_value(&mut self.tuning, index - own, value).map_err(bad)?;
            return Ok((own..own + TUNING_PARAM_COUNT)
                .filter(|&i| {
                    let now = self.get(i).map_or(f64::NAN, |e| e.value);
                    now.to_bits() != before[i - own].to_bits() || i == index
                })
                .collect());
        }
        let p = if index < own {
            &mut self.own[index]
        } else {
            &mut self.host[index - own - TUNING_PARAM_COUNT]
        };
        let v = match p.kind {
            ParamKind::Int32 => value.round(),
            ParamKind::Real32 => f64::from(value as f32),
        };
        if v < p.min || v > p.max {
            return Err(bad(format!("{v} is outside [{}, {}]", p.min, p.max)));
        }
        p.value = v;
        Ok(vec![index])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Params {
        Params::new(
            vec![
                ParamDef::real("MIS_TAKEOFF_ALT", 2.5, 0.5, 100.0),
                ParamDef::int("MAV_SYS_ID", 1, 1, 254),
            ],
            Tuning::default(),
            vec![ParamDef::real("SIM_WIND_N", 0.0, -30.0, 30.0).for_host()],
        )
    }

    #[test]
    fn ints_go_bytewise_and_real_sets_of_ints_are_accepted() {
        let p = table();
        let i = p.find("MAV_SYS_ID").unwrap();
        let e = p.get(i).unwrap();
        assert_eq!(e.kind.encode(e.value).to_bits(), 1);
        let range = (1.0, 254.0);
        assert_eq!(
            ParamKind::Int32.decode(6, f32::from_bits(7), range),
            Some(7.0)
        );
        assert_eq!(ParamKind::Int32.decode(9, 7.0, range), Some(7.0));
        // pymavlink's INT32 set carries a plain float
        assert_eq!(ParamKind::Int32.decode(6, 7.0, range), Some(7.0));
        assert_eq!(ParamKind::Real32.decode(9, f32::NAN, range), None);
    }

    #[test]
    fn the_list_has_stable_indices_and_sets_are_checked() {
        let mut p = table();
        assert_eq!(p.count(), 2 + TUNING_PARAM_COUNT + 1);
        for i in 0..p.count() {
            let e = p.get(i).unwrap();
            assert_eq!(p.find(&e.name), Some(i));
        }
        let sim = p.find("SIM_WIND_N").unwrap();
        assert_eq!(p.owner(sim), ParamOwner::Host);
        assert_eq!(p.set(sim, 3.0), Ok(vec![sim]));
        assert!(p.set(sim, 99.0).is_err());
        assert!(p.set(sim, f64::NAN).is_err());
        let ts = p.find("SMDO_Z_TS").unwrap();
        assert_eq!(p.set(ts, 3.0).unwrap(), vec![ts, ts + 1]);
        assert!((p.value("SMDO_Z_TS") - 3.0).abs() < 1e-12);
    }
}
