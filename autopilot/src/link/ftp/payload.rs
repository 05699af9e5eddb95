//! The 251-byte payload of FILE_TRANSFER_PROTOCOL as PX4 and QGroundControl lay it out: a
//! 12-byte header (sequence number, session, opcode, data size, the opcode answered, the
//! burst-complete flag, padding, offset, all little-endian) and up to 239 bytes of data.

/// Bytes of FILE_TRANSFER_PROTOCOL's payload.
pub const PAYLOAD_LEN: usize = 251;
/// Bytes of the header before the data.
pub const HEADER_LEN: usize = 12;
/// Most data bytes one payload carries.
pub const MAX_DATA: usize = PAYLOAD_LEN - HEADER_LEN;

/// The opcodes of PX4's FTP (`kCmd*`, `kRsp*`).
pub mod op {
    /// Does nothing (answered ACK).
    pub const NONE: u8 = 0;
    /// Closes the session named.
    pub const TERMINATE_SESSION: u8 = 1;
    /// Closes every session.
    pub const RESET_SESSIONS: u8 = 2;
    /// Lists a directory from entry `offset` on.
    pub const LIST_DIRECTORY: u8 = 3;
    /// Opens a file for reading; answers its size.
    pub const OPEN_FILE_RO: u8 = 4;
    /// Reads at `offset` from the open file.
    pub const READ_FILE: u8 = 5;
    /// Creates a new file (refused if it exists) and opens it for writing.
    pub const CREATE_FILE: u8 = 6;
    /// Writes the data at `offset` into the open file.
    pub const WRITE_FILE: u8 = 7;
    /// Removes a file.
    pub const REMOVE_FILE: u8 = 8;
    /// Creates a directory.
    pub const CREATE_DIRECTORY: u8 = 9;
    /// Removes an empty directory.
    pub const REMOVE_DIRECTORY: u8 = 10;
    /// Opens (creating if needed) a file for writing.
    pub const OPEN_FILE_WO: u8 = 11;
    /// Truncates (or extends) a file to `offset` bytes.
    pub const TRUNCATE_FILE: u8 = 12;
    /// Renames: data holds the old and the new path, each NUL-terminated.
    pub const RENAME: u8 = 13;
    /// Answers the CRC32 of a file.
    pub const CALC_FILE_CRC32: u8 = 14;
    /// Streams the open file from `offset` on without one request per packet.
    pub const BURST_READ_FILE: u8 = 15;
    /// Success.
    pub const ACK: u8 = 128;
    /// Failure: the first data byte is the error code (the second the errno after FAIL_ERRNO).
    pub const NAK: u8 = 129;
}

/// The error codes of a NAK (`kErr*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FtpError {
    /// Unknown failure.
    Fail,
    /// Failure with this errno.
    FailErrno(u8),
    /// The size field exceeds the data the payload can hold.
    InvalidDataSize,
    /// No such session open.
    InvalidSession,
    /// Every session is in use.
    NoSessionsAvailable,
    /// Offset at or past the end of the file, or of the directory listing.
    Eof,
    /// An opcode this server does not know.
    UnknownCommand,
    /// The file or directory to create exists already.
    FileExists,
    /// The path may not be touched: it leaves the sandbox, or is read-only.
    FileProtected,
    /// No such file or directory.
    FileNotFound,
}

impl FtpError {
    /// The NAK's data bytes.
    pub fn bytes(self) -> Vec<u8> {
        match self {
            FtpError::Fail => vec![1],
            FtpError::FailErrno(e) => vec![2, e],
            FtpError::InvalidDataSize => vec![3],
            FtpError::InvalidSession => vec![4],
            FtpError::NoSessionsAvailable => vec![5],
            FtpError::Eof => vec![6],
            FtpError::UnknownCommand => vec![7],
            FtpError::FileExists => vec![8],
            FtpError::FileProtected => vec![9],
            FtpError::FileNotFound => vec![10],
        }
    }

