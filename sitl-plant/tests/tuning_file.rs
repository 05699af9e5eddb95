//! The tuning saved by the search stays loadable: tuning files are checked with unknown
//! fields denied, so a renamed field must not silently drop a saved value.

use autopilot::control::Tuning;

#[test]
fn the_saved_seed5_candidate_loads_and_is_not_the_default() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/tuning_search/seed5-candidate.json"
    );
    let text = std::fs::read_to_string(path).expect("the candidate file is in the repository");
    let value: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    let tuning: Tuning =
        serde_json::from_value(value["tuning"].clone()).expect("every field known");
    assert_ne!(tuning, Tuning::default());
    let mut typo = value["tuning"].clone();
    typo["translation"]["omega_xyy"] = serde_json::json!(1.0);
    assert!(
        serde_json::from_value::<Tuning>(typo).is_err(),
        "an unknown tuning field must be refused"
    );
}
