//! The autopilot's battery estimate with its default parameters against the simulated pack's
//! true charge, through a whole hover: the warnings come at their charge.

use autopilot::control::Tuning;
use autopilot::hal::TimeUs;
use autopilot::vehicle::{
    BatteryMonitor, BatterySettings, BatteryWarning, Params, Settings, own_params,
};
use sitl_plant::physics::{Battery, BatteryParams, DrainSpeedUp, VehicleParams};

/// The vehicle's default battery settings, the X-4's hover shaft power and a full pack.
fn at_hover() -> (BatterySettings, f64, Battery) {
    let settings = Settings::from_params(&Params::new(
        own_params(1, 0.44),
        Tuning::default(),
        Vec::new(),
    ));
    let shaft = VehicleParams::default().hover_shaft_power();
    (
        settings.battery,
        shaft,
        Battery::full(BatteryParams::default(), shaft),
    )
}

#[test]
fn the_default_estimate_follows_the_packs_charge_and_warns_at_its_levels() {
    let (s, shaft, mut pack) = at_hover();
    let mut monitor = BatteryMonitor::default();
    let dt = 0.01;
    let mut worst: f64 = 0.0;
    let mut first = [None; 3];
    let mut k = 0u64;
    while pack.state_of_charge() > 0.02 {
        pack.step(shaft, dt);
        k += 1;
        monitor.update(pack.reading(), TimeUs::from_millis(k * 10), &s, true);
        let est = monitor.status(&s).unwrap();
        let truth = pack.state_of_charge();
        if truth >= 0.05 {
            worst = worst.max((est.remaining - truth).abs());
        }
        let level = match est.warning {
            BatteryWarning::None => continue,
            BatteryWarning::Low => 0,
            BatteryWarning::Critical => 1,
            BatteryWarning::Emergency => 2,
        };
        first[level].get_or_insert(truth);
    }
    println!("estimate within {worst:.4} of the charge above 5 %; warnings at {first:?}");
    assert!(worst < 0.01, "{worst}");
    let [low, critical, emergency] = first.map(Option::unwrap);
    assert!((0.14..=0.15).contains(&low), "{low}");
    assert!((0.06..=0.07).contains(&critical), "{critical}");
    assert!((0.04..=0.05).contains(&emergency), "{emergency}");
}

#[test]
fn sped_up_the_estimate_still_follows_the_charge() {
    let (s, shaft, mut pack) = at_hover();
    pack.set_speed_up(Some(DrainSpeedUp {
        drain_s: 120.0,
        min_fraction: 0.0,
    }));
    let mut monitor = BatteryMonitor::default();
    let mut worst: f64 = 0.0;
    let mut k = 0u64;
    // PX4 SITL's way of testing a low-battery failsafe: the pack empties in two minutes
    while pack.state_of_charge() > 0.05 {
        pack.step(shaft, 0.001);
        k += 1;
        if k.is_multiple_of(10) {
            monitor.update(pack.reading(), TimeUs::from_millis(k), &s, true);
            let est = monitor.status(&s).unwrap();
            worst = worst.max((est.remaining - pack.state_of_charge()).abs());
        }
    }
    let seconds = k as f64 / 1000.0;
    println!("sped up: 5 % left after {seconds:.1} s, estimate within {worst:.4}");
    // 95 % of 120 s is 114 s at the full pack's current; the current rises as the voltage
    // falls (the motors draw the same power), so sooner
    assert!((100.0..110.0).contains(&seconds), "{seconds}");
    assert!(worst < 0.01, "{worst}");
}
