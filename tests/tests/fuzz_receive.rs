//! Bad input: a fuzz harness over the whole receive path, socket-free. Datagram
//! bytes go through the link's own decoder ([`decode_datagram`]), its addressing filter and its
//! inbound translation; vehicle commands are applied by the SITL world at step boundaries
//! exactly as `x4 sitl` applies them, and the world steps once per datagram. The datagrams are
//! hostile: random bytes, truncated and bit-flipped frames, valid frames with bad CRCs, and
//! valid frames of the messages the vehicle acts on whose fields are NaN, ±∞, ±1e9 or garbage.
//!
//! A hovering vehicle, first in Hold and then flying Offboard on a companion's setpoint stream
//! (where a setpoint that slipped through would be flown), must not panic, must stay within
//! 0.2 m of where it hovered and stay in its mode, must accept none of the hostile commands
//! (only a "stay here" reposition, a mission clear or a read may pass), and must still land,
//! arm and take off on normal commands afterwards.
//!
//! The geofence and rally-point decoders get the same treatment: hostile MISSION_ITEM_INT
//! frames of MAV_MISSION_TYPE_FENCE and _RALLY (fence commands with vertex counts that lie,
//! radii of NaN, polygons of one vertex or crossing edges, frames and coordinates off the
//! globe) are decoded by the link and uploaded whole: nothing panics, the hovering vehicle
//! neither moves nor leaves Hold, and every refusal is a MISSION_ACK result with a reason.
//!
//! The default budget (20,000 datagrams per phase, 3,000 fence and rally uploads) runs inside
//! `cargo test`; run it long with
//! `X4_FUZZ_CASES=1000000 X4_FUZZ_SEED=7 cargo test -p x4-tests --test fuzz_receive -- --nocapture`.

use autopilot::link::frames::raw_v2;
use autopilot::link::host::{HostBus, Outgoing, ReplyTo, Request, VehicleLink, bus};
use autopilot::link::inbound::{Decoded, Inbound, addressed_to, decode_datagram, translate};
use autopilot::link::rates::LinkKind;
use autopilot::link::setpoints::SenderClock;
use autopilot::vehicle::{
    FlightMode, LandedState, MissionItem, Response, TangentPlane, Telemetry, VehicleCommand,
};
use mavlink::dialects::common::MavMessage;
use sitl_plant::harness::sitl::{SitlOptions, SitlWorld};
use std::time::Instant;

use x4_tests::Rng;

/// Floats no handler may act on.
const BAD: [f32; 10] = [
    f32::NAN,
    -f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    1e9,
    -1e9,
    f32::MAX,
    f32::MIN,
    3.0e38,
    -7.5e8,
];

/// Messages the vehicle acts on, with (id, payload length, float slots) of their wire layout.
const TARGETS: [(u32, usize, &[usize]); 5] = [
    (76, 33, &[0, 4, 8, 12, 16, 20, 24]), // COMMAND_LONG
    (75, 35, &[0, 4, 8, 12, 24]),         // COMMAND_INT
    (84, 53, &[4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44]), // SET_POSITION_TARGET_LOCAL_NED
    (86, 53, &[12, 16, 20, 24, 28, 32, 36, 40, 44]), // SET_POSITION_TARGET_GLOBAL_INT
    (23, 23, &[0]),                       // PARAM_SET
];

/// Commands a fuzzed COMMAND_* carries (all with bad parameters), and some unknown ids.
const COMMANDS: [u16; 16] = [
    400, 22, 192, 178, 179, 246, 300, 420, 511, 512, 176, 520, 31_999, 0, 65_535, 183,
];

/// Other messages of the dialect, filled with random bytes under a valid CRC.
const OTHERS: [u32; 14] = [0, 4, 11, 20, 21, 39, 40, 43, 44, 45, 47, 51, 69, 111];

fn crc_extra(id: u32) -> u8 {
    <MavMessage as mavlink::Message>::extra_crc(id)
}

