//! The MAVLink link (the link layer of `docs/architecture.md`): per vehicle two UDP endpoints
//! speaking PX4's dialect, translating messages to and from the plain commands and telemetry of
//! [`crate::vehicle`]. The only async code of the crate, behind the default-on `link` feature.

// Every byte here may come off the network: no unwrap, no unchecked indexing (the tests may).
#![deny(clippy::unwrap_used, clippy::indexing_slicing)]

mod answers;
pub mod component_metadata;
pub mod due;
pub mod endpoint;
pub mod frames;
pub mod ftp;
pub mod handshake;
pub mod heartbeats;
pub mod host;
pub mod inbound;
pub mod latest;
pub mod log_transfer;
pub mod mav_cmd;
pub mod outbound;
pub mod outlet;
pub mod peers;
pub mod ports;
pub mod rates;
pub mod serve;
pub mod setpoints;
pub mod signing;
pub mod standard_modes;
pub mod streamer;
pub mod tlog;
mod transfer;
pub mod ulog;
