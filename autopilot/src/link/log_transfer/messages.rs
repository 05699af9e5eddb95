//! The log protocol's MAVLink messages: requests off the wire into [`LogRequest`], replies
//! out as LOG_ENTRY and LOG_DATA addressed to the asker.

use super::server::{LogReply, LogRequest};
use mavlink::dialects::common::{self as mav, MavMessage};

/// The log request `msg` is, if it is one.
pub fn request_of(msg: &MavMessage) -> Option<LogRequest> {
    Some(match msg {
        MavMessage::LOG_REQUEST_LIST(r) => LogRequest::List {
            start: r.start,
            end: r.end,
        },
        MavMessage::LOG_REQUEST_DATA(r) => LogRequest::Data {
            id: r.id,
            ofs: r.ofs,
            count: r.count,
        },
        MavMessage::LOG_REQUEST_END(_) => LogRequest::End,
        MavMessage::LOG_ERASE(_) => LogRequest::Erase,
        _ => return None,
    })
}

/// `reply` as the message the link sends.
pub fn message_of(reply: LogReply) -> MavMessage {
    match reply {
        LogReply::Entry {
            id,
            num_logs,
            last_log_num,
            time_utc,
            size,
        } => MavMessage::LOG_ENTRY(mav::LOG_ENTRY_DATA {
            time_utc,
            size,
            id,
            num_logs,
            last_log_num,
        }),
        LogReply::Data {
            id,
            ofs,
            count,
            data,
        } => MavMessage::LOG_DATA(mav::LOG_DATA_DATA {
            ofs,
            id,
            count,
            data,
        }),
    }
}