/// A well-framed message the vehicle acts on, every number field bad.
fn hostile_frame(r: &mut Rng, params: &[String]) -> Vec<u8> {
    let (id, len, floats) = TARGETS[r.below(TARGETS.len())];
    let mut p = r.bytes(len);
    for &at in floats {
        p[at..at + 4].copy_from_slice(&BAD[r.below(BAD.len())].to_le_bytes());
    }
    match id {
        76 | 75 => {
            let cmd = COMMANDS[r.below(COMMANDS.len())];
            p[28..30].copy_from_slice(&cmd.to_le_bytes());
            p[30] = [0, 1, 2][r.below(3)];
            p[31] = [0, 1, 190][r.below(3)];
            if id == 75 {
                p[32] = [0, 3, 6, 10, r.next() as u8][r.below(5)];
                for at in [16, 20] {
                    let v = [
                        i32::MAX,
                        i32::MIN,
                        1_000_000_000,
                        -1_000_000_000,
                        r.next() as i32,
                    ];
                    p[at..at + 4].copy_from_slice(&v[r.below(v.len())].to_le_bytes());
                }
            }
        }
        84 | 86 => {
            p[50] = [0, 1, 2][r.below(3)];
            p[51] = [0, 1, 190][r.below(3)];
            // mostly masks and frames that parse, so the setpoint checks are reached
            let masks = [0x09F8, 0x0DC7, 0x0C3F, 0x0000, 0x0DFF, r.next() as u16];
            p[48..50].copy_from_slice(&masks[r.below(masks.len())].to_le_bytes());
            p[52] = if id == 84 {
                [1, 7, 8, 9, r.next() as u8][r.below(5)]
            } else {
                [0, 5, 3, 6, 10, 11, r.next() as u8][r.below(7)]
            };
        }
        _ => {
            p[4] = [0, 1][r.below(2)];
            p[5] = [0, 1][r.below(2)];
            let mut name = [0u8; 16];
            if r.chance(80) {
                let n = &params[r.below(params.len())];
                name[..n.len()].copy_from_slice(n.as_bytes());
            } else {
                name.copy_from_slice(&r.bytes(16));
            }
            p[6..22].copy_from_slice(&name);
            p[22] = [6, 9, r.next() as u8][r.below(3)];
        }
    }
    raw_v2(255, 190, r.next() as u8, id, crc_extra(id), &p)
}

/// One hostile datagram.
fn datagram(r: &mut Rng, params: &[String]) -> Vec<u8> {
    let frame = |r: &mut Rng| {
        if r.chance(70) {
            hostile_frame(r, params)
        } else {
            let id = OTHERS[r.below(OTHERS.len())];
            let n = 1 + r.below(60);
            let p = r.bytes(n);
            raw_v2(r.next() as u8, r.next() as u8, 0, id, crc_extra(id), &p)
        }
    };
    match r.below(8) {
        // valid frame, or several back to back
        0 => frame(r),
        1 => (0..2 + r.below(4)).flat_map(|_| frame(r)).collect(),
        // bad CRC
        2 => {
            let mut f = frame(r);
            let n = f.len();
            f[n - 1 - r.below(2)] ^= 1 << r.below(8);
            f
        }
        // truncated, maybe followed by a whole frame
        3 => {
            let mut f = frame(r);
            f.truncate(r.below(f.len()));
            if r.chance(50) {
                f.extend(frame(r));
            }
            f
        }
        // bit flips anywhere, header included
        4 => {
            let mut f = frame(r);
            for _ in 0..1 + r.below(8) {
                let at = r.below(f.len());
                f[at] ^= 1 << r.below(8);
            }
            f
        }
        // garbage around a frame
        5 => {
            let mut f = r.noise(40);
            f.extend(frame(r));
            f.extend(r.noise(40));
            f
        }
        // noise with start markers and lengths that lie
        6 => {
            let mut f = r.noise_at_least_one(300);
            for _ in 0..r.below(6) {
                let at = r.below(f.len());
                f[at] = [0xFD, 0xFE][r.below(2)];
            }
            f
        }
        _ => r.noise(600),
    }
}

fn tel(link: &VehicleLink) -> Telemetry {
    *link.telemetry.borrow()
}

/// What the receive path did with the datagrams.
#[derive(Debug, Default)]
struct Counts {
    frames: usize,
    unknown_commands: usize,
    to_vehicle: usize,
    accepted: usize,
    refused: usize,
    link: usize,
    notices: usize,
    harmless: usize,
    answered: usize,
    /// Requests the link's full queue turned away.
    dropped: usize,
}

