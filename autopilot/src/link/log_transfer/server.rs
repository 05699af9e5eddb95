//! The log server of one link: PX4's answers to the log requests, without sockets.
//!
//! As PX4: a list request takes a snapshot of the logs (their ids and sizes hold until the
//! next list request); data for a log is only served after a list; a request for an id
//! not in the snapshot is dropped; an offset at or past the end gets one LOG_DATA with
//! count 0; a count past the end is cut at the end; a new request replaces the one being
//! served; LOG_REQUEST_END stops everything; LOG_ERASE deletes every log (PX4 does not
//! ask whether the vehicle is armed: a log being written loses its file too).

use super::CHUNK;
use super::store::{LogFile, LogStore};

/// A log request off the link.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogRequest {
    /// LOG_REQUEST_LIST: entries `start..=end` (0..=0xFFFF for all).
    List {
        /// First id.
        start: u16,
        /// Last id.
        end: u16,
    },
    /// LOG_REQUEST_DATA: `count` bytes of log `id` from `ofs`.
    Data {
        /// Log id.
        id: u16,
        /// Offset, bytes.
        ofs: u32,
        /// Bytes wanted.
        count: u32,
    },
    /// LOG_REQUEST_END: stop sending.
    End,
    /// LOG_ERASE: delete every log.
    Erase,
}

/// A reply for the link to send.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LogReply {
    /// LOG_ENTRY.
    Entry {
        /// Log id.
        id: u16,
        /// Logs in the list.
        num_logs: u16,
        /// The last id of this listing.
        last_log_num: u16,
        /// UTC seconds since 1970 (0: unknown).
        time_utc: u32,
        /// Bytes.
        size: u32,
    },
    /// LOG_DATA.
    Data {
        /// Log id.
        id: u16,
        /// Offset of the first byte.
        ofs: u32,
        /// Bytes of `data` that are the log's.
        count: u8,
        /// The bytes, zero after `count`.
        data: [u8; CHUNK],
    },
}

/// What is being sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Sending {
    Idle,
    Entries { next: u16, last: u16 },
    Data { id: u16, ofs: u32, remaining: u32 },
}

/// One link's log server over `S`.
pub struct LogServer<S> {
    store: S,
    /// The snapshot of the last list request.
    logs: Option<Vec<LogFile>>,
    sending: Sending,
}

impl<S: LogStore> LogServer<S> {
    /// A server with nothing listed yet.
    pub fn new(store: S) -> Self {
        LogServer {
            store,
            logs: None,
            sending: Sending::Idle,
        }
    }

    /// The store.
    pub fn store(&mut self) -> &mut S {
        &mut self.store
    }

    /// Whether replies are waiting to be polled.
    pub fn busy(&self) -> bool {
        self.sending != Sending::Idle
    }

    /// Takes one request; `Err` says why it was dropped (for a rate-limited STATUSTEXT:
    /// PX4 drops these silently).
    pub fn handle(&mut self, req: LogRequest) -> Result<(), String> {
        match req {
            LogRequest::List { start, end } => {
                // PX4 keeps its snapshot for a re-request of part of the list (a lost
                // entry); a request for more than it holds lists anew
                let count = self.logs.as_ref().map(Vec::len);
                if count.is_none_or(|n| usize::from(end.saturating_sub(start)) > n) {
                    self.logs = Some(self.store.list());
                }
                let n = self.count();
                let top = n.saturating_sub(1);
                self.sending = Sending::Entries {
                    next: start.min(top),
                    last: end.min(top),
                };
                Ok(())
            }
            LogRequest::Data { id, ofs, count } => {
                let Some(logs) = &self.logs else {
                    return Err("Log data requested before the log list".into());
                };
                let Some(log) = logs.get(usize::from(id)) else {
                    return Err(format!("Log {id} does not exist ({} logs)", logs.len()));
                };
                let remaining = log.size.saturating_sub(ofs).min(count);
                self.sending = Sending::Data { id, ofs, remaining };
                Ok(())
            }
            LogRequest::End => {
                self.logs = None;
                self.sending = Sending::Idle;
                Ok(())
            }
            LogRequest::Erase => {
                self.logs = None;
                self.sending = Sending::Idle;
                self.store.erase_all();
                Ok(())
            }
        }
    }

    /// Logs in the snapshot, as LOG_ENTRY counts them.
    fn count(&self) -> u16 {
        self.logs
            .as_ref()
            .map_or(0, |l| u16::try_from(l.len()).unwrap_or(u16::MAX))
    }

    /// Up to `budget` replies of what is being sent.
    pub fn poll(&mut self, budget: usize) -> Vec<LogReply> {
        let mut out = Vec::new();
        while out.len() < budget {
            match self.sending {
                Sending::Idle => break,
                Sending::Entries { next, last } => {
                    let num_logs = self.count();
                    let log = self.logs.as_ref().and_then(|l| l.get(usize::from(next)));
                    out.push(LogReply::Entry {
                        id: next,
                        num_logs,
                        last_log_num: last,
                        time_utc: log.map_or(0, |l| l.time_utc),
                        size: log.map_or(0, |l| l.size),
                    });
                    // a start past the end lists the one entry it was clamped to
                    self.sending = if next >= last {
                        Sending::Idle
                    } else {
                        Sending::Entries {
                            next: next + 1,
                            last,
                        }
                    };
                }
                Sending::Data { id, ofs, remaining } => {
                    let mut data = [0u8; CHUNK];
                    let want = remaining.min(CHUNK as u32) as usize;
                    let log = self
                        .logs
                        .as_ref()
                        .and_then(|l| l.get(usize::from(id)))
                        .cloned();
                    let read = match (&log, data.get_mut(..want)) {
                        (Some(log), Some(buf)) => self.store.read(log, ofs, buf).min(want),
                        _ => 0,
                    };
                    out.push(LogReply::Data {
                        id,
                        ofs,
                        count: read as u8,
                        data,
                    });
                    let remaining = remaining - read as u32;
                    self.sending = if read < CHUNK || remaining == 0 {
                        Sending::Idle
                    } else {
                        Sending::Data {
                            id,
                            ofs: ofs + read as u32,
                            remaining,
                        }
                    };
                }
            }
        }
        out
    }
}
