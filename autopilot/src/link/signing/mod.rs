//! MAVLink 2 message signing for a whole swarm (`x4 sitl --signing-key FILE`): one secret
//! key, outgoing frames signed, incoming frames verified before anything else reads them.
//!
//! - Key file: the 32-byte secret as 64 hexadecimal digits on one line (whitespace around
//!   them ignored), what `openssl rand -hex 32 > swarm.key` writes; anything else is refused
//!   naming the file.
//! - Timestamp: 10 µs units since 2015-01-01 (the MAVLink spec), never below the wall clock
//!   and never below the last one used, which is kept in `<key file>.timestamp` (a decimal
//!   number) when the swarm stops and read back at start, so a restart (or a clock stepped
//!   back) never reuses a timestamp a receiver has already seen.
//! - Verification: with a key, a frame counts only if it is MAVLink 2, signed, its
//!   signature matches, and its timestamp is newer than the last of its stream (link id,
//!   system, component) — or, for a stream not seen yet, no more than a minute older than
//!   ours (the spec's replay rule). Everything else is dropped before a peer is learned or
//!   a reply address moves. The stream table is capped ([`MAX_STREAMS`]).
//! - SETUP_SIGNING replaces the key (all zeros: signing off) if it comes from loopback to
//!   a disarmed vehicle (checked by the endpoint: `endpoint_side.rs`).

mod endpoint_side;

use mavlink::Message;
use mavlink::dialects::common::MavMessage;
use sha2::{Digest, Sha256};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Most (link id, system, component) streams whose last timestamp is remembered; beyond it
/// the oldest is forgotten (a forgotten stream meets the one-minute rule again).
pub const MAX_STREAMS: usize = 1024;
/// Signature block: link id (1), timestamp (6), signature (6).
const SIGNATURE_BLOCK: usize = 13;
/// A new stream may start at most this far behind our timestamp (one minute in 10 µs).
const NEW_STREAM_SLACK: u64 = 6_000_000;
/// Seconds from the Unix epoch to 2015-01-01, MAVLink's signing epoch.
const EPOCH_2015: u64 = 1_420_070_400;

/// The secret key as read from its file, and where its timestamp is kept.
#[derive(Clone, PartialEq, Eq)]
pub struct KeyFile {
    /// The 32-byte secret.
    pub key: [u8; 32],
    /// `<key file>.timestamp`.
    pub stamp_path: PathBuf,
}

impl std::fmt::Debug for KeyFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // never print the secret
        write!(f, "KeyFile({})", self.stamp_path.display())
    }
}

/// Parses a key file's text: 64 hex digits.
pub fn parse_key(text: &str) -> Result<[u8; 32], String> {
    let hex = text.trim();
    if hex.len() != 64 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(format!(
            "expected 64 hexadecimal digits (32 bytes, e.g. from `openssl rand -hex 32`), found {} characters",
            hex.len()
        ));
    }
    let mut key = [0u8; 32];
    for (k, pair) in key.iter_mut().zip(hex.as_bytes().chunks(2)) {
        let s = std::str::from_utf8(pair).map_err(|e| e.to_string())?;
        *k = u8::from_str_radix(s, 16).map_err(|e| e.to_string())?;
    }
    Ok(key)
}

/// Reads the key at `path`, naming the file in any error.
pub fn load_key(path: &Path) -> Result<KeyFile, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("--signing-key {}: {e}", path.display()))?;
    let key = parse_key(&text).map_err(|e| format!("--signing-key {}: {e}", path.display()))?;
    let mut stamp = path.as_os_str().to_owned();
    stamp.push(".timestamp");
    Ok(KeyFile {
        key,
        stamp_path: stamp.into(),
    })
}

/// The signing clock now: 10 µs units since 2015-01-01.
pub fn clock_now() -> u64 {
    let us = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_micros());
    (us.saturating_sub(u128::from(EPOCH_2015) * 1_000_000) / 10) as u64
}

#[derive(Debug, Default)]
struct State {
    key: Option<[u8; 32]>,
    timestamp: u64,
    streams: HashMap<(u8, u8, u8), u64>,
}

/// The swarm's signing state, shared by every endpoint.
#[derive(Debug, Default)]
pub struct Signing {
    state: Mutex<State>,
    stamp_path: Option<PathBuf>,
}

fn sha48(key: &[u8; 32], signed: &[u8]) -> [u8; 6] {
    let mut h = Sha256::new();
    h.update(key);
    h.update(signed);
    let d = h.finalize();
    let mut out = [0u8; 6];
    for (o, b) in out.iter_mut().zip(d.iter()) {
        *o = *b;
    }
    out
}

impl Signing {
    /// No key: nothing signed, everything accepted (until SETUP_SIGNING sets one).
    pub fn off() -> Self {
        Signing::default()
    }