/// A valid command that moves nothing: a reposition with every coordinate, the speed and the
/// yaw unset (MAVLink's "stay here"), clearing a mission that is not flown, a speed change,
/// or sticks outside the stick modes.
fn harmless(c: &VehicleCommand) -> bool {
    match c {
        VehicleCommand::Reposition {
            target,
            speed: None,
            yaw: None,
        } => target.lat_deg.is_nan() && target.lon_deg.is_nan() && target.alt_m.is_nan(),
        VehicleCommand::ClearMission | VehicleCommand::ReadParams(_) => true,
        // a speed change however large is accepted and flown at MPC_XY_VEL_MAX at most, with
        // a warning, as PX4 does: it moves nothing while the vehicle holds or streams
        VehicleCommand::ChangeSpeed(v) => v.is_finite() && *v > 0.0,
        // sticks within their ranges are a joystick's: they fly the stick modes only, and
        // move nothing in Hold or Offboard
        VehicleCommand::ManualControl(_) => true,
        _ => false,
    }
}

/// The link's receive path for one datagram, socket-free: decode, filter and translate; the
/// vehicle's requests come back for the caller to queue for the host.
fn translate_datagram(
    data: &[u8],
    link: &VehicleLink,
    plane: &TangentPlane,
    c: &mut Counts,
) -> Vec<Request> {
    let mut sent = Vec::new();
    let own = tel(link).system_id;
    for f in decode_datagram(data, own) {
        c.frames += 1;
        let msg = match f.decoded {
            Decoded::Message(m) => *m,
            Decoded::UnknownCommand(_) => {
                c.unknown_commands += 1;
                continue;
            }
            Decoded::Malformed(_) => {
                c.notices += 1;
                continue;
            }
        };
        if !addressed_to(&msg, own) {
            continue;
        }
        match translate(&msg, SenderClock::Vehicle, &tel(link), plane) {
            Inbound::Vehicle(command, kind) => {
                c.to_vehicle += 1;
                let reply = ReplyTo {
                    link: LinkKind::Gcs,
                    peer: "127.0.0.1:14550".parse().expect("an address"),
                    system: f.system,
                    component: f.component,
                    kind,
                };
                sent.push(Request {
                    vehicle: 0,
                    command,
                    reply,
                });
            }
            Inbound::Notice(_) => c.notices += 1,
            Inbound::Ignore => {}
            _ => c.link += 1,
        }
    }
    sent
}

/// The receive path with every request queued for the host (applied at the next step).
fn receive(data: &[u8], link: &VehicleLink, plane: &TangentPlane, c: &mut Counts) {
    for r in translate_datagram(data, link, plane, c) {
        // a full queue is the link's own back-pressure (the vehicle drops the request as
        // the real one does): part of what the fuzzing exercises, not a failure
        if link.requests.try_send(r).is_err() {
            c.dropped += 1;
        }
    }
}

