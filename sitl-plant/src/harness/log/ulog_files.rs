//! Every vehicle's ULog file of a run: records gathered into chunks on the stepping
//! thread, written by a thread of their own.
//!
//! A ULog record is the row's numbers as they are, so encoding it costs no more than a
//! copy (≈ 10 ns, `log_row` bench). What costs is getting 300 vehicles' records into 300
//! files, and the kernel's copy into the page cache (≈ 0.6 ns a byte on this machine, as
//! much as a fifth of the simulation when every step of 300 vehicles is logged):
//!
//! - the stepping thread encodes each record, in the order rows come, into one chunk: one
//!   sequential stream of stores, where one buffer per file would be 300 streams into
//!   memory that is not in the cache;
//! - a full chunk (≈ 4 MB) goes to the writer thread, which gathers each file's records
//!   into one buffer (in its cache) and writes it with one call, on the other core. (A
//!   `writev` of the records straight out of the chunk costs the kernel ≈ 0.3 µs a record
//!   more than the copy: more than twice the whole write);
//! - chunks come back for reuse, and at most [`IN_FLIGHT`] are out, so memory stays
//!   bounded and a writer that falls behind holds the stepping back instead of piling rows
//!   up. The first write error stops the writer and is reported by a later
//!   [`UlogFiles::write`] or by [`UlogFiles::finish`], naming the file.

use super::{Row, ulog};
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Bytes of records per chunk (a dozen steps of 1,000 vehicles: a dozen records per
/// `write` call).
const CHUNK_BYTES: usize = 4 << 20;

/// Chunks handed to the writer and not yet back.
const IN_FLIGHT: usize = 3;

/// Records of every vehicle in the order they came, and whose each is.
struct Chunk {
    bytes: Vec<u8>,
    /// `owners[i]`: the vehicle of the record at `bytes[i * RECORD_BYTES..]`.
    owners: Vec<u32>,
}

impl Chunk {
    fn new() -> Self {
        Chunk {
            bytes: Vec::with_capacity(CHUNK_BYTES + ulog::RECORD_BYTES),
            owners: Vec::with_capacity(CHUNK_BYTES / ulog::RECORD_BYTES + 1),
        }
    }

    fn is_empty(&self) -> bool {
        self.owners.is_empty()
    }

    fn clear(&mut self) {
        self.bytes.clear();
        self.owners.clear();
    }
}

/// Every vehicle's ULog log of one run.
pub struct UlogFiles {
    chunk: Chunk,
    vehicles: usize,
    to_writer: Option<SyncSender<Chunk>>,
    recycled: Receiver<Chunk>,
    writer: Option<JoinHandle<io::Result<()>>>,
}

impl UlogFiles {
    /// Creates one file per path (vehicle `i` logs to `paths[i]`); the writer thread
    /// starts each with its definitions.
    pub fn create(paths: &[PathBuf]) -> io::Result<Self> {
        let mut files = Vec::with_capacity(paths.len());
        for path in paths {
            let file = File::create(path).map_err(|e| named(path, e))?;
            files.push((file, path.clone()));
        }
        let (to_writer, chunks) = sync_channel(IN_FLIGHT - 1);
        let (give_back, recycled) = sync_channel(IN_FLIGHT);
        let writer = std::thread::Builder::new()
            .name("ulog-writer".into())
            .spawn(move || serve(files, chunks, give_back))?;
        Ok(UlogFiles {
            chunk: Chunk::new(),
            vehicles: paths.len(),
            to_writer: Some(to_writer),
            recycled,
            writer: Some(writer),
        })
    }

    /// Appends `row` to vehicle `vehicle`'s log.
    pub fn write(&mut self, vehicle: usize, row: &Row) -> io::Result<()> {
        let Some(owner) = u32::try_from(vehicle)
            .ok()
            .filter(|_| vehicle < self.vehicles)
        else {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "vehicle {vehicle} has no ULog file (the run has {})",
                    self.vehicles
                ),
            ));
        };
        self.chunk.owners.push(owner);
        ulog::append_row(&mut self.chunk.bytes, row);
        if self.chunk.bytes.len() >= CHUNK_BYTES {
            self.hand_over()?;
        }
        Ok(())
    }

    fn hand_over(&mut self) -> io::Result<()> {
        let next = self.recycled.try_recv().unwrap_or_else(|_| Chunk::new());
        let full = std::mem::replace(&mut self.chunk, next);
        let sent = self
            .to_writer
            .as_ref()
            .is_some_and(|tx| tx.send(full).is_ok());
        match sent {
            true => Ok(()),
            // the writer stopped on an error: collect it
            false => Err(self.stop().err().unwrap_or_else(gone)),
        }
    }

    /// Writes every row written so far and reports the first error writing any file.
    pub fn finish(mut self) -> io::Result<()> {
        if !self.chunk.is_empty() {
            self.hand_over()?;
        }
        self.stop()
    }

    /// Closes the writer's queue and waits for its outcome.
    fn stop(&mut self) -> io::Result<()> {
        self.to_writer = None;
        match self.writer.take() {
            Some(handle) => handle.join().unwrap_or_else(|_| Err(gone())),
            None => Ok(()),
        }
    }
}

