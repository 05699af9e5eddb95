//! The translation of incoming messages, without sockets.

// MISSION_ITEM, MISSION_REQUEST, PING and REQUEST_DATA_STREAM are deprecated upstream, but
// pymavlink's mavwp and many scripts still send them: accept them.
#![allow(deprecated)]

use super::*;
use crate::hal::TimeUs;
use crate::link::mav_cmd::LinkCommand;
use crate::vehicle::SensorHealth;
use crate::vehicle::{FlightMode, LandedState, MissionProgress, OffboardSetpoint};
use nalgebra::{UnitQuaternion, Vector3};

fn tel() -> Telemetry {
    Telemetry {
        time: TimeUs(0),
        system_id: 1,
        armed: false,
        mode: FlightMode::Hold,
        landed: LandedState::OnGround,
        failsafe: false,
        emergency: false,
        position: Vector3::new(10.0, 0.0, -2.0),
        velocity: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
        gyro: Vector3::zeros(),
        accel: Vector3::zeros(),
        rotor_speed: [0.0; 4],
        home: Vector3::new(10.0, 0.0, 0.0),
        local_origin: Vector3::new(10.0, 0.0, 0.0),
        target: None,
        orbit: None,
        mission: MissionProgress::default(),
        battery: None,
        throttle: 0.0,
        health: SensorHealth::ALL_OK,
    }
}

fn long(command: mav::MavCmd, p: [f32; 7]) -> MavMessage {
    MavMessage::COMMAND_LONG(mav::COMMAND_LONG_DATA {
        param1: p[0],
        param2: p[1],
        param3: p[2],
        param4: p[3],
        param5: p[4],
        param6: p[5],
        param7: p[6],
        command,
        target_system: 1,
        target_component: 1,
        confirmation: 0,
    })
}

