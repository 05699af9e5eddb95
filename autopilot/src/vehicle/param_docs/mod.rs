//! What each parameter means, for a ground station's parameter editor (the component
//! metadata's parameter file): a short and a long description, units, a group, and the
//! meaning of each value of an enumerated parameter. PX4's parameters carry PX4's own texts,
//! the SMDO tuning and the formation parameters (FMN_*) this project's, the simulation's
//! (SIM_*) the host's.

/// The description of one parameter.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamDoc {
    /// One line.
    pub short: String,
    /// More, or empty.
    pub long: String,
    /// Units as PX4 writes them (`m`, `m/s`, `s`), or empty.
    pub units: String,
    /// The editor's group.
    pub group: String,
    /// Decimal places the editor shows.
    pub decimals: u8,
    /// For an enumerated parameter, each value with its name.
    pub values: Vec<(i32, String)>,
}

/// `short`, `long`, `units`, `group`, `decimals` and value names of one table row.
pub(super) type Row = (
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    u8,
    &'static [(i32, &'static str)],
);

mod table;
mod values;
use table::TABLE;

fn tuning(name: &str) -> Option<ParamDoc> {
    let rest = name.strip_prefix("SMDO_")?;
    let (lp, q) = rest.rsplit_once('_')?;
    let lp = match lp {
        "XY" => "horizontal translation",
        "Z" => "vertical translation",
        "TILT" => "tilt",
        "YAW" => "yaw",
        "ROT" => "rotor speed",
        _ => return None,
    };
    let (short, long, units, decimals) = match q {
        "TS" => (
            format!("SMDO {lp} loop: settling time"),
            "The 2 % settling time of the loop; setting it moves the reaching gain (_K) too.",
            "s",
            3,
        ),
        "K" => (
            format!("SMDO {lp} loop: reaching gain"),
            "The gain K of the sliding surface's reaching law ds/dt = -K s; setting it moves the settling time (_TS) too.",
            "1/s",
            3,
        ),
        "RHO" => (
            format!("SMDO {lp} loop: observer switching gain"),
            "The sliding-mode disturbance observer's switching gain.",
            "",
            3,
        ),
        "BETA" => (
            format!("SMDO {lp} loop: observer boundary-layer slope"),
            "The slope of the observer's boundary layer (its saturated sign function).",
            "1/s",
            3,
        ),
        "TAU" => (
            format!("SMDO {lp} loop: observer low-pass time constant"),
            "The time constant of the low-pass filter on the observer's estimate.",
            "s",
            4,
        ),
        _ => return None,
    };
    Some(ParamDoc {
        short,
        long: long.into(),
        units: units.into(),
        group: "SMDO Tuning".into(),
        decimals,
        values: Vec::new(),
    })
}

/// The description of the parameter named `name`, if it has one.
pub fn param_doc(name: &str) -> Option<ParamDoc> {
    if let Some(d) = tuning(name) {
        return Some(d);
    }
    let &(_, short, long, units, group, decimals, values) = TABLE.iter().find(|r| r.0 == name)?;
    Some(ParamDoc {
        short: short.into(),
        long: long.into(),
        units: units.into(),
        group: group.into(),
        decimals,
        values: values.iter().map(|&(v, n)| (v, n.to_string())).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::settings::own_params;
    use crate::vehicle::tuning_param_names;

    #[test]
    fn every_parameter_of_the_vehicle_is_described() {
        let names = own_params(1, 0.5)
            .into_iter()
            .map(|p| p.name)
            .chain(tuning_param_names());
        for n in names {
            let d = param_doc(&n).unwrap_or_else(|| panic!("{n}: no description in param_docs"));
            assert!(!d.short.is_empty() && !d.group.is_empty(), "{n}");
        }
        assert_eq!(param_doc("SMDO_Z_TS").unwrap().units, "s");
        assert_eq!(param_doc("NAV_DLL_ACT").unwrap().values.len(), 4);
        assert!(param_doc("NO_SUCH").is_none());
    }
}
