//! The FTP server of one link: a request payload in, the reply payloads out. Sans-IO towards
//! the network (the endpoint sends what it returns); its only side effects are on files
//! inside its [`Sandbox`].

use super::crc32::crc32_part;
use super::mem_files::MemFiles;
use super::payload::{FtpError, MAX_DATA, PAYLOAD_LEN, Payload, op};
use super::sandbox::{Sandbox, components, is_link};
use std::ffi::OsStr;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::OpenOptionsExt;
use std::path::PathBuf;
use std::sync::Arc;

/// Bytes one burst streams before it marks itself complete and waits to be asked again
/// (PX4's 35 kB chunks).
pub const BURST_BYTES: u64 = 35_000;

/// Largest file a client may write: a write or truncate past it is refused (EFBIG), so a
/// hostile offset cannot fill the disk with one sparse file.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// Most bytes all files of a sandbox may hold together (their apparent sizes): a write or
/// truncate that would grow the sandbox past it is refused (ENOSPC).
pub const MAX_SANDBOX_BYTES: u64 = 64 << 20;

/// Most files and folders a sandbox may hold: a create past it is refused (ENOSPC).
pub const MAX_SANDBOX_ENTRIES: u64 = 4096;

/// The apparent bytes and the entries below `dir`, links not followed.
fn usage(dir: &std::path::Path) -> (u64, u64) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return (0, 0);
    };
    let mut total = (0, 0);
    for e in rd.flatten() {
        let (bytes, entries) = match e.file_type() {
            Ok(t) if t.is_dir() => usage(&e.path()),
            Ok(t) if t.is_file() => (e.metadata().map_or(0, |m| m.len()), 0),
            _ => (0, 0),
        };
        total = (total.0 + bytes, total.1 + entries + 1);
    }
    total
}

/// The one session PX4 keeps open at a time (its id is 0).
enum Source {
    Disk(File),
    Mem(Arc<[u8]>),
}

struct Session {
    source: Source,
    size: u64,
    write: bool,
}

/// One link's FTP state: the sandbox, the files served from memory, the open session and
/// the last answer (a request repeated because its reply was lost gets the same reply,
/// without doing a write or a create twice).
pub struct FtpServer {
    sandbox: Sandbox,
    files: Arc<MemFiles>,
    session: Option<Session>,
    last: Option<Answered>,
}

/// A request and the replies it got.
type Answered = (Box<[u8; PAYLOAD_LEN]>, Vec<[u8; PAYLOAD_LEN]>);

fn errno(e: i32) -> FtpError {
    FtpError::FailErrno(u8::try_from(e).unwrap_or(u8::MAX))
}

/// One listing entry as PX4 sends it: `F` name TAB size, or `D` name, NUL-terminated.
fn dirent(name: &[u8], size: Option<u64>) -> Vec<u8> {
    let mut v = Vec::with_capacity(name.len() + 16);
    match size {
        Some(n) => {
            v.push(b'F');
            v.extend_from_slice(name);
            v.extend_from_slice(format!("\t{n}").as_bytes());
        }
        None => {
            v.push(b'D');
            v.extend_from_slice(name);
        }
    }
    v.push(0);
    v
}

impl FtpServer {
    /// A server over `sandbox`, also serving `files` from memory.
    pub fn new(sandbox: Sandbox, files: Arc<MemFiles>) -> Self {
        FtpServer {
            sandbox,
            files,
            session: None,
            last: None,
        }
    }

    /// The sandbox folder.
    pub fn root(&self) -> PathBuf {
        self.sandbox.root().to_path_buf()
    }

    /// Answers one request payload: one reply, or the packets of a burst.
    pub fn handle(&mut self, raw: &[u8; PAYLOAD_LEN]) -> Vec<[u8; PAYLOAD_LEN]> {
        if let Some((req, replies)) = &self.last
            && **req == *raw
        {
            return replies.clone();
        }
        let replies: Vec<[u8; PAYLOAD_LEN]> = match Payload::decode(raw) {
            Ok(req) => match self.dispatch(&req) {
                Ok(replies) => replies,
                Err(e) => vec![req.nak(e)],
            },
            Err(e) => vec![Payload::header(raw).nak(e)],
        }
        .iter()
        .map(Payload::encode)
        .collect();
        self.last = Some((Box::new(*raw), replies.clone()));
        replies
    }