    /// Signing with `file`'s key, the timestamp starting from its saved value if newer
    /// than `clock`.
    pub fn with_key(file: &KeyFile, clock: u64) -> Self {
        let saved = std::fs::read_to_string(&file.stamp_path)
            .ok()
            .and_then(|s| s.trim().parse::<u64>().ok())
            .unwrap_or(0);
        Signing {
            state: Mutex::new(State {
                key: Some(file.key),
                timestamp: saved.max(clock),
                streams: HashMap::new(),
            }),
            stamp_path: Some(file.stamp_path.clone()),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // a panic elsewhere while holding it leaves plain data behind: keep going
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Whether a key is set (frames are signed and must be).
    pub fn active(&self) -> bool {
        self.lock().key.is_some()
    }

    /// The last timestamp used or accepted.
    pub fn timestamp(&self) -> u64 {
        self.lock().timestamp
    }

    /// Replaces the key (SETUP_SIGNING); an all-zero key turns signing off.
    pub fn set_key(&self, key: [u8; 32], initial_timestamp: u64) {
        let mut s = self.lock();
        s.key = (key != [0u8; 32]).then_some(key);
        s.timestamp = s.timestamp.max(initial_timestamp);
        s.streams.clear();
    }

    /// `frame` (an unsigned MAVLink 2 frame as the encoder made it) signed on `link_id` at
    /// `clock`, or unchanged without a key or when it is not MAVLink 2.
    pub fn sign(&self, frame: &[u8], link_id: u8, clock: u64, crc_extra: u8) -> Vec<u8> {
        let mut s = self.lock();
        let Some(key) = s.key else {
            return frame.to_vec();
        };
        let len = usize::from(frame.get(1).copied().unwrap_or(0));
        if frame.first() != Some(&0xFD) || frame.len() != 12 + len {
            return frame.to_vec();
        }
        s.timestamp = s.timestamp.max(clock) + 1;
        let ts = s.timestamp;
        let mut f = frame.to_vec();
        if let Some(flags) = f.get_mut(2) {
            *flags |= 0x01;
        }
        // the incompatibility flags are under the CRC: recompute it
        let crc = mavlink::calculate_crc(f.get(1..10 + len).unwrap_or_default(), crc_extra);
        f.truncate(10 + len);
        f.extend_from_slice(&crc.to_le_bytes());
        f.push(link_id);
        f.extend_from_slice(ts.to_le_bytes().get(..6).unwrap_or_default());
        let sig = sha48(&key, &f);
        f.extend_from_slice(&sig);
        f
    }

    /// `frame` (an unsigned MAVLink 2 frame from the encoder) signed on `link_id` now, its
    /// CRC extra looked up from its message id: what every sender of the swarm (vehicle
    /// endpoints and the formation leader) puts on the wire. Unchanged without a key.
    pub fn seal(&self, frame: &[u8], link_id: u8) -> Vec<u8> {
        if !self.active() {
            return frame.to_vec();
        }
        let id = match frame.get(7..10) {
            Some([a, b, c]) => u32::from_le_bytes([*a, *b, *c, 0]),
            _ => return frame.to_vec(),
        };
        self.sign(frame, link_id, clock_now(), MavMessage::extra_crc(id))
    }

    /// Whether `frame` (one whole frame, signature included) may be read: always without a
    /// key; with one, only if it is signed, genuine and fresh (see the module docs).
    pub fn verify(&self, frame: &[u8], clock: u64) -> bool {
        let mut s = self.lock();
        let Some(key) = s.key else {
            return true;
        };
        let signed = frame.first() == Some(&0xFD)
            && frame.get(2).is_some_and(|f| f & 0x01 != 0)
            && frame.len()
                == 12 + usize::from(frame.get(1).copied().unwrap_or(0)) + SIGNATURE_BLOCK;
        if !signed {
            return false;
        }
        let (body, sig) = frame.split_at(frame.len() - 6);
        if sha48(&key, body) != sig {
            return false;
        }
        let Some(block) = body.get(body.len() - 7..) else {
            return false;
        };
        let (link, ts_bytes) = block.split_at(1);
        let mut ts8 = [0u8; 8];
        for (d, b) in ts8.iter_mut().zip(ts_bytes) {
            *d = *b;
        }
        let ts = u64::from_le_bytes(ts8);
        let stream = (
            link.first().copied().unwrap_or(0),
            frame.get(5).copied().unwrap_or(0),
            frame.get(6).copied().unwrap_or(0),
        );
        s.timestamp = s.timestamp.max(clock);
        let fresh = match s.streams.get(&stream) {
            Some(&last) => ts > last,
            None => ts + NEW_STREAM_SLACK >= s.timestamp,
        };
        if !fresh {
            return false;
        }
        if !s.streams.contains_key(&stream) && s.streams.len() >= MAX_STREAMS {
            let oldest = s.streams.iter().min_by_key(|(_, t)| **t).map(|(k, _)| *k);
            if let Some(k) = oldest {
                s.streams.remove(&k);
            }
        }
        s.streams.insert(stream, ts);
        s.timestamp = s.timestamp.max(ts);
        true
    }

    /// Writes the timestamp next to the key, so the next start continues after it.
    pub fn save(&self) -> std::io::Result<()> {
        match &self.stamp_path {
            Some(p) => std::fs::write(p, format!("{}\n", self.timestamp())),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests;
