//! Vehicle files: overrides, unknown keys, bad values named by field and line.

use sitl_plant::physics::{ParamsError, VehicleParams};

#[test]
fn an_empty_file_is_the_x4() {
    let p = VehicleParams::from_toml_str("", "empty.toml").unwrap();
    assert_eq!(p, VehicleParams::default());
    assert_eq!(p.mass, 4.34);
    assert_eq!(p.inertia.izz, 0.1377);
}

#[test]
fn one_field_overrides_and_the_rest_stay_default() {
    let p = VehicleParams::from_toml_str("mass = 4.0\n", "v.toml").unwrap();
    assert_eq!(p.mass, 4.0);
    assert_eq!(
        p,
        VehicleParams {
            mass: 4.0,
            ..VehicleParams::default()
        }
    );
    // a nested field, with the rest of its table default
    let p = VehicleParams::from_toml_str("[inertia]\nixz = 0.002\n", "v.toml").unwrap();
    assert_eq!(p.inertia.ixz, 0.002);
    assert_eq!(p.inertia.ixx, 0.0820);
    // and a hover speed that follows: √(4·9.81/(4·1.3234e-5)) = 861.0 rad/s for 4 kg
    let light = VehicleParams::from_toml_str("mass = 4.0", "v.toml").unwrap();
    assert!((light.hover_rotor_speed() - 861.0).abs() < 0.05);
}

#[test]
fn a_file_round_trips_through_toml() {
    let p = VehicleParams {
        torque_max: 0.25,
        drag_area: [0.04, 0.05, 0.09],
        ..VehicleParams::default()
    };
    let text = toml::to_string(&p).unwrap();
    assert_eq!(VehicleParams::from_toml_str(&text, "rt.toml").unwrap(), p);
}

#[test]
fn unknown_fields_are_rejected_by_name() {
    let e = VehicleParams::from_toml_str("mass = 4.0\nmas = 4.1\n", "typo.toml").unwrap_err();
    let msg = e.to_string();
    println!("{msg}");
    assert!(matches!(e, ParamsError::Parse { .. }));
    assert!(
        msg.contains("typo.toml") && msg.contains("mas") && msg.contains("line 2"),
        "{msg}"
    );
    let e = VehicleParams::from_toml_str("[inertia]\nizx = 0.1\n", "typo.toml").unwrap_err();
    assert!(e.to_string().contains("izx"), "{e}");
}

fn invalid(text: &str) -> (Option<&'static str>, String) {
    let e = VehicleParams::from_toml_str(text, "bad.toml").unwrap_err();
    let msg = e.to_string();
    println!("{msg}");
    (e.field(), msg)
}

#[test]
fn bad_values_are_rejected_naming_the_field_and_line() {
    let (f, msg) = invalid("# a vehicle\nmass = -1.0\n");
    assert_eq!(f, Some("mass"));
    assert!(msg.starts_with("bad.toml:2: `mass`"), "{msg}");

    assert_eq!(invalid("mass = 0.0").0, Some("mass"));
    assert_eq!(invalid("rotor_radius = 0.0").0, Some("rotor_radius"));
    assert_eq!(invalid("[inertia]\nixx = -0.1").0, Some("inertia.ixx"));
    // positive diagonal, but |ixy| > √(ixx·iyy): not positive-definite
    let (f, msg) = invalid("[inertia]\nixy = 0.09\n");
    assert_eq!(f, Some("inertia.ixy"));
    assert!(
        msg.contains("bad.toml:2") && msg.contains("positive-definite"),
        "{msg}"
    );
    assert_eq!(invalid("[inertia]\nixz = 0.2").0, Some("inertia.ixz"));

    // hover needs 0.0887 N·m
    let (f, msg) = invalid("torque_max = 0.08");
    assert_eq!(f, Some("torque_max"));
    assert!(msg.contains("hover torque 0.0887"), "{msg}");
    assert_eq!(invalid("torque_min = 0.1").0, Some("torque_min"));
    assert_eq!(
        invalid("drag_area = [0.05, -0.05, 0.1]").0,
        Some("drag_area")
    );
    assert_eq!(invalid("rotor_inertia = 0.0").0, Some("rotor_inertia"));
    assert_eq!(invalid("air_density = nan").0, Some("air_density"));
}

#[test]
fn a_wrong_type_is_a_parse_error_with_its_place() {
    let e = VehicleParams::from_toml_str("mass = \"heavy\"\n", "t.toml").unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("t.toml") && msg.contains("line 1"), "{msg}");
}

#[test]
fn files_are_read_from_disk_and_a_missing_one_says_which() {
    let dir = std::env::temp_dir().join(format!("x4-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("heavy.toml");
    std::fs::write(&path, "mass = 5.0\ntorque_max = 0.25\n").unwrap();
    let p = VehicleParams::from_toml_file(&path).unwrap();
    assert_eq!((p.mass, p.torque_max), (5.0, 0.25));
    let missing = dir.join("nope.toml");
    let e = VehicleParams::from_toml_file(&missing).unwrap_err();
    assert!(matches!(e, ParamsError::Io { .. }) && e.to_string().contains("nope.toml"));
    std::fs::remove_dir_all(&dir).unwrap();
}