    fn dispatch(&mut self, req: &Payload) -> Result<Vec<Payload>, FtpError> {
        let one = |p: Payload| Ok(vec![p]);
        match req.opcode {
            op::NONE => one(req.reply()),
            op::TERMINATE_SESSION => {
                self.session_of(req)?;
                self.session = None;
                one(req.reply())
            }
            op::RESET_SESSIONS => {
                self.session = None;
                one(req.reply())
            }
            op::LIST_DIRECTORY => one(self.list(req)?),
            op::OPEN_FILE_RO => one(self.open_read(req)?),
            op::READ_FILE => one(self.read(req)?),
            op::BURST_READ_FILE => self.burst(req),
            op::CREATE_FILE => one(self.open_write(req, true)?),
            op::OPEN_FILE_WO => one(self.open_write(req, false)?),
            op::WRITE_FILE => one(self.write(req)?),
            op::REMOVE_FILE => one(self.remove_file(req)?),
            op::CREATE_DIRECTORY => one(self.create_dir(req)?),
            op::REMOVE_DIRECTORY => one(self.remove_dir(req)?),
            op::TRUNCATE_FILE => one(self.truncate(req)?),
            op::RENAME => one(self.rename(req)?),
            op::CALC_FILE_CRC32 => one(self.crc(req)?),
            _ => Err(FtpError::UnknownCommand),
        }
    }

    fn session_of(&mut self, req: &Payload) -> Result<&mut Session, FtpError> {
        match self.session.as_mut() {
            Some(s) if req.session == 0 => Ok(s),
            _ => Err(FtpError::InvalidSession),
        }
    }

    /// The memory file the path of `comps` names.
    fn mem(&self, comps: &[&OsStr]) -> Option<Arc<[u8]>> {
        let c: Vec<&[u8]> = comps.iter().map(|c| c.as_bytes()).collect();
        self.files.get(&c)
    }

    /// Refuses touching a memory file: they are read-only.
    fn writable(&self, comps: &[&OsStr]) -> Result<(), FtpError> {
        match self.mem(comps) {
            Some(_) => Err(FtpError::FileProtected),
            None => Ok(()),
        }
    }

    /// Refuses growing the sandbox by `grow` bytes and `entries` entries past its budget.
    fn room(&self, grow: u64, entries: u64) -> Result<(), FtpError> {
        let (bytes, count) = usage(self.sandbox.root());
        if bytes + grow > MAX_SANDBOX_BYTES || count + entries > MAX_SANDBOX_ENTRIES {
            Err(errno(libc::ENOSPC))
        } else {
            Ok(())
        }
    }

    /// The sandbox entry the request's path names, refused for a memory file.
    fn writable_entry(&self, req: &Payload) -> Result<PathBuf, FtpError> {
        let comps = components(req.path_bytes())?;
        self.writable(&comps)?;
        self.sandbox.entry(&comps)
    }

    fn list(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let comps = components(req.path_bytes())?;
        let c: Vec<&[u8]> = comps.iter().map(|c| c.as_bytes()).collect();
        let mut entries = self.files.children(&c);
        let on_disk = match self.sandbox.resolve(&comps) {
            Ok(dir) if dir.is_dir() => Some(dir),
            Ok(_) => return Err(errno(libc::ENOTDIR)),
            Err(FtpError::FileNotFound) if !entries.is_empty() => None,
            Err(e) => return Err(e),
        };
        if let Some(dir) = on_disk {
            let rd = std::fs::read_dir(&dir).map_err(|e| FtpError::io(&e))?;
            for d in rd.flatten() {
                let name = d.file_name().as_bytes().to_vec();
                // links are not listed (PX4 lists files and folders only), nor hidden folders
                let Ok(t) = d.file_type() else { continue };
                let entry = if t.is_file() {
                    let size = d.metadata().map_or(0, |m| m.len());
                    (name, Some(size))
                } else if t.is_dir() && !name.starts_with(b".") {
                    (name, None)
                } else {
                    continue;
                };
                if !entries.iter().any(|(n, _)| *n == entry.0) {
                    entries.push(entry);
                }
            }
        }
        entries.sort();
        let encoded: Vec<Vec<u8>> = entries
            .iter()
            .map(|(n, s)| dirent(n, *s))
            .filter(|e| e.len() <= MAX_DATA)
            .collect();
        let mut reply = req.reply();
        for e in encoded.iter().skip(req.offset as usize) {
            if reply.data.len() + e.len() > MAX_DATA {
                break;
            }
            reply.data.extend_from_slice(e);
        }
        if req.offset != 0 && reply.data.is_empty() {
            return Err(FtpError::Eof);
        }
        Ok(reply)
    }

