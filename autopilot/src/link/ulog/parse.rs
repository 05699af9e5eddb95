//! A ULog file read back into its messages: what the tests check a log by, and what a
//! tool can list a log's topics with. Only the message kinds the recorder writes are kept;
//! others are skipped by their size, as every ULog reader does.

use std::collections::BTreeMap;

/// A log's contents.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Parsed {
    /// The header's start time, µs.
    pub start_us: u64,
    /// Format name → its `type name;` fields.
    pub formats: BTreeMap<String, Vec<(String, String)>>,
    /// Information key (`type name`) → value bytes.
    pub info: BTreeMap<String, Vec<u8>>,
    /// Message id → format name.
    pub subscriptions: BTreeMap<u16, String>,
    /// Data messages in file order: message id, payload after the id.
    pub data: Vec<(u16, Vec<u8>)>,
}

/// Why bytes are not a ULog file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseError {
    /// The first 16 bytes are not ULog's header.
    #[error("not a ULog file")]
    Header,
    /// A message runs past the end of the file.
    #[error("message at byte {0} is cut off")]
    Truncated(usize),
    /// A definition is not text.
    #[error("message at byte {0} is not valid")]
    Invalid(usize),
}

/// Reads `bytes` as one ULog file.
pub fn parse(bytes: &[u8]) -> Result<Parsed, ParseError> {
    let magic = bytes.get(..7).ok_or(ParseError::Header)?;
    if magic != &super::encoder::MAGIC[..7] {
        return Err(ParseError::Header);
    }
    let start = bytes.get(8..16).ok_or(ParseError::Header)?;
    let mut out = Parsed {
        start_us: u64::from_le_bytes(start.try_into().map_err(|_| ParseError::Header)?),
        ..Parsed::default()
    };
    let mut at = 16;
    while at < bytes.len() {
        let head = bytes.get(at..at + 3).ok_or(ParseError::Truncated(at))?;
        let (size, kind) = match head {
            [a, b, k] => (usize::from(u16::from_le_bytes([*a, *b])), *k),
            _ => return Err(ParseError::Truncated(at)),
        };
        let body = bytes
            .get(at + 3..at + 3 + size)
            .ok_or(ParseError::Truncated(at))?;
        let text = |b: &[u8]| String::from_utf8(b.to_vec()).map_err(|_| ParseError::Invalid(at));
        match kind {
            b'F' => {
                let t = text(body)?;
                let (name, fields) = t.split_once(':').ok_or(ParseError::Invalid(at))?;
                let fields = fields
                    .split(';')
                    .filter(|f| !f.is_empty())
                    .filter_map(|f| f.split_once(' '))
                    .map(|(a, b)| (a.to_string(), b.to_string()))
                    .collect();
                out.formats.insert(name.to_string(), fields);
            }
            b'I' => {
                let (n, rest) = body.split_first().ok_or(ParseError::Invalid(at))?;
                let (key, value) = rest
                    .split_at_checked(usize::from(*n))
                    .ok_or(ParseError::Invalid(at))?;
                out.info.insert(text(key)?, value.to_vec());
            }
            b'A' => {
                let (id, name) = match body {
                    [_, a, b, name @ ..] => (u16::from_le_bytes([*a, *b]), text(name)?),
                    _ => return Err(ParseError::Invalid(at)),
                };
                out.subscriptions.insert(id, name);
            }
            b'D' => {
                let [a, b, fields @ ..] = body else {
                    return Err(ParseError::Invalid(at));
                };
                out.data
                    .push((u16::from_le_bytes([*a, *b]), fields.to_vec()));
            }
            _ => {}
        }
        at += 3 + size;
    }
    Ok(out)
}
