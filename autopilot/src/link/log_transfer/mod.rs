//! MAVLink's log protocol as PX4 serves it (`mavlink_log_handler.cpp`): LOG_REQUEST_LIST
//! answered by one LOG_ENTRY per log, LOG_REQUEST_DATA by LOG_DATA chunks of 90 bytes,
//! LOG_REQUEST_END and LOG_ERASE; what MAVSDK's `log_files` and QGroundControl's log
//! download speak.
//!
//! The server is a protocol core without sockets ([`LogServer`]): requests in, replies out
//! when the link polls it, a bounded number per poll so a download shares the link with
//! the telemetry streams. The logs are behind [`LogStore`], which the host implements over
//! its log folder ([`DirStore`]).

pub mod dir_store;
pub mod messages;
pub mod server;
pub mod store;

pub use dir_store::{DirStore, log_path};
pub use messages::{message_of, request_of};
pub use server::{LogReply, LogRequest, LogServer};
pub use store::{LogFile, LogStore, MemStore};

/// Bytes of data one LOG_DATA carries.
pub const CHUNK: usize = 90;

#[cfg(test)]
mod tests;