    fn open_read(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        if self.session.is_some() {
            return Err(FtpError::NoSessionsAvailable);
        }
        let comps = components(req.path_bytes())?;
        let session = match self.mem(&comps) {
            Some(bytes) => Session {
                size: bytes.len() as u64,
                source: Source::Mem(bytes),
                write: false,
            },
            None => {
                let path = self.sandbox.resolve(&comps)?;
                if path.is_dir() {
                    return Err(errno(libc::EISDIR));
                }
                let file = File::open(&path).map_err(|e| FtpError::io(&e))?;
                let size = file.metadata().map_err(|e| FtpError::io(&e))?.len();
                Session {
                    source: Source::Disk(file),
                    size,
                    write: false,
                }
            }
        };
        let size = u32::try_from(session.size).unwrap_or(u32::MAX);
        self.session = Some(session);
        Ok(Payload {
            session: 0,
            data: size.to_le_bytes().to_vec(),
            ..req.reply()
        })
    }

    fn open_write(&mut self, req: &Payload, create_new: bool) -> Result<Payload, FtpError> {
        if self.session.is_some() {
            return Err(FtpError::NoSessionsAvailable);
        }
        let path = self.writable_entry(req)?;
        if is_link(&path) {
            return Err(FtpError::FileProtected);
        }
        let exists = std::fs::symlink_metadata(&path).is_ok();
        if create_new && exists {
            return Err(FtpError::FileExists);
        }
        if !exists {
            self.room(0, 1)?;
        }
        let mut o = OpenOptions::new();
        o.write(true).custom_flags(libc::O_NOFOLLOW);
        if create_new {
            o.create_new(true);
        } else {
            o.create(true);
        }
        let file = o.open(&path).map_err(|e| FtpError::io(&e))?;
        let size = file.metadata().map_err(|e| FtpError::io(&e))?.len();
        self.session = Some(Session {
            source: Source::Disk(file),
            size,
            write: true,
        });
        let size = u32::try_from(size).unwrap_or(u32::MAX);
        Ok(Payload {
            session: 0,
            data: size.to_le_bytes().to_vec(),
            ..req.reply()
        })
    }

    /// Up to [`MAX_DATA`] bytes of the open file at `offset`; EOF at or past its end.
    fn chunk(session: &mut Session, offset: u64) -> Result<Vec<u8>, FtpError> {
        if session.write {
            return Err(errno(libc::EBADF));
        }
        if offset >= session.size {
            return Err(FtpError::Eof);
        }
        let want = (session.size - offset).min(MAX_DATA as u64) as usize;
        match &mut session.source {
            Source::Mem(bytes) => {
                let start = offset as usize;
                Ok(bytes
                    .get(start..start + want)
                    .map(<[u8]>::to_vec)
                    .unwrap_or_default())
            }
            Source::Disk(f) => {
                f.seek(SeekFrom::Start(offset))
                    .map_err(|e| FtpError::io(&e))?;
                let mut buf = Vec::with_capacity(want);
                f.take(want as u64)
                    .read_to_end(&mut buf)
                    .map_err(|e| FtpError::io(&e))?;
                if buf.is_empty() {
                    // the file shrank since it was opened
                    return Err(FtpError::Eof);
                }
                Ok(buf)
            }
        }
    }

    fn read(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let s = self.session_of(req)?;
        let data = Self::chunk(s, u64::from(req.offset))?;
        Ok(Payload {
            data,
            ..req.reply()
        })
    }

    fn burst(&mut self, req: &Payload) -> Result<Vec<Payload>, FtpError> {
        let s = self.session_of(req)?;
        let mut offset = u64::from(req.offset);
        let mut out: Vec<Payload> = Vec::new();
        let mut sent = 0u64;
        loop {
            let data = match Self::chunk(s, offset) {
                Ok(d) => d,
                Err(e) if out.is_empty() => return Err(e),
                Err(_) => break,
            };
            let n = data.len() as u64;
            let mut p = req.reply();
            p.seq = req.seq.wrapping_add(1).wrapping_add(out.len() as u16);
            p.offset = u32::try_from(offset).unwrap_or(u32::MAX);
            p.data = data;
            out.push(p);
            offset += n;
            sent += n;
            if offset >= s.size || sent >= BURST_BYTES {
                break;
            }
        }
        if let Some(last) = out.last_mut() {
            last.burst_complete = true;
        }
        Ok(out)
    }