#[test]
fn commands_map_to_vehicle_commands_or_link_answers() {
    let plane = TangentPlane::default();
    let nan = f32::NAN;
    let arm = long(
        mav::MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, nan, nan, nan, nan, nan, nan],
    );
    assert_eq!(
        translate(&arm, SenderClock::Vehicle, &tel(), &plane),
        Inbound::Vehicle(
            VehicleCommand::Arm {
                arm: true,
                force: false
            },
            ReplyKind::CommandAck(400)
        )
    );
    let mode = long(
        mav::MavCmd::MAV_CMD_DO_SET_MODE,
        [29.0, 6.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(
        translate(&mode, SenderClock::Vehicle, &tel(), &plane),
        Inbound::Vehicle(
            VehicleCommand::SetMode(FlightMode::Offboard),
            ReplyKind::CommandAck(176)
        )
    );
    let rate = long(
        mav::MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        [30.0, 1e5, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(
        translate(&rate, SenderClock::Vehicle, &tel(), &plane),
        Inbound::Link(LinkCommand::SetInterval {
            message: 30,
            interval_us: 1e5
        })
    );
    let unknown = long(mav::MavCmd::MAV_CMD_DO_SET_SERVO, [0.0; 7]);
    assert!(matches!(
        translate(&unknown, SenderClock::Vehicle, &tel(), &plane),
        Inbound::Link(LinkCommand::Ack {
            result: mav::MavResult::MAV_RESULT_UNSUPPORTED,
            ..
        })
    ));
}

#[test]
fn local_setpoints_follow_mask_and_frame_and_nan_is_named() {
    let plane = TangentPlane::default();
    let mut s = mav::SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: 0,
        x: 3.0,
        y: 0.0,
        z: -2.5,
        vx: 0.0,
        vy: 0.0,
        vz: 0.0,
        afx: 0.0,
        afy: 0.0,
        afz: 0.0,
        yaw: 0.0,
        yaw_rate: 0.0,
        type_mask: mav::PositionTargetTypemask::from_bits_truncate(0x9F8),
        target_system: 1,
        target_component: 1,
        coordinate_frame: mav::MavFrame::MAV_FRAME_LOCAL_NED,
    };
    let r = translate(
        &MavMessage::SET_POSITION_TARGET_LOCAL_NED(s.clone()),
        SenderClock::Vehicle,
        &tel(),
        &plane,
    );
    let expect = OffboardSetpoint {
        position: Some(Vector3::new(3.0, 0.0, -2.5)),
        yaw: Some(0.0),
        ..Default::default()
    };
    assert_eq!(
        r,
        Inbound::Vehicle(VehicleCommand::Setpoint(expect), ReplyKind::Silent)
    );
    s.x = f32::NAN;
    match translate(
        &MavMessage::SET_POSITION_TARGET_LOCAL_NED(s.clone()),
        SenderClock::Vehicle,
        &tel(),
        &plane,
    ) {
        Inbound::Notice(why) => assert!(why.contains("position"), "{why}"),
        other => panic!("{other:?}"),
    }
    // x is NaN but ignored by a velocity mask: accepted
    s.type_mask = mav::PositionTargetTypemask::from_bits_truncate(0x9C7);
    s.vx = 1.0;
    assert!(matches!(
        translate(
            &MavMessage::SET_POSITION_TARGET_LOCAL_NED(s),
            SenderClock::Vehicle,
            &tel(),
            &plane
        ),
        Inbound::Vehicle(VehicleCommand::Setpoint(_), _)
    ));
}

#[test]
fn legacy_mission_items_become_int_items() {
    let plane = TangentPlane::default();
    let m = MavMessage::MISSION_ITEM(mav::MISSION_ITEM_DATA {
        param1: 0.0,
        param2: 1.0,
        param3: 0.0,
        param4: f32::NAN,
        x: 47.397_742,
        y: 8.545_594,
        z: 5.0,
        seq: 2,
        command: mav::MavCmd::MAV_CMD_NAV_WAYPOINT,
        target_system: 1,
        target_component: 0,
        frame: mav::MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
        current: 0,
        autocontinue: 1,
        mission_type: mav::MavMissionType::MAV_MISSION_TYPE_MISSION,
    });
    let Inbound::MissionItem { seq, item, .. } =
        translate(&m, SenderClock::Vehicle, &tel(), &plane)
    else {
        panic!()
    };
    assert_eq!(seq, 2);
    // MISSION_ITEM carries f32 degrees: about 2e-6° (0.2 m) of resolution
    assert!((item.x - 473_977_420).abs() <= 40, "{}", item.x);
    assert_eq!(item.command, 16);
    assert!((from_int(item.x, 3) - 47.397_742).abs() < 1e-5);
}

#[test]
fn undefined_type_mask_bits_are_refused_by_name() {
    let s = mav::SET_POSITION_TARGET_LOCAL_NED_DATA {
        type_mask: mav::PositionTargetTypemask::from_bits_retain(0x09F8 | 0x4000),
        coordinate_frame: mav::MavFrame::MAV_FRAME_LOCAL_NED,
        target_system: 1,
        ..Default::default()
    };
    match translate(
        &MavMessage::SET_POSITION_TARGET_LOCAL_NED(s),
        SenderClock::Vehicle,
        &tel(),
        &TangentPlane::default(),
    ) {
        Inbound::Notice(why) => assert!(why.contains("type_mask"), "{why}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn datagrams_decode_frame_by_frame_and_bad_ones_are_skipped_or_named() {
    use crate::link::frames::{encode, raw_v2};
    let hb = MavMessage::HEARTBEAT(mav::HEARTBEAT_DATA::default());
    let ping = MavMessage::PARAM_REQUEST_LIST(mav::PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
    });
    let mut d = encode(255, 190, 0, &hb);
    let mut bad_crc = encode(255, 190, 1, &ping);
    let n = bad_crc.len();
    bad_crc[n - 1] ^= 0x55;
    d.extend(&bad_crc);
    d.extend([0xFD, 0x40, 0, 0]); // a truncated header
    d.extend(encode(1, 1, 2, &hb)); // our own echo
    d.extend(encode(255, 190, 3, &ping));
    // SET_POSITION_TARGET_LOCAL_NED with coordinate_frame 200 (no such MAV_FRAME)
    let mut p = [0u8; 53];
    p[50] = 1;
    p[52] = 200;
    let extra = <MavMessage as mavlink::Message>::extra_crc(84);
    d.extend(raw_v2(255, 190, 4, 84, extra, &p));
    let frames = decode_datagram(&d, 1);
    let kinds: Vec<_> = frames.iter().map(|f| &f.decoded).collect();
    assert_eq!(kinds.len(), 3, "{kinds:?}");
    assert!(matches!(kinds[0], Decoded::Message(m) if matches!(**m, MavMessage::HEARTBEAT(_))));
    assert!(matches!(kinds[1], Decoded::Message(m) if **m == ping));
    match kinds[2] {
        Decoded::Malformed(why) => assert!(why.contains("MavFrame") && why.contains("84"), "{why}"),
        other => panic!("{other:?}"),
    }
    // a COMMAND_LONG of a command id the dialect does not know is named for the ACK
    let mut c = [0u8; 33];
    c[28..30].copy_from_slice(&31_999u16.to_le_bytes());
    c[30] = 1;
    let extra = <MavMessage as mavlink::Message>::extra_crc(76);
    let f = decode_datagram(&raw_v2(255, 190, 0, 76, extra, &c), 1);
    assert_eq!(f[0].decoded, Decoded::UnknownCommand(31_999));
    // addressed to another vehicle or component: dropped
    let other = MavMessage::PARAM_REQUEST_LIST(mav::PARAM_REQUEST_LIST_DATA {
        target_system: 2,
        target_component: 1,
    });
    assert!(!addressed_to(&other, 1) && addressed_to(&ping, 1));
}

#[test]
fn positional_command_ints_in_a_non_global_frame_are_denied_naming_the_frame() {
    use crate::link::mav_cmd::{Cmd, translate_command};
    let plane = TangentPlane::default();
    for (frame, ok) in [
        (6, true),
        (3, true),
        (0, true),
        (1, false),
        (2, false),
        (8, false),
    ] {
        let c = Cmd {
            command: 192,
            p: [f32::NAN; 4],
            x: 47.39,
            y: 8.54,
            z: 5.0,
            frame: Some(frame),
        };
        match translate_command(&c, &tel(), &plane) {
            Inbound::Vehicle(VehicleCommand::Reposition { .. }, _) => assert!(ok, "{frame}"),
            Inbound::Link(LinkCommand::Ack { result, why, .. }) => {
                assert!(!ok, "{frame}");
                assert_eq!(result, mav::MavResult::MAV_RESULT_DENIED);
                assert!(why.is_some_and(|w| w.contains(&format!("frame {frame}"))));
            }
            other => panic!("{frame}: {other:?}"),
        }
    }
}

#[test]
fn reposition_and_takeoff_altitudes_follow_the_frame_and_long_commands_are_amsl() {
    use crate::link::mav_cmd::{Cmd, translate_command};
    use crate::vehicle::Altitude;
    let plane = TangentPlane::default();
    let t = tel();
    let home_amsl = plane.origin().alt_m - t.home.z;
    let cmd = |command, frame, z| Cmd {
        command,
        p: [-1.0, 0.0, 0.0, f32::NAN],
        x: 47.39,
        y: 8.54,
        z,
        frame,
    };
    // DO_REPOSITION 20 m: above home in the relative frames, AMSL in GLOBAL and in
    // COMMAND_LONG (as PX4 reads it); speed −1 is the default and a NaN yaw keeps the heading
    for (frame, amsl) in [
        (Some(6), home_amsl + 20.0),
        (Some(3), home_amsl + 20.0),
        (Some(5), 20.0),
        (Some(0), 20.0),
        (None, 20.0),
    ] {
        match translate_command(&cmd(192, frame, 20.0), &t, &plane) {
            Inbound::Vehicle(VehicleCommand::Reposition { target, speed, yaw }, _) => {
                assert!((target.alt_m - amsl).abs() < 1e-9, "{frame:?}: {target:?}");
                assert_eq!((speed, yaw), (None, None), "{frame:?}");
            }
            other => panic!("{frame:?}: {other:?}"),
        }
    }
    // NAV_TAKEOFF param7: AMSL unless the frame is relative, NaN for MIS_TAKEOFF_ALT
    for (frame, z, want) in [
        (None, 500.0, Some(Altitude::Amsl(500.0))),
        (Some(6), 10.0, Some(Altitude::AboveHome(10.0))),
        (None, f64::NAN, None),
    ] {
        match translate_command(&cmd(22, frame, z), &t, &plane) {
            Inbound::Vehicle(VehicleCommand::Takeoff { altitude }, _) => {
                assert_eq!(altitude, want, "{frame:?} {z}")
            }
            other => panic!("{frame:?}: {other:?}"),
        }
    }
}

#[test]
fn do_orbit_carries_its_circle_and_leaves_nan_fields_unset() {
    use crate::link::mav_cmd::{Cmd, translate_command};
    use crate::vehicle::Altitude;
    let plane = TangentPlane::default();
    let t = tel();
    let orbit = |p: [f32; 4], x: f64, y: f64, z: f64, frame| Cmd {
        command: 34,
        p,
        x,
        y,
        z,
        frame,
    };
    // MAVSDK's do_orbit: COMMAND_INT, global frame, AMSL altitude
    let c = orbit([10.0, 2.0, 0.0, f32::NAN], 47.39, 8.54, 510.0, Some(0));
    match translate_command(&c, &t, &plane) {
        Inbound::Vehicle(
            VehicleCommand::Orbit {
                radius,
                speed,
                yaw_behaviour,
                center,
                altitude,
            },
            _,
        ) => {
            assert_eq!(
                (radius, speed, yaw_behaviour),
                (Some(10.0), Some(2.0), Some(0.0))
            );
            assert_eq!(center, Some((47.39, 8.54)));
            assert_eq!(altitude, Some(Altitude::Amsl(510.0)));
        }
        other => panic!("{other:?}"),
    }
    // COMMAND_LONG with NaN everywhere but the radius: the rest is kept (MAVLink's unset)
    let nan = f64::NAN;
    let c = orbit([-5.0, f32::NAN, f32::NAN, f32::NAN], nan, nan, nan, None);
    match translate_command(&c, &t, &plane) {
        Inbound::Vehicle(
            VehicleCommand::Orbit {
                radius,
                speed,
                yaw_behaviour,
                center,
                altitude,
            },
            _,
        ) => {
            assert_eq!((radius, speed, yaw_behaviour), (Some(-5.0), None, None));
            assert_eq!((center, altitude), (None, None));
        }
        other => panic!("{other:?}"),
    }
    // the altitude is AMSL in every global frame, as PX4 reads it (MAVSDK sends its AMSL
    // altitude in GLOBAL_RELATIVE_ALT); a local frame is refused
    let c = orbit([10.0, 2.0, 0.0, 0.0], 47.39, 8.54, 510.0, Some(6));
    assert!(matches!(
        translate_command(&c, &t, &plane),
        Inbound::Vehicle(
            VehicleCommand::Orbit {
                altitude: Some(Altitude::Amsl(510.0)),
                ..
            },
            _
        )
    ));
    let c = orbit([10.0, 2.0, 0.0, 0.0], 1.0, 2.0, 3.0, Some(1));
    assert!(matches!(
        translate_command(&c, &t, &plane),
        Inbound::Link(LinkCommand::Ack { why: Some(_), .. })
    ));
}

#[test]
fn only_a_sender_on_the_vehicles_clock_stamps_its_setpoints() {
    let plane = TangentPlane::default();
    let s = mav::SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms: 12_340,
        z: -2.5,
        type_mask: mav::PositionTargetTypemask::from_bits_truncate(0x9F8),
        target_system: 1,
        target_component: 1,
        coordinate_frame: mav::MavFrame::MAV_FRAME_LOCAL_NED,
        ..Default::default()
    };
    let stamp_of = |clock| match translate(
        &MavMessage::SET_POSITION_TARGET_LOCAL_NED(s.clone()),
        clock,
        &tel(),
        &plane,
    ) {
        Inbound::Vehicle(VehicleCommand::Setpoint(sp), _) => sp.sampled_at,
        other => panic!("not a setpoint: {other:?}"),
    };
    // the formation leader's stamp is the instant the sample is for
    assert_eq!(
        stamp_of(SenderClock::Vehicle),
        Some(TimeUs::from_millis(12_340))
    );
    // anyone else's time_boot_ms is its own uptime: the setpoint counts from its arrival
    assert_eq!(stamp_of(SenderClock::Own), None);
}

fn manual(target: u8, x: i16, z: i16) -> MavMessage {
    MavMessage::MANUAL_CONTROL(mav::MANUAL_CONTROL_DATA {
        target,
        x,
        z,
        ..Default::default()
    })
}

#[test]
fn manual_control_is_sticks_for_this_vehicle_and_out_of_range_axes_are_named() {
    let plane = TangentPlane::default();
    let t = tel();
    let Inbound::Vehicle(VehicleCommand::ManualControl(s), ReplyKind::Silent) =
        translate(&manual(1, 500, 500), SenderClock::Own, &t, &plane)
    else {
        panic!("MANUAL_CONTROL not taken");
    };
    assert_eq!((s.pitch, s.throttle), (0.5, 0.0));
    assert!(matches!(
        translate(&manual(0, 0, 0), SenderClock::Own, &t, &plane),
        Inbound::Vehicle(VehicleCommand::ManualControl(_), _)
    ));
    assert_eq!(
        translate(&manual(2, 0, 500), SenderClock::Own, &t, &plane),
        Inbound::Ignore
    );
    assert_eq!(
        translate(&manual(1, 2000, 500), SenderClock::Own, &t, &plane),
        Inbound::Notice("MANUAL_CONTROL rejected: x 2000 outside -1000..1000".into())
    );
}

#[test]
fn each_mission_type_lists_and_clears_its_own_store() {
    use mav::MavMissionType as T;
    let plane = TangentPlane::default();
    let go = |m: MavMessage| translate(&m, SenderClock::Vehicle, &tel(), &plane);
    let list = |mission_type| {
        go(MavMessage::MISSION_REQUEST_LIST(
            mav::MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 1,
                mission_type,
            },
        ))
    };
    let clear = |mission_type| {
        go(MavMessage::MISSION_CLEAR_ALL(mav::MISSION_CLEAR_ALL_DATA {
            target_system: 1,
            target_component: 1,
            mission_type,
        }))
    };
    use VehicleCommand as C;
    for (t, n, read, wipe) in [
        (
            T::MAV_MISSION_TYPE_MISSION,
            0,
            C::ReadMission,
            C::ClearMission,
        ),
        (T::MAV_MISSION_TYPE_FENCE, 1, C::ReadFence, C::ClearFence),
        (T::MAV_MISSION_TYPE_RALLY, 2, C::ReadRally, C::ClearRally),
    ] {
        assert_eq!(list(t), Inbound::Vehicle(read, ReplyKind::MissionList(n)));
        assert_eq!(clear(t), Inbound::Vehicle(wipe, ReplyKind::MissionAck(n)));
    }
    // ALL: nothing to list; a clear of all three, acknowledged once by the link
    assert_eq!(
        list(T::MAV_MISSION_TYPE_ALL),
        Inbound::Link(LinkCommand::EmptyList { mission_type: 255 })
    );
    assert_eq!(
        clear(T::MAV_MISSION_TYPE_ALL),
        Inbound::Link(LinkCommand::MissionAck { mission_type: 255 })
    );
}

#[test]
fn follow_target_carries_the_fix_and_its_velocity_only_when_every_component_is_a_number() {
    let plane = TangentPlane::default();
    let msg = |vel: [f32; 3]| {
        MavMessage::FOLLOW_TARGET(mav::FOLLOW_TARGET_DATA {
            timestamp: 1234,
            custom_state: 0,
            lat: 473_977_420,
            lon: 85_455_940,
            alt: 488.5,
            vel,
            acc: [f32::NAN; 3],
            attitude_q: [1.0, f32::NAN, f32::NAN, f32::NAN],
            rates: [f32::NAN; 3],
            position_cov: [f32::NAN; 3],
            // MAVSDK sets only the position bit, and sends its velocity all the same
            est_capabilities: 1,
        })
    };
    let Inbound::Vehicle(VehicleCommand::FollowTargetFix(f), ReplyKind::Silent) =
        translate(&msg([1.0, 0.5, 0.0]), SenderClock::Own, &tel(), &plane)
    else {
        panic!("not a fix");
    };
    assert!((f.at.lat_deg - 47.397742).abs() < 1e-9);
    assert!((f.at.lon_deg - 8.545594).abs() < 1e-9);
    assert_eq!(f.at.alt_m, 488.5);
    assert_eq!(f.velocity, Some(Vector3::new(1.0, 0.5, 0.0)));
    let Inbound::Vehicle(VehicleCommand::FollowTargetFix(f), _) =
        translate(&msg([1.0, f32::NAN, 0.0]), SenderClock::Own, &tel(), &plane)
    else {
        panic!("not a fix");
    };
    assert_eq!(f.velocity, None);
}
