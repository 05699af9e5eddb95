//! What a link sends back: COMMAND_ACKs, parameter values and errors, mission acks and
//! lists, requested messages, ping and timesync replies, and the vehicle's broadcast events.

#![allow(deprecated)] // PING, DATA_STREAM: deprecated upstream, still used by clients

use super::endpoint::Endpoint;
use super::frames::{ack_result, command_ack};
use super::host::ReplyTo;
use super::inbound::ReplyKind;
use super::mav_cmd::LinkCommand;
use super::outbound::{autopilot_version, home_position, param_value, status_text, stream};
use super::rates::ids;
use crate::vehicle::{Response, Severity, VehicleEvent};
use mav::MavMessage;
use mavlink::dialects::common as mav;
use std::net::SocketAddr;

impl Endpoint {
    async fn ack(&mut self, to: &ReplyTo, command: u16, result: u8) {
        let own = self.tel().system_id;
        let f = command_ack(
            own,
            self.next_seq(),
            command,
            result,
            (to.system, to.component),
        );
        self.raw_to(&f, to.peer).await;
    }

    /// STATUSTEXT `text` to one peer.
    pub(super) async fn text_to(&mut self, severity: Severity, text: &str, to: SocketAddr) {
        self.text_id = self.text_id.wrapping_add(1).max(1);
        for m in status_text(severity, text, self.text_id) {
            self.send_to(&m, to).await;
        }
    }

    /// The vehicle's answer to a request from this link.
    pub(super) async fn answer(&mut self, to: &ReplyTo, resp: &Response) {
        match to.kind {
            ReplyKind::CommandAck(cmd) => self.ack(to, cmd, ack_result(resp)).await,
            ReplyKind::ParamRead | ReplyKind::ParamSet => match resp {
                Response::Params { entries, count } => {
                    for e in entries {
                        self.send_to(&param_value(e, *count), to.peer).await;
                    }
                }
                Response::ParamError { name, missing, .. } => {
                    let error = if *missing {
                        mav::MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST
                    } else {
                        mav::MavParamError::MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
                    };
                    let m = MavMessage::PARAM_ERROR(mav::PARAM_ERROR_DATA {
                        param_index: -1,
                        target_system: to.system,
                        target_component: to.component,
                        param_id: name.as_str().into(),
                        error,
                    });
                    self.send_to(&m, to.peer).await;
                }
                _ => {}
            },
            ReplyKind::MissionAck(kind) => {
                let result = match resp {
                    Response::Accepted => 0,
                    Response::MissionRejected { result, .. } => *result,
                    _ => 1,
                };
                self.mission_ack(to, kind, result).await;
            }
            ReplyKind::MissionList(kind) => {
                if let Response::Mission(items) = resp {
                    let count = items.len() as u16;
                    self.transfers.snapshot(to.peer, kind, items.clone());
                    let m = MavMessage::MISSION_COUNT(mav::MISSION_COUNT_DATA {
                        count,
                        target_system: to.system,
                        target_component: to.component,
                        mission_type: super::transfer::mission_type(kind),
                        opaque_id: 0,
                    });
                    self.send_to(&m, to.peer).await;
                }
            }
            ReplyKind::MissionCurrent(seq) => {
                if *resp == Response::Accepted {
                    let mut t = self.tel();
                    t.mission.current = seq;
                    if let Some(m) = stream(ids::MISSION_CURRENT, &t, &self.cfg.plane, 0) {
                        self.broadcast(&m).await;
                    }
                }
            }
            ReplyKind::Silent => {}
        }
    }

    /// A vehicle event: to every peer of this link.
    pub(super) async fn event(&mut self, e: &VehicleEvent) {
        let t = self.tel();
        match e {
            VehicleEvent::StateChanged => {
                self.broadcast(&super::outbound::heartbeat(&t)).await;
                let mode = super::standard_modes::current_mode(t.mode);
                self.broadcast(&mode).await;
                if let Some(m) = stream(ids::EXTENDED_SYS_STATE, &t, &self.cfg.plane, 0) {
                    self.broadcast(&m).await;
                }
            }
            VehicleEvent::StatusText(sev, text) => {
                self.text_id = self.text_id.wrapping_add(1).max(1);
                for m in status_text(*sev, text, self.text_id) {
                    self.broadcast(&m).await;
                }
            }
            VehicleEvent::ParamChanged(entry, count) => {
                self.broadcast(&param_value(entry, *count)).await
            }
            VehicleEvent::MissionItemReached(seq) => {
                self.broadcast(&MavMessage::MISSION_ITEM_REACHED(
                    mav::MISSION_ITEM_REACHED_DATA { seq: *seq },
                ))
                .await;
            }
            VehicleEvent::HomeChanged => self.broadcast(&home_position(&t, &self.cfg.plane)).await,
            VehicleEvent::Host(_) => {}
        }
    }

