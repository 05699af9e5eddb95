//! ULog's messages as bytes: the file header, the definitions (flag bits, formats,
//! information messages), subscriptions and data messages. Format:
//! <https://docs.px4.io/main/en/dev_log/ulog_file_format.html>.
//!
//! Every message is its payload's size (u16), a type byte and the payload, little-endian.
//! A data message's fields are written in the order its format lists them, with no padding
//! between them (pyulog and PX4's own tools read a format as packed).

/// "ULog", then the format's magic bytes and file version 1.
pub const MAGIC: [u8; 8] = [0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35, 0x01];

/// The header of a log starting at `start_us` (the writer's clock, µs), then the flag-bits
/// message (no compatible or incompatible flags, no appended data) that readers look for
/// at the fixed offset 16.
pub fn header(start_us: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(4096);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&start_us.to_le_bytes());
    message(&mut out, b'B', &[0u8; 40]);
    out
}

/// Appends one ULog message: its payload's size, its type, the payload. A payload is at
/// most 64 KiB by the format; a longer one is cut there (no definition here comes close).
pub fn message(out: &mut Vec<u8>, kind: u8, payload: &[u8]) {
    let payload = payload.get(..usize::from(u16::MAX)).unwrap_or(payload);
    out.extend_from_slice(&(payload.len() as u16).to_le_bytes());
    out.push(kind);
    out.extend_from_slice(payload);
}

/// Appends the format message of `name`: each field as `type name;` (`uint64_t timestamp`
/// first, as PX4's formats start).
pub fn format(out: &mut Vec<u8>, name: &str, fields: &[(&str, &str)]) {
    let mut text = format!("{name}:");
    for (ty, field) in fields {
        text.push_str(ty);
        text.push(' ');
        text.push_str(field);
        text.push(';');
    }
    message(out, b'F', text.as_bytes());
}

/// Appends an information message: the key as `type name`, then the value's bytes.
pub fn info(out: &mut Vec<u8>, key: &str, value: &[u8]) {
    let key = key.get(..usize::from(u8::MAX)).unwrap_or(key);
    let mut payload = Vec::with_capacity(1 + key.len() + value.len());
    payload.push(key.len() as u8);
    payload.extend_from_slice(key.as_bytes());
    payload.extend_from_slice(value);
    message(out, b'I', &payload);
}

/// Appends a text information message (`char[len] key`), as PX4's `sys_name` and `ver_sw`.
pub fn info_text(out: &mut Vec<u8>, key: &str, value: &str) {
    info(
        out,
        &format!("char[{}] {key}", value.len()),
        value.as_bytes(),
    );
}

/// Appends the subscription of message id `msg_id` to the format `name` (instance
/// `multi_id`).
pub fn subscribe(out: &mut Vec<u8>, multi_id: u8, msg_id: u16, name: &str) {
    let mut payload = Vec::with_capacity(3 + name.len());
    payload.push(multi_id);
    payload.extend_from_slice(&msg_id.to_le_bytes());
    payload.extend_from_slice(name.as_bytes());
    message(out, b'A', &payload);
}

/// Appends a logged string message (`L`): PX4's console messages in the log, with their
/// syslog level (`b'0'`..`b'7'`, 6 is info) and timestamp.
pub fn logged_string(out: &mut Vec<u8>, level: u8, timestamp_us: u64, text: &str) {
    let mut payload = Vec::with_capacity(9 + text.len());
    payload.push(level);
    payload.extend_from_slice(&timestamp_us.to_le_bytes());
    payload.extend_from_slice(text.as_bytes());
    message(out, b'L', &payload);
}

/// One data message being written: fields are appended in their format's order, and
/// [`Record::finish`] sets the message's size.
pub struct Record<'a> {
    out: &'a mut Vec<u8>,
    start: usize,
}

impl<'a> Record<'a> {
    /// Starts a data message of subscription `msg_id` at the end of `out`, its first field
    /// the `timestamp` (µs).
    pub fn new(out: &'a mut Vec<u8>, msg_id: u16, timestamp_us: u64) -> Self {
        let start = out.len();
        out.extend_from_slice(&[0, 0, b'D']);
        out.extend_from_slice(&msg_id.to_le_bytes());
        out.extend_from_slice(&timestamp_us.to_le_bytes());
        Record { out, start }
    }

    /// A `uint64_t` field.
    pub fn u64(&mut self, v: u64) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A `uint32_t` field.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A `uint8_t` field.
    pub fn u8(&mut self, v: u8) -> &mut Self {
        self.out.push(v);
        self
    }

    /// A `bool` field (one byte, 0 or 1).
    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.out.push(u8::from(v));
        self
    }

    /// A `float` field: `v` rounded to `f32`.
    pub fn f32(&mut self, v: f64) -> &mut Self {
        self.out.extend_from_slice(&(v as f32).to_le_bytes());
        self
    }

    /// A `double` field.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.out.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A `float[N]` field.
    pub fn f32s(&mut self, v: &[f64]) -> &mut Self {
        for x in v {
            self.f32(*x);
        }
        self
    }

    /// Ends the message: its size is what was written after the 3-byte message header.
    pub fn finish(self) {
        let size = (self.out.len() - self.start - 3).min(usize::from(u16::MAX)) as u16;
        if let Some(head) = self.out.get_mut(self.start..self.start + 2) {
            head.copy_from_slice(&size.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header is PX4's: magic, version 1, the start time, then a flag-bits message at
    /// offset 16.
    #[test]
    fn the_header_is_px4s() {
        let h = header(1234);
        assert_eq!(&h[..7], b"ULog\x01\x12\x35");
        assert_eq!(h[7], 1);
        assert_eq!(u64::from_le_bytes(h[8..16].try_into().unwrap()), 1234);
        assert_eq!(&h[16..19], &[40, 0, b'B']);
        assert_eq!(h.len(), 16 + 3 + 40);
    }

    /// A record's size counts the message id, the timestamp and every field.
    #[test]
    fn a_record_sizes_itself() {
        let mut out = vec![9u8];
        let mut r = Record::new(&mut out, 3, 7);
        r.f32(0.5).u8(2).bool(true).f64(1.25);
        r.finish();
        let body = &out[1..];
        assert_eq!(
            u16::from_le_bytes([body[0], body[1]]) as usize,
            body.len() - 3
        );
        assert_eq!(body[2], b'D');
        assert_eq!(u16::from_le_bytes([body[3], body[4]]), 3);
        assert_eq!(u64::from_le_bytes(body[5..13].try_into().unwrap()), 7);
        assert_eq!(f32::from_le_bytes(body[13..17].try_into().unwrap()), 0.5);
        assert_eq!(&body[17..19], &[2, 1]);
        assert_eq!(f64::from_le_bytes(body[19..27].try_into().unwrap()), 1.25);
    }

    #[test]
    fn a_format_lists_its_fields() {
        let mut out = Vec::new();
        format(
            &mut out,
            "t",
            &[("uint64_t", "timestamp"), ("float[4]", "q")],
        );
        assert_eq!(&out[3..], b"t:uint64_t timestamp;float[4] q;");
        assert_eq!(out[2], b'F');
    }
}
