//! Driving a [`SitlWorld`](sitl_plant::harness::sitl::SitlWorld) through its host bus without
//! sockets: commands in as the link would queue them, telemetry out as the link reads it.

#![allow(dead_code)]

use autopilot::link::host::{ReplyTo, Request, VehicleLink};
use autopilot::link::inbound::ReplyKind;
use autopilot::link::rates::LinkKind;
use autopilot::vehicle::{Telemetry, VehicleCommand};

/// Queues `command` for vehicle `vehicle`, answered silently.
pub fn send(link: &VehicleLink, vehicle: usize, command: VehicleCommand) {
    let reply = ReplyTo {
        link: LinkKind::Gcs,
        peer: "127.0.0.1:9".parse().unwrap(),
        system: 255,
        component: 0,
        kind: ReplyKind::Silent,
    };
    link.requests
        .try_send(Request {
            vehicle,
            command,
            reply,
        })
        .unwrap();
}

/// The latest telemetry of the vehicle behind `link`.
pub fn tel(link: &VehicleLink) -> Telemetry {
    *link.telemetry.borrow()
}