impl Drop for UlogFiles {
    /// Like a `BufWriter`, logs dropped without [`UlogFiles::finish`] are still written
    /// out (errors then only go to the log as a warning).
    fn drop(&mut self) {
        if !self.chunk.is_empty()
            && self.to_writer.is_some()
            && let Err(e) = self.hand_over()
        {
            tracing::warn!("ULog records lost when the logs were dropped: {e}");
        }
        if let Err(e) = self.stop() {
            tracing::warn!("ULog logs dropped unfinished: {e}");
        }
    }
}

/// The writer thread: the definitions, then each chunk's records to their files and the
/// chunk back for reuse; stops at the first error.
fn serve(
    mut files: Vec<(File, PathBuf)>,
    chunks: Receiver<Chunk>,
    give_back: SyncSender<Chunk>,
) -> io::Result<()> {
    let preamble = ulog::definitions();
    for (file, path) in &mut files {
        file.write_all(&preamble).map_err(|e| named(path, e))?;
    }
    let (mut gathered, mut ends) = (Vec::new(), vec![0usize; files.len()]);
    for mut chunk in chunks {
        gather(&chunk, &mut gathered, &mut ends);
        let mut start = 0;
        for ((file, path), &end) in files.iter_mut().zip(&ends) {
            if end > start {
                file.write_all(&gathered[start..end])
                    .map_err(|e| named(path, e))?;
            }
            start = end;
        }
        chunk.clear();
        if give_back.try_send(chunk).is_err() {
            // the pool is full or the logger gone: this chunk is freed instead of reused
        }
    }
    for (file, path) in &mut files {
        file.flush().map_err(|e| named(path, e))?;
    }
    Ok(())
}

/// Sorts `chunk`'s records by vehicle, keeping each vehicle's in order (a counting sort):
/// vehicle `v`'s records are then `gathered[ends[v - 1]..ends[v]]` (from 0 for the first).
fn gather(chunk: &Chunk, gathered: &mut Vec<u8>, ends: &mut [usize]) {
    const R: usize = ulog::RECORD_BYTES;
    ends.fill(0);
    for &v in &chunk.owners {
        ends[v as usize] += R;
    }
    let mut next = 0;
    for end in ends.iter_mut() {
        (next, *end) = (next + *end, next); // *end: where vehicle v's records start, for now
    }
    gathered.resize(chunk.bytes.len(), 0);
    for (record, &v) in chunk.bytes.chunks_exact(R).zip(&chunk.owners) {
        let at = &mut ends[v as usize];
        gathered[*at..*at + R].copy_from_slice(record);
        *at += R; // after the last record: where vehicle v's records end
    }
}

fn named(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

fn gone() -> io::Error {
    io::Error::other("the ULog writer thread has stopped")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::log::COLUMNS;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("x4-ulog-{}-{tag}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Rows of interleaved vehicles land in their own files, in order, each record whole,
    /// across several chunks and a partial one.
    #[test]
    fn rows_land_in_their_vehicles_files_in_order() {
        let d = dir("order");
        let paths: Vec<_> = (0..3).map(|i| d.join(format!("v{i}.ulg"))).collect();
        let mut logs = UlogFiles::create(&paths).unwrap();
        let steps = CHUNK_BYTES / ulog::RECORD_BYTES + 17; // three chunks and a part
        for k in 0..steps {
            for v in 0..3 {
                let mut row = [0.0; COLUMNS.len()];
                row[0] = k as f64 * 1e-3;
                row[1] = v as f64 + k as f64 * 1e-6;
                logs.write(v, &row).unwrap();
            }
        }
        logs.finish().unwrap();
        let head = ulog::definitions().len();
        for (v, p) in paths.iter().enumerate() {
            let bytes = std::fs::read(p).unwrap();
            assert_eq!(bytes.len(), head + steps * ulog::RECORD_BYTES);
            for (k, rec) in bytes[head..].chunks_exact(ulog::RECORD_BYTES).enumerate() {
                let t = u64::from_le_bytes(rec[5..13].try_into().unwrap());
                let x = f32::from_le_bytes(rec[13..17].try_into().unwrap());
                assert_eq!(t, k as u64 * 1000);
                assert_eq!(x, (v as f64 + k as f64 * 1e-6) as f32);
            }
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A full disk is an error naming the file, from a later write or from `finish`,
    /// never a silent short log.
    #[test]
    fn a_full_disk_is_reported_with_the_file() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            return;
        }
        let mut logs = UlogFiles::create(&[full.to_owned()]).unwrap();
        let row = [1.0; COLUMNS.len()];
        let mut error = None;
        for _ in 0..4 * CHUNK_BYTES / ulog::RECORD_BYTES {
            if let Err(e) = logs.write(0, &row) {
                error = Some(e);
                break;
            }
        }
        let e = error.unwrap_or_else(|| logs.finish().unwrap_err());
        assert!(e.to_string().contains("/dev/full"), "{e}");
        assert_eq!(e.kind(), io::ErrorKind::StorageFull, "{e}");
    }

    #[test]
    fn a_vehicle_without_a_file_is_an_error_not_a_panic() {
        let d = dir("index");
        let mut logs = UlogFiles::create(&[d.join("v0.ulg")]).unwrap();
        assert!(logs.write(1, &[0.0; COLUMNS.len()]).is_err());
        logs.finish().unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}
