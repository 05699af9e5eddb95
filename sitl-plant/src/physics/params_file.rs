//! Vehicle files: TOML overrides of the X-4 defaults, and the checks every parameter set passes.

use super::VehicleParams;
use std::path::{Path, PathBuf};

/// Why a parameter set was refused.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Not TOML, or TOML that does not fit the parameter struct (unknown key, wrong type);
    /// `message` is toml's, with the line and column.
    #[error("{origin}: {message}")]
    Parse {
        /// The file name, or `<string>`.
        origin: String,
        /// toml's description, naming the key and the place.
        message: String,
    },
    /// A value that is well-formed but physically impossible or unflyable.
    #[error("{origin}{}: `{field}` {reason}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        /// The file name, or `<defaults>` / `<string>`.
        origin: String,
        /// Line of the offending key in the file, when it was given there.
        line: Option<usize>,
        /// The field, dotted as in TOML (e.g. `inertia.ixx`).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

impl ParamsError {
    /// The offending field, if the error is about one value.
    pub fn field(&self) -> Option<&'static str> {
        match self {
            ParamsError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// A failed check: the field and why (before the file and line are known).
type Check = Result<(), (&'static str, String)>;

fn positive(field: &'static str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((field, format!("must be positive and finite, got {v}")))
    }
}

fn non_negative(field: &'static str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((field, format!("must be non-negative and finite, got {v}")))
    }
}

impl VehicleParams {
    fn check(&self) -> Check {
        positive("mass", self.mass)?;
        let i = &self.inertia;
        let entries = [
            ("inertia.ixx", i.ixx),
            ("inertia.iyy", i.iyy),
            ("inertia.izz", i.izz),
            ("inertia.ixy", i.ixy),
            ("inertia.ixz", i.ixz),
            ("inertia.iyz", i.iyz),
        ];
        for (field, v) in entries {
            if !v.is_finite() {
                return Err((field, format!("must be finite, got {v}")));
            }
        }
        // Sylvester's criterion on the leading minors: positive-definite, so invertible and
        // every rotation stores positive kinetic energy.
        let m2 = i.ixx * i.iyy - i.ixy * i.ixy;
        let m3 = i.matrix().determinant();
        if i.ixx <= 0.0 {
            return Err(("inertia.ixx", format!("must be positive, got {}", i.ixx)));
        }
        if m2 <= 0.0 {
            return Err((
                "inertia.ixy",
                "makes the inertia matrix not positive-definite (ixx·iyy ≤ ixy²)".into(),
            ));
        }
        if m3 <= 0.0 {
            let field = if i.izz <= 0.0 {
                "inertia.izz"
            } else if i.ixz != 0.0 || i.iyz != 0.0 {
                "inertia.ixz"
            } else {
                "inertia.izz"
            };
            return Err((
                field,
                format!("makes the inertia matrix not positive-definite (det = {m3:e})"),
            ));
        }
        positive("arm_length", self.arm_length)?;
        if !self.hub_height.is_finite() {
            return Err(("hub_height", "must be finite".into()));
        }
        positive("air_density", self.air_density)?;
        positive("rotor_radius", self.rotor_radius)?;
        positive("thrust_coefficient", self.thrust_coefficient)?;
        non_negative("rotor_drag_coefficient", self.rotor_drag_coefficient)?;
        positive("rotor_inertia", self.rotor_inertia)?;
        non_negative("viscous_friction", self.viscous_friction)?;
        if self.rotor_drag_coefficient == 0.0 && self.viscous_friction == 0.0 {
            return Err((
                "rotor_drag_coefficient",
                "and viscous_friction are both zero: rotor speed would have no steady state".into(),
            ));
        }
        positive("gravity", self.gravity)?;
        for v in self.drag_area {
            non_negative("drag_area", v)?;
        }
        for v in self.drag_torque_coefficient {
            non_negative("drag_torque_coefficient", v)?;
        }
        if !self.torque_min.is_finite() {
            return Err(("torque_min", "must be finite".into()));
        }
        let hover = self.hover_torque();
        if !(self.torque_max.is_finite() && self.torque_max > hover) {
            return Err((
                "torque_max",
                format!(
                    "= {} N·m is not above the hover torque {hover:.4} N·m: the vehicle cannot fly",
                    self.torque_max
                ),
            ));
        }
        if self.torque_min >= hover {
            return Err((
                "torque_min",
                format!(
                    "= {} N·m is not below the hover torque {hover:.4} N·m: the vehicle cannot descend",
                    self.torque_min
                ),
            ));
        }
        Ok(())
    }

    /// Checks that these parameters describe a vehicle that exists and can fly: positive
    /// mass, a positive-definite inertia, rotors of some size, a torque limit above hover
    /// torque, and so on. The error names the field.
    pub fn validate(&self) -> Result<(), ParamsError> {
        self.check()
            .map_err(|(field, reason)| ParamsError::Invalid {
                origin: "<parameters>".into(),
                line: None,
                field,
                reason,
            })
    }

    /// Parses a vehicle file's text: every key overrides the X-4 default of the same name,
    /// unknown keys are refused, then the result is validated. `origin` names the text in
    /// errors (a file name).
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ParamsError> {
        let params: VehicleParams = toml::from_str(text).map_err(|e| ParamsError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        params
            .check()
            .map_err(|(field, reason)| ParamsError::Invalid {
                origin: origin.to_string(),
                line: key_line(text, field),
                field,
                reason,
            })?;
        Ok(params)
    }

    /// Reads and parses the vehicle file at `path` (see [`VehicleParams::from_toml_str`]).
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, ParamsError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ParamsError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
}

/// The 1-based line where the dotted key `field` is given in `text`, if it is.
fn key_line(text: &str, field: &str) -> Option<usize> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut parts = field.split('.');
    let first = parts.next()?;
    let mut value = doc.get_ref().get(first)?;
    for part in parts {
        match value.get_ref() {
            toml::de::DeValue::Table(t) => value = t.get(part)?,
            _ => break,
        }
    }
    let offset = value.span().start;
    Some(text[..offset].matches('\n').count() + 1)
}