    /// An I/O failure as PX4 reports it: FAIL_ERRNO with the operating system's errno.
    pub fn io(e: &std::io::Error) -> Self {
        match e.kind() {
            std::io::ErrorKind::AlreadyExists => FtpError::FileExists,
            _ => FtpError::FailErrno(
                e.raw_os_error()
                    .and_then(|n| u8::try_from(n).ok())
                    .unwrap_or(libc::EIO as u8),
            ),
        }
    }
}

/// One payload, decoded. `data` holds exactly `size` bytes of the request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Payload {
    /// Sequence number: a reply carries the request's plus one.
    pub seq: u16,
    /// Session id.
    pub session: u8,
    /// Opcode (a request's command, or ACK/NAK).
    pub opcode: u8,
    /// In a reply: the opcode answered.
    pub req_opcode: u8,
    /// In a burst: the last packet of this burst.
    pub burst_complete: bool,
    /// File offset, or directory entry index.
    pub offset: u32,
    /// The data (at most [`MAX_DATA`] bytes).
    pub data: Vec<u8>,
}

impl Payload {
    /// Decodes a request; a size larger than the data area is refused (the caller answers
    /// INVALID_DATA_SIZE) rather than read past the end.
    pub fn decode(raw: &[u8; PAYLOAD_LEN]) -> Result<Payload, FtpError> {
        let (header, data) = raw
            .split_first_chunk::<HEADER_LEN>()
            .ok_or(FtpError::InvalidDataSize)?;
        let size = usize::from(header[4]);
        let data = data.get(..size).ok_or(FtpError::InvalidDataSize)?;
        Ok(Payload {
            data: data.to_vec(),
            ..Payload::header(raw)
        })
    }

    /// The header of `raw` with no data: enough to refuse a request whose data is bad.
    pub fn header(raw: &[u8; PAYLOAD_LEN]) -> Payload {
        let h = raw.first_chunk::<HEADER_LEN>().copied().unwrap_or_default();
        Payload {
            seq: u16::from_le_bytes([h[0], h[1]]),
            session: h[2],
            opcode: h[3],
            req_opcode: h[5],
            burst_complete: h[6] != 0,
            offset: u32::from_le_bytes([h[8], h[9], h[10], h[11]]),
            data: Vec::new(),
        }
    }

    /// The 251 bytes on the wire (data beyond [`MAX_DATA`] is cut).
    pub fn encode(&self) -> [u8; PAYLOAD_LEN] {
        let mut raw = [0u8; PAYLOAD_LEN];
        let n = self.data.len().min(MAX_DATA);
        let [s0, s1] = self.seq.to_le_bytes();
        let [o0, o1, o2, o3] = self.offset.to_le_bytes();
        let header = [
            s0,
            s1,
            self.session,
            self.opcode,
            n as u8,
            self.req_opcode,
            u8::from(self.burst_complete),
            0,
            o0,
            o1,
            o2,
            o3,
        ];
        let bytes = header.iter().chain(self.data.iter().take(n));
        for (d, s) in raw.iter_mut().zip(bytes) {
            *d = *s;
        }
        raw
    }

    /// The data read as a C string: up to the first NUL (or all of it).
    pub fn path_bytes(&self) -> &[u8] {
        self.data.split(|&b| b == 0).next().unwrap_or(&[])
    }

    /// The reply to this request: the next sequence number, the opcode answered, the
    /// request's session and offset, no data yet.
    pub fn reply(&self) -> Payload {
        Payload {
            seq: self.seq.wrapping_add(1),
            session: self.session,
            opcode: op::ACK,
            req_opcode: self.opcode,
            burst_complete: false,
            offset: self.offset,
            data: Vec::new(),
        }
    }

    /// This request refused with `e`.
    pub fn nak(&self, e: FtpError) -> Payload {
        Payload {
            opcode: op::NAK,
            data: e.bytes(),
            ..self.reply()
        }
    }
}
