//! MAVLink FTP (FILE_TRANSFER_PROTOCOL) as PX4 serves it: list, open, read and burst read,
//! create, write, truncate, rename, remove, folders and CRC32, one session at a time.
//!
//! The server is a protocol core without sockets: [`FtpServer::handle`] takes one request
//! payload and returns the replies. Every path lies in the vehicle's [`Sandbox`] folder,
//! and the component metadata is served from memory ([`MemFiles`]) under PX4's paths.
//! Hostile requests (a size past the payload, a session never opened, offsets past the end
//! or past [`server::MAX_FILE_BYTES`], paths leaving the sandbox) get a NAK with PX4's error
//! code and touch nothing.

pub mod crc32;
pub mod mem_files;
pub mod payload;
pub mod sandbox;
pub mod server;

pub use mem_files::MemFiles;
pub use payload::{FtpError, MAX_DATA, PAYLOAD_LEN, Payload, op};
pub use sandbox::Sandbox;
pub use server::FtpServer;

#[cfg(test)]
mod tests;
