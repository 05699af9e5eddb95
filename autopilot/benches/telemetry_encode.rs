//! Encoding one vehicle's telemetry set: every message the API link streams by default
//! (`link::rates::default_rates`), built from a `Telemetry` snapshot by
//! `link::outbound::stream` and framed as MAVLink 2 by `link::frames::encode`, as the
//! endpoint does on each tick. `x4 sitl` pays this per vehicle at the stream rates.
//!
//! `cargo bench -p autopilot --bench telemetry_encode` (needs the default `link` feature).

use autopilot::control::Setpoint;
use autopilot::hal::TimeUs;
use autopilot::link::frames::encode;
use autopilot::link::outbound::stream;
use autopilot::link::rates::{LinkKind, default_rates};
use autopilot::vehicle::{
    BatteryStatus, BatteryWarning, FlightMode, LandedState, MissionProgress, SensorHealth,
    TangentPlane, Telemetry,
};
use divan::{Bencher, black_box};
use nalgebra::{UnitQuaternion, Vector3};

fn main() {
    divan::main();
}

fn flying() -> Telemetry {
    Telemetry {
        time: TimeUs(12_345_678),
        system_id: 7,
        armed: true,
        mode: FlightMode::Hold,
        landed: LandedState::InAir,
        failsafe: false,
        emergency: false,
        position: Vector3::new(12.3, -4.5, -6.7),
        velocity: Vector3::new(1.9, 0.4, -0.1),
        attitude: UnitQuaternion::from_euler_angles(0.05, -0.08, 1.2),
        gyro: Vector3::new(0.01, -0.02, 0.1),
        accel: Vector3::new(0.3, -0.2, -9.8),
        rotor_speed: [890.0, 900.0, 895.0, 905.0],
        home: Vector3::new(10.0, 0.0, 0.0),
        local_origin: Vector3::new(10.0, 0.0, 0.0),
        target: Some(Setpoint {
            position: Vector3::new(13.0, -4.0, -6.5),
            velocity: Vector3::new(1.9, 0.4, -0.1),
            acceleration: Vector3::new(0.2, -0.1, 0.0),
            yaw: 1.2,
        }),
        orbit: None,
        mission: MissionProgress::default(),
        battery: Some(BatteryStatus {
            voltage: 23.1,
            current: 17.2,
            consumed_mah: 2000.0,
            remaining: 0.8,
            warning: BatteryWarning::None,
            time_remaining_s: Some(1675.0),
        }),
        throttle: 0.5,
        health: SensorHealth::ALL_OK,
    }
}

/// Every default API-link message of one snapshot, built and framed (bytes returned).
#[divan::bench]
fn api_link_set(bencher: Bencher) {
    let t = flying();
    let plane = TangentPlane::default();
    let ids: Vec<u32> = default_rates(LinkKind::Api).iter().map(|r| r.0).collect();
    let mut seq = 0u8;
    bencher
        .counter(divan::counter::ItemsCount::new(ids.len()))
        .bench_local(move || {
            let mut bytes = 0;
            for &id in &ids {
                if let Some(m) = stream(id, black_box(&t), &plane, 1_700_000_000_000_000) {
                    seq = seq.wrapping_add(1);
                    bytes += encode(7, 1, seq, &m).len();
                }
            }
            bytes
        });
}

/// Only building the messages (no framing), to tell translation from serialisation.
#[divan::bench]
fn api_link_set_build_only(bencher: Bencher) {
    let t = flying();
    let plane = TangentPlane::default();
    let ids: Vec<u32> = default_rates(LinkKind::Api).iter().map(|r| r.0).collect();
    bencher.bench_local(move || {
        ids.iter()
            .filter_map(|&id| stream(id, black_box(&t), &plane, 1_700_000_000_000_000))
            .count()
    });
}
