//! What the log server needs of the place logs are kept: a list, reads, erasing.

/// One log as the list shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogFile {
    /// Where the store finds it (a path below its folder, a name in memory).
    pub key: String,
    /// Bytes, as big as it was when listed.
    pub size: u32,
    /// When it was last written, UTC seconds since 1970 (PX4: the file's modification
    /// time).
    pub time_utc: u32,
}

/// The logs of one vehicle.
pub trait LogStore {
    /// Every log, oldest first: its index in this list is its LOG_ENTRY id.
    fn list(&mut self) -> Vec<LogFile>;
    /// Reads the bytes of `log` from `offset` into `buf`: how many were read (fewer at
    /// its end, none past it or when it cannot be read).
    fn read(&mut self, log: &LogFile, offset: u32, buf: &mut [u8]) -> usize;
    /// Deletes every log.
    fn erase_all(&mut self);
}

/// Logs held in memory (the tests, and a host that keeps no files).
#[derive(Debug, Clone, Default)]
pub struct MemStore {
    /// Each log's name, bytes and time, oldest first.
    pub logs: Vec<(String, Vec<u8>, u32)>,
}

impl LogStore for MemStore {
    fn list(&mut self) -> Vec<LogFile> {
        self.logs
            .iter()
            .map(|(key, bytes, time_utc)| LogFile {
                key: key.clone(),
                size: u32::try_from(bytes.len()).unwrap_or(u32::MAX),
                time_utc: *time_utc,
            })
            .collect()
    }

    fn read(&mut self, log: &LogFile, offset: u32, buf: &mut [u8]) -> usize {
        let Some((_, bytes, _)) = self.logs.iter().find(|(k, _, _)| *k == log.key) else {
            return 0;
        };
        let from = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(bytes.len());
        let src = bytes.get(from..).unwrap_or_default();
        let n = src.len().min(buf.len());
        if let (Some(dst), Some(src)) = (buf.get_mut(..n), src.get(..n)) {
            dst.copy_from_slice(src);
        }
        n
    }

    fn erase_all(&mut self) {
        self.logs.clear();
    }
}
