//! Floods and load: 50 vehicles at `--speed 1`, every one streaming its default
//! GCS telemetry to two ground stations (the push target, and a second station each vehicle
//! learns from its heartbeat), all taking off: the swarm holds real time (achieved factor
//! ≥ 0.99 over the flight) and both stations hear every vehicle. Figures printed with
//! `-- --nocapture`.

mod live;

use live::{Gcs, Live};
use mavlink::dialects::common as mav;
use std::time::{Duration, Instant};

const N: usize = 50;
const FLIGHT: Duration = Duration::from_secs(12);

#[test]
fn fifty_vehicles_streaming_to_two_ground_stations_hold_real_time() {
    let live = Live::start(N, 1.0);
    let first = Gcs::new(live.plan.vehicles[0].gcs_push);
    let mut second = Gcs::new("127.0.0.1:0".parse().unwrap());
    let binds: Vec<_> = live
        .plan
        .vehicles
        .iter()
        .map(|v| (v.system_id, v.gcs_bind))
        .collect();
    for &(_, to) in &binds {
        second.heartbeat(to);
    }
    std::thread::sleep(Duration::from_millis(500));
    let armed = second.command_all(mav::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 1.0, &binds);
    let takeoffs = second.command_all(mav::MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0, &binds);
    let start = Instant::now();
    while start.elapsed() < FLIGHT {
        std::thread::sleep(Duration::from_secs(1));
        for &(_, to) in &binds {
            second.heartbeat(to);
        }
    }
    let windows = live.windows.lock().unwrap().clone();
    let stats = live.stop();
    // the 1 s windows of the flight (the first covers the start-up)
    let flight: Vec<f64> = windows.iter().skip(1).copied().collect();
    let mean = flight.iter().sum::<f64>() / flight.len() as f64;
    let worst = flight.iter().copied().fold(f64::MAX, f64::min);
    let overall = stats.sim / stats.wall;
    let (a, b) = (first.heard.lock().unwrap(), second.heard.lock().unwrap());
    println!(
        "swarm of {N}: factor {overall:.4} overall, {mean:.4} mean and {worst:.4} worst of {} 1 s windows; {} of {} steps late ({:.3} %); GCS datagrams {} and {}",
        flight.len(),
        stats.late,
        stats.steps,
        100.0 * stats.late_fraction(),
        a.datagrams,
        b.datagrams
    );
    assert_eq!((armed, takeoffs), (N, N), "arming and take-offs accepted");
    // a heartbeat a second, all of the flight at least
    for (name, h) in [("push target", &a), ("second station", &b)] {
        let counts: Vec<usize> = (1..=N as u8)
            .map(|s| h.heartbeats.get(&s).map_or(0, Vec::len))
            .collect();
        let least = counts.iter().copied().min().unwrap_or(0);
        println!("{name}: at least {least} heartbeats from every vehicle");
        assert!(least >= FLIGHT.as_secs() as usize, "{name}: {counts:?}");
    }
    assert!(flight.len() >= 10, "{windows:?}");
    assert!(mean >= 0.99 && overall >= 0.99, "{windows:?}");
}