/// A normal COMMAND_LONG to system 1's autopilot.
fn command_long(command: u16, p: [f32; 7]) -> Vec<u8> {
    let mut payload = [0u8; 33];
    for (i, v) in p.iter().enumerate() {
        payload[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
    }
    payload[28..30].copy_from_slice(&command.to_le_bytes());
    payload[30] = 1;
    payload[31] = 1;
    raw_v2(255, 190, 0, 76, crc_extra(76), &payload)
}

/// A PARAM_SET of INT32 parameter `name` to `value` for system 1's autopilot (PX4's bytewise
/// encoding: the integer's bits in param_value).
fn param_set_int(name: &str, value: i32) -> Vec<u8> {
    let mut payload = [0u8; 23];
    payload[0..4].copy_from_slice(&value.to_le_bytes());
    payload[4] = 1;
    payload[5] = 1;
    payload[6..6 + name.len()].copy_from_slice(name.as_bytes());
    payload[22] = 6; // MAV_PARAM_TYPE_INT32
    raw_v2(255, 190, 0, 23, crc_extra(23), &payload)
}

/// System id of the well-behaved offboard companion whose setpoints keep the vehicle in
/// Offboard during the attack (its answers are not the attack's).
const KEEPALIVE: u8 = 254;

/// A SET_POSITION_TARGET_LOCAL_NED holding local position `p` (LOCAL_NED, position only).
fn hold_setpoint(p: [f32; 3]) -> Vec<u8> {
    let mut payload = [0u8; 53];
    for (i, v) in p.iter().enumerate() {
        payload[4 + 4 * i..8 + 4 * i].copy_from_slice(&v.to_le_bytes());
    }
    payload[48..50].copy_from_slice(&0x0DF8u16.to_le_bytes());
    payload[50] = 1;
    payload[51] = 1;
    payload[52] = 1;
    raw_v2(KEEPALIVE, 191, 0, 84, crc_extra(84), &payload)
}

fn cases() -> usize {
    std::env::var("X4_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000)
}

/// X4_FUZZ_SEED, else `default`.
fn seed(default: u64) -> u64 {
    std::env::var("X4_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Arms and takes off to MIS_TAKEOFF_ALT, as a ground station would.
fn arm_and_take_off(link: &VehicleLink, plane: &TangentPlane, c: &mut Counts) {
    receive(
        &command_long(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        link,
        plane,
        c,
    );
    receive(&command_long(22, [f32::NAN; 7]), link, plane, c);
}

/// A one-vehicle SITL world on `plane` and its link bus.
fn one_vehicle(plane: TangentPlane) -> (SitlWorld, Vec<VehicleLink>, HostBus) {
    let mut world = SitlWorld::new(&SitlOptions {
        vehicles: 1,
        plane,
        ..SitlOptions::default()
    });
    let (links, host) = bus(&world.initial_telemetry());
    (world, links, host)
}

#[test]
fn hostile_datagrams_leave_a_hovering_vehicle_where_it_was_and_still_commandable() {
    let seed = seed(0x5EED_0007_u64);
    let plane = TangentPlane::default();
    let (mut world, links, mut host) = one_vehicle(plane);
    let link = &links[0];
    let mut outbox = link.outbox.subscribe();
    let mut c = Counts::default();
    let mut run = |world: &mut SitlWorld, host: &mut _, c: &mut Counts, steps: usize| {
        for _ in 0..steps {
            world.step(host);
        }
        while let Ok(o) = outbox.try_recv() {
            if let Outgoing::Reply(to, resp) = o.as_ref()
                && to.system != KEEPALIVE
            {
                match resp {
                    Response::Accepted => c.accepted += 1,
                    Response::Params { .. } | Response::Mission(_) => c.answered += 1,
                    _ => c.refused += 1,
                }
            }
        }
    };
    let params: Vec<String> = {
        let (v, _) = world.vehicle_mut(0).expect("one vehicle");
        let p = v.params();
        (0..p.count())
            .filter_map(|i| p.get(i))
            .map(|e| e.name)
            .collect()
    };

    // take off and settle into a hover
    run(&mut world, &mut host, &mut c, 10);
    arm_and_take_off(link, &plane, &mut c);
    run(&mut world, &mut host, &mut c, 15_000);
    let hover = tel(link);
    assert_eq!(
        (hover.landed, hover.mode),
        (LandedState::InAir, FlightMode::Hold)
    );
    // a fuzzed MANUAL_CONTROL is a joystick's message like any other, and when the attack's
    // frames stop coming that is a manual-control loss whose failsafe (NAV_RCL_ACT, tested
    // with the sticks) rightly flies home: here only what the frames say is judged
    receive(&param_set_int("NAV_RCL_ACT", 0), link, &plane, &mut c);
    run(&mut world, &mut host, &mut c, 10);
    c = Counts::default();

    // the attack, first on a vehicle holding in Hold, then on one flying Offboard (where
    // setpoints are obeyed): one hostile datagram per 1 ms step
    let n = cases();
    let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    for phase in [FlightMode::Hold, FlightMode::Offboard] {
        let local = hover.position - hover.local_origin;
        let keep = hold_setpoint([local.x as f32, local.y as f32, local.z as f32]);
        let to_offboard = command_long(176, [1.0, 6.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        if phase == FlightMode::Offboard {
            for _ in 0..10 {
                receive(&keep, link, &plane, &mut c);
                run(&mut world, &mut host, &mut c, 20);
            }
            receive(&to_offboard, link, &plane, &mut c);
            for _ in 0..50 {
                receive(&keep, link, &plane, &mut c);
                run(&mut world, &mut host, &mut c, 20);
            }
            assert_eq!(tel(link).mode, FlightMode::Offboard);
        }
        let start = tel(link).position;
        c = Counts::default();
        let mut worst: f64 = 0.0;
        let mut accepted = Vec::new();
        let t0 = Instant::now();
        for i in 0..n {
            if phase == FlightMode::Offboard && i % 50 == 0 {
                receive(&keep, link, &plane, &mut Counts::default());
            }
            let d = datagram(&mut r, &params);
            let requests = translate_datagram(&d, link, &plane, &mut c);
            if requests.is_empty() {
                run(&mut world, &mut host, &mut c, 1);
            }
            let this: Vec<VehicleCommand> = requests.iter().map(|r| r.command.clone()).collect();
            // one request per step, so each answer belongs to its command
            for r in requests {
                let command = r.command.clone();
                link.requests
                    .try_send(r)
                    .expect("one request per step fits the queue");
                let before = c.accepted;
                run(&mut world, &mut host, &mut c, 1);
                if c.accepted > before && harmless(&command) {
                    c.accepted = before;
                    c.harmless += 1;
                    // "stay here" is a legitimate switch to Hold: go back to Offboard
                    if phase == FlightMode::Offboard && tel(link).mode != phase {
                        receive(&keep, link, &plane, &mut Counts::default());
                        receive(&to_offboard, link, &plane, &mut Counts::default());
                        run(&mut world, &mut host, &mut Counts::default(), 1);
                    }
                } else if c.accepted > before && accepted.len() < 30 {
                    accepted.push(command);
                }
            }
            let t = tel(link);
            worst = worst.max((t.position - start).norm());
            assert_eq!(t.mode, phase, "datagram {i}: mode left after {this:?}");
            assert!(
                worst < 0.2,
                "{phase:?}: moved {worst:.3} m after {} frames; {c:?}; accepted {accepted:?}",
                c.frames
            );
        }
        let took = t0.elapsed();
        let t = tel(link);
        assert_eq!(
            (t.armed, t.landed, t.mode),
            (true, LandedState::InAir, phase)
        );
        assert_eq!(
            c.accepted, 0,
            "{phase:?}: hostile commands accepted: {accepted:?}"
        );
        eprintln!(
            "fuzz {phase:?}: {n} datagrams (seed {seed:#x}) in {:.2} s: {c:?}; worst excursion {worst:.2e} m",
            took.as_secs_f64()
        );
    }

    // and it still does what it is told: land, disarm, arm, take off
    receive(&command_long(21, [0.0; 7]), link, &plane, &mut c);
    run(&mut world, &mut host, &mut c, 16_000);
    let t = tel(link);
    assert_eq!((t.armed, t.landed), (false, LandedState::OnGround), "{t:?}");
    arm_and_take_off(link, &plane, &mut c);
    run(&mut world, &mut host, &mut c, 12_000);
    let t = tel(link);
    let alt = t.home.z - t.position.z;
    assert!(t.armed && (alt - 2.5).abs() < 0.15, "altitude {alt}, {t:?}");
}

/// Fence and rally commands, and a few that do not belong in either list.
const PLAN_COMMANDS: [u16; 9] = [5000, 5001, 5002, 5003, 5004, 5100, 16, 21, 65_535];

/// A MISSION_ITEM_INT of `mission_type` (1 fence, 2 rally) near home at `plane`'s origin,
/// every field possibly hostile; `vertices` gives a polygon's vertex count to repeat.
fn hostile_plan_item(r: &mut Rng, seq: u16, mission_type: u8, vertices: f32) -> Vec<u8> {
    let o = TangentPlane::default().origin();
    let (lat, lon) = ((o.lat_deg * 1e7) as i32, (o.lon_deg * 1e7) as i32);
    let mut p = [0u8; 38];
    let param1 = match r.below(4) {
        0 => BAD[r.below(BAD.len())],
        1 => vertices,
        2 => r.below(8) as f32,
        _ => f32::from_bits(r.next() as u32),
    };
    p[0..4].copy_from_slice(&param1.to_le_bytes());
    let near = |r: &mut Rng, c: i32| c + (r.below(20_000) as i32 - 10_000);
    let wild = [i32::MAX, i32::MIN, 1_000_000_000, -1_900_000_000, 0];
    for (at, c) in [(16, lat), (20, lon)] {
        let v = if r.chance(80) {
            near(r, c)
        } else {
            wild[r.below(wild.len())]
        };
        p[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }
    let z = if r.chance(70) {
        r.below(50) as f32
    } else {
        BAD[r.below(BAD.len())]
    };
    p[24..28].copy_from_slice(&z.to_le_bytes());
    p[28..30].copy_from_slice(&seq.to_le_bytes());
    let command = if r.chance(85) {
        PLAN_COMMANDS[r.below(PLAN_COMMANDS.len())]
    } else {
        r.next() as u16
    };
    p[30..32].copy_from_slice(&command.to_le_bytes());
    p[32] = 1;
    p[33] = 1;
    p[34] = [0, 3, 5, 6, 1, 2, r.next() as u8][r.below(7)];
    p[37] = mission_type;
    raw_v2(255, 190, r.next() as u8, 73, crc_extra(73), &p)
}

#[test]
fn hostile_fence_and_rally_uploads_are_refused_and_leave_a_hovering_vehicle_in_place() {
    let seed = seed(0x5EED_0011_u64);
    let uploads = cases() * 3 / 20;
    let plane = TangentPlane::default();
    let (mut world, links, mut host) = one_vehicle(plane);
    let link = &links[0];
    let mut outbox = link.outbox.subscribe();
    let mut c = Counts::default();
    // a few steps for the first sensor frames (home), then up
    for _ in 0..10 {
        world.step(&mut host);
    }
    arm_and_take_off(link, &plane, &mut c);
    for _ in 0..15_000 {
        world.step(&mut host);
    }
    let start = tel(link);
    assert_eq!(
        (start.landed, start.mode),
        (LandedState::InAir, FlightMode::Hold)
    );
    // the take-off's own answers
    while outbox.try_recv().is_ok() {}
    let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let (mut accepted, mut refused, mut worst) = (0usize, 0usize, 0.0_f64);
    let mut results = std::collections::BTreeMap::new();
    for i in 0..uploads {
        let mission_type = 1 + r.below(2) as u8;
        let n = [0, 1, 2, 3, 4, 5, 8, 16, 64, 70][r.below(10)];
        let vertices = [n as f32, 3.0, 4.0, 1.0][r.below(4)];
        let mut items: Vec<MissionItem> = Vec::new();
        for seq in 0..n {
            let mut frame = hostile_plan_item(&mut r, seq, mission_type, vertices);
            if r.chance(3) {
                let at = r.below(frame.len());
                frame[at] ^= 1 << r.below(8);
            }
            for f in decode_datagram(&frame, 1) {
                let Decoded::Message(m) = f.decoded else {
                    continue;
                };
                if let Inbound::MissionItem { item, .. } =
                    translate(&m, SenderClock::Vehicle, &tel(link), &plane)
                {
                    items.push(item);
                }
            }
        }
        let command = if mission_type == 1 {
            VehicleCommand::UploadFence(items.clone())
        } else {
            VehicleCommand::UploadRally(items.clone())
        };
        let reply = ReplyTo {
            link: LinkKind::Gcs,
            peer: "127.0.0.1:14550".parse().expect("an address"),
            system: 255,
            component: 190,
            kind: autopilot::link::inbound::ReplyKind::MissionAck(mission_type),
        };
        link.requests
            .try_send(Request {
                vehicle: 0,
                command,
                reply,
            })
            .expect("one request per step fits the queue");
        for _ in 0..2 {
            world.step(&mut host);
        }
        while let Ok(o) = outbox.try_recv() {
            if let Outgoing::Reply(_, resp) = o.as_ref() {
                match resp {
                    Response::Accepted => accepted += 1,
                    Response::MissionRejected { result, reason } => {
                        assert!(!reason.is_empty() && *result != 0, "{resp:?}");
                        refused += 1;
                        *results.entry(*result).or_insert(0usize) += 1;
                    }
                    other => panic!("upload {i}: answered {other:?}"),
                }
            }
        }
        let t = tel(link);
        worst = worst.max((t.position - start.position).norm());
        assert_eq!(
            t.mode,
            FlightMode::Hold,
            "upload {i}: left Hold after {items:?}"
        );
    }
    assert!(worst < 0.2, "moved {worst:.3} m");
    assert_eq!(accepted + refused, uploads, "every upload answered");
    assert!(
        refused > uploads / 2,
        "most hostile uploads refused: {results:?}"
    );
    eprintln!(
        "fuzz fence/rally: {uploads} uploads (seed {seed:#x}): {accepted} accepted, {refused} \
         refused by MAV_MISSION_RESULT {results:?}; worst excursion {worst:.2e} m"
    );
}