    /// A request the link answers itself.
    pub(super) async fn link_command(&mut self, c: LinkCommand, to: ReplyTo) {
        match c {
            LinkCommand::SetInterval {
                message,
                interval_us,
            } => {
                let now = self.now_us();
                let ok = self
                    .streams
                    .with(|s| s.set_interval(message, interval_us, now))
                    .is_ok();
                self.ack(&to, 511, if ok { 0 } else { 3 }).await;
                if !ok {
                    let why = format!("Message {message} is not streamed by this vehicle");
                    self.text_to(Severity::Warning, &why, to.peer).await;
                }
            }
            LinkCommand::RequestMessage { command, message } => {
                let t = self.tel();
                let msg = match message {
                    ids::AUTOPILOT_VERSION => Some(autopilot_version(self.cfg.index)),
                    300 => Some(super::handshake::protocol_version()),
                    397 => Some(super::handshake::component_metadata(
                        &t,
                        self.cfg.files.general_crc,
                    ))
                    .filter(|_| self.cfg.files.general_crc != 0),
                    436 => Some(super::standard_modes::current_mode(t.mode)),
                    437 => Some(super::handshake::available_modes_monitor()),
                    _ => stream(message, &t, &self.cfg.plane, unix_now()),
                };
                match msg {
                    Some(m) => {
                        self.ack(&to, command, 0).await;
                        self.send_to(&m, to.peer).await;
                    }
                    None => {
                        self.ack(&to, command, 3).await;
                        let why =
                            format!("Message {message} cannot be requested from this vehicle");
                        self.text_to(Severity::Warning, &why, to.peer).await;
                    }
                }
            }
            LinkCommand::AvailableModes { index } => {
                let modes: Vec<MavMessage> = match index {
                    0 => (1..=super::standard_modes::MODE_COUNT)
                        .filter_map(super::standard_modes::available_mode)
                        .collect(),
                    i => super::standard_modes::available_mode(i)
                        .into_iter()
                        .collect(),
                };
                if modes.is_empty() {
                    self.ack(&to, 512, 2).await;
                    let why = format!("Request message denied: no mode {index}");
                    self.text_to(Severity::Warning, &why, to.peer).await;
                } else {
                    self.ack(&to, 512, 0).await;
                    for m in modes {
                        self.send_to(&m, to.peer).await;
                    }
                }
            }
            LinkCommand::Ack {
                command,
                result,
                why,
            } => {
                self.ack(&to, command, result as u8).await;
                if let Some(w) = why {
                    self.text_to(Severity::Error, &w, to.peer).await;
                }
            }
            LinkCommand::Ping { time_usec, seq } => {
                let m = MavMessage::PING(mav::PING_DATA {
                    time_usec,
                    seq,
                    target_system: to.system,
                    target_component: to.component,
                });
                self.send_to(&m, to.peer).await;
            }
            LinkCommand::Timesync { ts1 } => {
                // as PX4 answers: its boot clock (the clock of every `time_boot_ms` it
                // sends) in nanoseconds, so the asker maps its own clock onto the vehicle's;
                // never 0, which would read as a request (before the first step)
                let boot_us = i64::try_from(self.tel().time.0).unwrap_or(i64::MAX);
                let m = MavMessage::TIMESYNC(mav::TIMESYNC_DATA {
                    tc1: boot_us.saturating_mul(1000).max(1),
                    ts1,
                    target_system: to.system,
                    target_component: to.component,
                });
                self.send_to(&m, to.peer).await;
            }
            LinkCommand::DataStream {
                stream: id,
                hz,
                start,
            } => {
                let now = self.now_us();
                self.streams
                    .with(|s| s.request_data_stream(id, hz, start, now));
                let m = MavMessage::DATA_STREAM(mav::DATA_STREAM_DATA {
                    message_rate: if start { hz } else { 0 },
                    stream_id: data_stream_id(id),
                    on_off: u8::from(start && hz > 0),
                });
                self.send_to(&m, to.peer).await;
            }
            LinkCommand::MissionAck { mission_type } => {
                // MAV_MISSION_TYPE_ALL: PX4 clears all three lists, one ack for the lot
                use crate::vehicle::VehicleCommand as C;
                let silent = ReplyTo {
                    kind: ReplyKind::Silent,
                    ..to
                };
                self.request(C::ClearMission, silent).await;
                self.request(C::ClearFence, silent).await;
                let last = ReplyTo {
                    kind: ReplyKind::MissionAck(mission_type),
                    ..to
                };
                self.request(C::ClearRally, last).await;
            }
            LinkCommand::EmptyList { mission_type } => {
                let m = MavMessage::MISSION_COUNT(mav::MISSION_COUNT_DATA {
                    count: 0,
                    target_system: to.system,
                    target_component: to.component,
                    mission_type: super::transfer::mission_type(mission_type),
                    opaque_id: 0,
                });
                self.send_to(&m, to.peer).await;
            }
        }
    }
}

fn unix_now() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64)
}

fn data_stream_id(id: u8) -> mav::MavDataStream {
    use mav::MavDataStream as D;
    match id {
        1 => D::MAV_DATA_STREAM_RAW_SENSORS,
        2 => D::MAV_DATA_STREAM_EXTENDED_STATUS,
        3 => D::MAV_DATA_STREAM_RC_CHANNELS,
        4 => D::MAV_DATA_STREAM_RAW_CONTROLLER,
        6 => D::MAV_DATA_STREAM_POSITION,
        10 => D::MAV_DATA_STREAM_EXTRA1,
        11 => D::MAV_DATA_STREAM_EXTRA2,
        12 => D::MAV_DATA_STREAM_EXTRA3,
        _ => D::MAV_DATA_STREAM_ALL,
    }
}
