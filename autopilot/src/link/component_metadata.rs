//! The component metadata a ground station fetches over MAVLink FTP after
//! COMPONENT_METADATA points it there: the general file (which other metadata there is, and
//! where) and the parameter file (every parameter's description, units, range, default), in
//! the JSON schemas QGroundControl reads, served from memory under PX4's paths.

use super::endpoint::VehicleFiles;
use super::ftp::MemFiles;
use super::ftp::crc32::crc32;
use crate::vehicle::{ParamKind, Params, param_doc};
use serde_json::{Value, json};
use std::path::PathBuf;
use std::sync::Arc;

/// Where the general metadata file lies (PX4 serves the same name, xz-compressed).
pub const GENERAL_PATH: &str = "/etc/extras/component_general.json";
/// Where the parameter metadata file lies.
pub const PARAMETERS_PATH: &str = "/etc/extras/parameters.json";
/// COMP_METADATA_TYPE_PARAMETER.
const TYPE_PARAMETER: u32 = 1;

/// The `mftp://` URI of a file served at `path` (PX4's form: no slash after the scheme).
pub fn mftp_uri(path: &str) -> String {
    format!("mftp://{}", path.trim_start_matches('/'))
}

/// The parameter metadata of the table `params` (defaults: its values now).
pub fn parameters_json(params: &Params) -> Value {
    let list: Vec<Value> = (0..params.count())
        .filter_map(|i| {
            let e = params.get(i)?;
            let (kind, (min, max)) = params.kind_and_range(i)?;
            let doc = param_doc(&e.name);
            let num = |v: f64| match kind {
                ParamKind::Int32 => json!(v as i64),
                ParamKind::Real32 => json!(v as f32),
            };
            let mut p = json!({
                "name": e.name,
                "type": match kind { ParamKind::Int32 => "Int32", ParamKind::Real32 => "Float" },
                "default": num(e.value),
                "min": num(min),
                "max": num(max),
            });
            if let (Some(d), Some(obj)) = (doc, p.as_object_mut()) {
                obj.insert("shortDesc".into(), json!(d.short));
                if !d.long.is_empty() {
                    obj.insert("longDesc".into(), json!(d.long));
                }
                if !d.units.is_empty() {
                    obj.insert("units".into(), json!(d.units));
                }
                obj.insert("group".into(), json!(d.group));
                if kind == ParamKind::Real32 {
                    obj.insert("decimalPlaces".into(), json!(d.decimals));
                }
                if !d.values.is_empty() {
                    let values: Vec<Value> = d
                        .values
                        .iter()
                        .map(|(v, n)| json!({ "value": v, "description": n }))
                        .collect();
                    obj.insert("values".into(), Value::Array(values));
                }
            }
            Some(p)
        })
        .collect();
    json!({ "version": 1, "uid": 1, "scope": "Firmware", "parameters": list })
}

/// The general metadata naming the parameter file and its CRC.
pub fn general_json(parameters_crc: u32) -> Value {
    json!({
        "version": 1,
        "vendorName": "x4-formation",
        "modelName": "X-4 SITL",
        "firmwareVersion": env!("CARGO_PKG_VERSION"),
        "hardwareVersion": "sitl",
        "metadataTypes": [
            {
                "type": TYPE_PARAMETER,
                "uri": mftp_uri(PARAMETERS_PATH),
                "fileCrc": parameters_crc,
            }
        ]
    })
}

/// What a vehicle with parameter table `params` serves over FTP, its sandbox in `sandbox`.
pub fn vehicle_files(params: &Params, sandbox: PathBuf, logs: PathBuf) -> VehicleFiles {
    let parameters = parameters_json(params).to_string().into_bytes();
    let general = general_json(crc32(&parameters)).to_string().into_bytes();
    let general_crc = crc32(&general);
    let mut files = MemFiles::new();
    files.insert(PARAMETERS_PATH, parameters);
    files.insert(GENERAL_PATH, general);
    VehicleFiles {
        sandbox,
        metadata: Arc::new(files),
        general_crc,
        logs,
    }
}

/// The sandbox of system `sysid` when no `--ftp-root` is given: a folder of this process in
/// the temporary directory (created at the first FTP request that needs it).
pub fn default_sandbox(sysid: u8) -> PathBuf {
    std::env::temp_dir()
        .join(format!("x4-sitl-ftp-{}", std::process::id()))
        .join(format!("vehicle-{sysid}"))
}

/// The log folder of system `sysid` when no `--log-dir` is given: a folder of this process
/// in the temporary directory, as the FTP sandbox's (created at the first log).
pub fn default_log_dir(sysid: u8) -> PathBuf {
    std::env::temp_dir()
        .join(format!("x4-sitl-logs-{}", std::process::id()))
        .join(format!("vehicle-{sysid}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Tuning;
    use crate::vehicle::ParamDef;

    #[test]
    fn the_parameter_file_describes_every_parameter_and_the_general_file_points_to_it() {
        let params = Params::new(
            vec![
                ParamDef::real("MIS_TAKEOFF_ALT", 2.5, 0.5, 80.0),
                ParamDef::int("NAV_DLL_ACT", 0, 0, 3),
            ],
            Tuning::default(),
            vec![ParamDef::real("SIM_WIND_N", 0.0, -20.0, 20.0).for_host()],
        );
        let j = parameters_json(&params);
        let list = j["parameters"].as_array().unwrap();
        assert_eq!(list.len(), params.count());
        let tko = &list[0];
        assert_eq!(tko["name"], "MIS_TAKEOFF_ALT");
        assert_eq!(tko["type"], "Float");
        assert_eq!(tko["units"], "m");
        assert_eq!(tko["default"].as_f64(), Some(2.5));
        assert_eq!(tko["min"].as_f64(), Some(0.5));
        assert_eq!(tko["max"].as_f64(), Some(80.0));
        assert_eq!(list[1]["type"], "Int32");
        assert_eq!(list[1]["values"][2]["description"], "Return mode");
        for p in list {
            assert!(p["shortDesc"].is_string(), "{p}");
        }
        let files = vehicle_files(&params, PathBuf::from("unused"), PathBuf::from("unused"));
        let comps: Vec<&[u8]> = vec![b"etc", b"extras", b"component_general.json"];
        let general = files.metadata.get(&comps).unwrap();
        assert_eq!(crc32(&general), files.general_crc);
        let g: Value = serde_json::from_slice(&general).unwrap();
        assert_eq!(g["metadataTypes"][0]["type"], 1);
        assert_eq!(
            g["metadataTypes"][0]["uri"],
            "mftp://etc/extras/parameters.json"
        );
        let comps: Vec<&[u8]> = vec![b"etc", b"extras", b"parameters.json"];
        let p = files.metadata.get(&comps).unwrap();
        assert_eq!(
            g["metadataTypes"][0]["fileCrc"].as_u64(),
            Some(u64::from(crc32(&p)))
        );
    }
}