    fn write(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let s = self.session_of(req)?;
        if !s.write || !matches!(s.source, Source::Disk(_)) {
            return Err(errno(libc::EBADF));
        }
        let size = s.size;
        let end = u64::from(req.offset) + req.data.len() as u64;
        if end > MAX_FILE_BYTES {
            return Err(errno(libc::EFBIG));
        }
        let grow = end.saturating_sub(size);
        if grow > 0 {
            self.room(grow, 0)?;
        }
        let s = self.session_of(req)?;
        let Source::Disk(f) = &mut s.source else {
            return Err(errno(libc::EBADF));
        };
        f.seek(SeekFrom::Start(u64::from(req.offset)))
            .map_err(|e| FtpError::io(&e))?;
        f.write_all(&req.data).map_err(|e| FtpError::io(&e))?;
        s.size = s.size.max(end);
        Ok(Payload {
            data: (req.data.len() as u32).to_le_bytes().to_vec(),
            ..req.reply()
        })
    }

    fn remove_file(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let path = self.writable_entry(req)?;
        let meta = std::fs::symlink_metadata(&path).map_err(|_| FtpError::FileNotFound)?;
        if meta.is_dir() {
            return Err(errno(libc::EISDIR));
        }
        // a link is removed itself, never what it points to
        std::fs::remove_file(&path).map_err(|e| FtpError::io(&e))?;
        Ok(req.reply())
    }

    fn create_dir(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let path = self.writable_entry(req)?;
        if std::fs::symlink_metadata(&path).is_ok() {
            return Err(FtpError::FileExists);
        }
        self.room(0, 1)?;
        std::fs::create_dir(&path).map_err(|e| FtpError::io(&e))?;
        Ok(req.reply())
    }

    fn remove_dir(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let comps = components(req.path_bytes())?;
        let path = self.sandbox.entry(&comps)?;
        let meta = std::fs::symlink_metadata(&path).map_err(|_| FtpError::FileNotFound)?;
        if !meta.is_dir() {
            return Err(errno(libc::ENOTDIR));
        }
        std::fs::remove_dir(&path).map_err(|e| FtpError::io(&e))?;
        Ok(req.reply())
    }

    fn truncate(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let comps = components(req.path_bytes())?;
        self.writable(&comps)?;
        let path = self.sandbox.resolve(&comps)?;
        if !path.is_file() {
            return Err(errno(libc::EISDIR));
        }
        if u64::from(req.offset) > MAX_FILE_BYTES {
            return Err(errno(libc::EFBIG));
        }
        let now = std::fs::metadata(&path).map_or(0, |m| m.len());
        let grow = u64::from(req.offset).saturating_sub(now);
        if grow > 0 {
            self.room(grow, 0)?;
        }
        let f = OpenOptions::new()
            .write(true)
            .custom_flags(libc::O_NOFOLLOW)
            .open(&path)
            .map_err(|e| FtpError::io(&e))?;
        f.set_len(u64::from(req.offset))
            .map_err(|e| FtpError::io(&e))?;
        Ok(req.reply())
    }

    fn rename(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let mut parts = req.data.split(|&b| b == 0);
        let from = parts.next().unwrap_or(&[]);
        let to = parts.next().unwrap_or(&[]);
        if from.is_empty() || to.is_empty() {
            return Err(errno(libc::EINVAL));
        }
        let (from, to) = (components(from)?, components(to)?);
        self.writable(&from)?;
        self.writable(&to)?;
        let (a, b) = (self.sandbox.entry(&from)?, self.sandbox.entry(&to)?);
        if std::fs::symlink_metadata(&a).is_err() {
            return Err(FtpError::FileNotFound);
        }
        std::fs::rename(&a, &b).map_err(|e| FtpError::io(&e))?;
        Ok(req.reply())
    }

    fn crc(&mut self, req: &Payload) -> Result<Payload, FtpError> {
        let comps = components(req.path_bytes())?;
        let crc = match self.mem(&comps) {
            Some(bytes) => crc32_part(&bytes, 0),
            None => {
                let path = self.sandbox.resolve(&comps)?;
                if !path.is_file() {
                    return Err(errno(libc::EISDIR));
                }
                let mut f = File::open(&path).map_err(|e| FtpError::io(&e))?;
                let mut crc = 0;
                let mut buf = vec![0u8; 64 * 1024];
                loop {
                    let n = f.read(&mut buf).map_err(|e| FtpError::io(&e))?;
                    let Some(chunk) = buf.get(..n) else { break };
                    if n == 0 {
                        break;
                    }
                    crc = crc32_part(chunk, crc);
                }
                crc
            }
        };
        Ok(Payload {
            data: crc.to_le_bytes().to_vec(),
            ..req.reply()
        })
    }
}
