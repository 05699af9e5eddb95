//! The thread behind [`super::CsvLog`]: rows are formatted and written off the stepping
//! thread, so logging every step of a swarm costs the simulation a copy of each row.
//!
//! One writer thread serves every log of the process, in the order rows were handed over,
//! through a bounded channel. Each log hands its rows over in batches; a batch is formatted
//! into one reused buffer and written with one `write` call. When the queue is full (text
//! costs more than a vehicle step: ≈ 1.2 µs to format a row, ≈ 0.7 µs in the kernel), the
//! logging thread formats that batch itself before queueing it, so the two share the work
//! instead of the stepping waiting idle, and memory stays bounded either way.

use super::Row;
use std::fs::File;
use std::io::{self, Write};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, OnceLock};

/// Rows per hand-over: 64 rows are about 50 KB of text, one `write` call.
pub(super) const BATCH: usize = 64;

/// Batches in flight before loggers wait for the writer (≈ 1.5 MB of rows).
const QUEUE: usize = 64;

/// One open log as the writer thread sees it: the file and the first error writing it.
#[derive(Debug)]
pub(super) struct Target {
    file: Mutex<File>,
    error: Mutex<Option<io::Error>>,
}

impl Target {
    /// A target writing to `file`.
    pub(super) fn new(file: File) -> Arc<Self> {
        Arc::new(Target {
            file: Mutex::new(file),
            error: Mutex::new(None),
        })
    }

    /// The first error met writing this log, if any (taken: reported once).
    pub(super) fn take_error(&self) -> Option<io::Error> {
        self.error.lock().ok()?.take()
    }

    fn failed(&self) -> bool {
        self.error.lock().map_or(true, |e| e.is_some())
    }

    fn fail(&self, e: io::Error) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
    }
}

enum Message {
    /// Rows to append to a log.
    Rows(Arc<Target>, Vec<Row>),
    /// Rows already formatted, to append to a log.
    Text(Arc<Target>, Vec<u8>),
    /// Everything before this is written: say so on the channel.
    Flush(Arc<Target>, SyncSender<()>),
}

/// The handle loggers send to.
pub(super) struct Writer {
    queue: SyncSender<Message>,
}

impl Writer {
    /// The process's writer, started on first use.
    pub(super) fn get() -> io::Result<&'static Writer> {
        static WRITER: OnceLock<Writer> = OnceLock::new();
        if let Some(w) = WRITER.get() {
            return Ok(w);
        }
        let (queue, rx) = sync_channel(QUEUE);
        std::thread::Builder::new()
            .name("csv-writer".into())
            .spawn(move || serve(rx))?;
        // Two first uses racing start two threads; the loser's thread ends with its queue.
        Ok(WRITER.get_or_init(|| Writer { queue }))
    }

    /// Hands `rows` of `target` to the writer; if its queue is full, formats them first
    /// with `text` (then waits for room).
    pub(super) fn send(
        &self,
        target: &Arc<Target>,
        rows: Vec<Row>,
        text: &mut RowText,
    ) -> io::Result<()> {
        let message = match self.queue.try_send(Message::Rows(target.clone(), rows)) {
            Ok(()) => return Ok(()),
            Err(TrySendError::Disconnected(_)) => return Err(gone()),
            Err(TrySendError::Full(Message::Rows(_, rows))) => {
                let mut line = Vec::with_capacity(rows.len() * super::COLUMNS.len() * 24);
                for row in &rows {
                    text.append(&mut line, row);
                }
                Message::Text(target.clone(), line)
            }
            Err(TrySendError::Full(other)) => other,
        };
        self.queue.send(message).map_err(|_| gone())
    }

    /// Waits until everything handed over for `target` is written.
    pub(super) fn flush(&self, target: &Arc<Target>) -> io::Result<()> {
        let (done, wait) = sync_channel(1);
        self.queue
            .send(Message::Flush(target.clone(), done))
            .map_err(|_| gone())?;
        wait.recv().map_err(|_| gone())
    }
}

fn gone() -> io::Error {
    io::Error::other("the CSV writer thread has stopped")
}

fn serve(rx: Receiver<Message>) {
    let mut line = Vec::with_capacity(BATCH * super::COLUMNS.len() * 24);
    let mut text = RowText::default();
    for message in rx {
        match message {
            Message::Rows(target, rows) => {
                line.clear();
                for row in &rows {
                    text.append(&mut line, row);
                }
                append(&target, &line);
            }
            Message::Text(target, formatted) => append(&target, &formatted),
            Message::Flush(target, done) => {
                if let Ok(mut f) = target.file.lock()
                    && let Err(e) = f.flush()
                {
                    target.fail(e);
                }
                if done.send(()).is_err() {
                    // the caller stopped waiting for the flush: no one to tell it is done
                }
            }
        }
    }
}

/// Writes `text` to `target`'s file unless an earlier write failed; keeps the first error.
fn append(target: &Target, text: &[u8]) {
    if target.failed() {
        return;
    }
    let written = match target.file.lock() {
        Ok(mut f) => f.write_all(text),
        Err(_) => Err(io::Error::other("a CSV log's file lock was poisoned")),
    };
    if let Err(e) = written {
        target.fail(e);
    }
}

/// Formats rows as CSV lines: each number in its shortest round-trip form, exactly as `ryu`
/// prints it, and `NaN` for anything not finite. Żmij (≈ 1.5× faster than ryu) gives the
/// same digits; only its positive exponents differ (`1e+16` where ryu writes `1e16`), and
/// only numbers of magnitude 10¹⁶ and more print an exponent that way, so the `+` is
/// looked for, and dropped, only there.
#[derive(Default)]
pub struct RowText {
    number: zmij::Buffer,
}

impl RowText {
    /// Appends `row` and its newline to `line`.
    pub fn append(&mut self, line: &mut Vec<u8>, row: &Row) {
        for (i, &x) in row.iter().enumerate() {
            if i > 0 {
                line.push(b',');
            }
            if !x.is_finite() {
                line.extend_from_slice(b"NaN");
                continue;
            }
            let s = self.number.format_finite(x).as_bytes();
            let plus = match x.abs() >= 1e15 {
                true => s.iter().position(|&c| c == b'+'),
                false => None,
            };
            match plus {
                Some(plus) => {
                    line.extend_from_slice(&s[..plus]);
                    line.extend_from_slice(&s[plus + 1..]);
                }
                None => line.extend_from_slice(s),
            }
        }
        line.push(b'\n');
    }
}
