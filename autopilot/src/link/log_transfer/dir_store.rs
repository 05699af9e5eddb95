//! A vehicle's logs on disk, laid out as PX4 SITL lays out its `log` folder:
//! `<root>/<YYYY-MM-DD>/<HH_MM_SS>.ulg`, the UTC date and time the log began.

use super::store::{LogFile, LogStore};
use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::time::UNIX_EPOCH;

/// Where a log begun at `unix_s` (UTC seconds since 1970) goes below `root`: PX4's
/// `<date>/<time>.ulg`, with `_<n>` after the time when a log of that second exists.
pub fn log_path(root: &Path, unix_s: u64) -> PathBuf {
    let days = unix_s / 86_400;
    let secs = unix_s % 86_400;
    let (y, m, d) = civil_from_days(days as i64);
    let dir = root.join(format!("{y:04}-{m:02}-{d:02}"));
    let time = format!("{:02}_{:02}_{:02}", secs / 3600, secs / 60 % 60, secs % 60);
    let mut path = dir.join(format!("{time}.ulg"));
    let mut n = 1;
    while path.exists() {
        path = dir.join(format!("{time}_{n}.ulg"));
        n += 1;
    }
    path
}

/// The proleptic Gregorian (year, month, day) of a count of days since 1970-01-01
/// (Howard Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    let y = yoe + era * 400 + i64::from(m <= 2);
    (y, m, d)
}

/// The logs below one vehicle's log folder (none while it does not exist).
#[derive(Debug)]
pub struct DirStore {
    root: PathBuf,
    /// The file last read, kept open across the chunks of a download.
    open: Option<(String, File)>,
}

impl DirStore {
    /// The store of the folder `root`.
    pub fn new(root: PathBuf) -> Self {
        DirStore { root, open: None }
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The date folders, sorted (their names sort as their dates).
    fn days(&self) -> Vec<PathBuf> {
        let Ok(rd) = std::fs::read_dir(&self.root) else {
            return Vec::new();
        };
        let mut v: Vec<PathBuf> = rd
            .flatten()
            .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
            .map(|e| e.path())
            .collect();
        v.sort();
        v
    }
}

impl LogStore for DirStore {
    fn list(&mut self) -> Vec<LogFile> {
        let mut out = Vec::new();
        for day in self.days() {
            let Ok(rd) = std::fs::read_dir(&day) else {
                continue;
            };
            let mut files: Vec<(PathBuf, std::fs::Metadata)> = rd
                .flatten()
                .filter(|e| e.path().extension().is_some_and(|x| x == "ulg"))
                .filter_map(|e| Some((e.path(), e.metadata().ok()?)))
                .filter(|(_, m)| m.is_file())
                .collect();
            files.sort_by(|a, b| a.0.cmp(&b.0));
            for (path, meta) in files {
                let time_utc = meta
                    .modified()
                    .ok()
                    .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
                    .map_or(0, |d| u32::try_from(d.as_secs()).unwrap_or(u32::MAX));
                out.push(LogFile {
                    key: path.to_string_lossy().into_owned(),
                    size: u32::try_from(meta.len()).unwrap_or(u32::MAX),
                    time_utc,
                });
            }
        }
        out
    }

    fn read(&mut self, log: &LogFile, offset: u32, buf: &mut [u8]) -> usize {
        if self.open.as_ref().is_none_or(|(k, _)| *k != log.key) {
            self.open = File::open(&log.key).ok().map(|f| (log.key.clone(), f));
        }
        let Some((_, file)) = &self.open else {
            return 0;
        };
        let mut got = 0;
        while got < buf.len() {
            let Some(rest) = buf.get_mut(got..) else {
                break;
            };
            match file.read_at(rest, u64::from(offset) + got as u64) {
                Ok(0) | Err(_) => break,
                Ok(n) => got += n,
            }
        }
        got
    }

    fn erase_all(&mut self) {
        self.open = None;
        for day in self.days() {
            if let Ok(rd) = std::fs::read_dir(&day) {
                for e in rd.flatten() {
                    if e.path().extension().is_some_and(|x| x == "ulg") {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
            }
            // a folder still holding other files stays
            let _ = std::fs::remove_dir(&day);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_utc_civil_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(59), (1970, 3, 1));
        // 2024-02-29, a leap day, and 2026-12-25
        assert_eq!(civil_from_days(19_782), (2024, 2, 29));
        assert_eq!(civil_from_days(20_812), (2026, 12, 25));
    }

    #[test]
    fn logs_go_where_px4_puts_them_and_list_oldest_first() {
        let root = std::env::temp_dir().join(format!("x4-dir-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let t = 20_812 * 86_400 + 5 * 3600 + 30 * 60 + 7;
        let a = log_path(&root, t);
        assert_eq!(a, root.join("2026-12-25").join("05_30_07.ulg"));
        std::fs::create_dir_all(a.parent().unwrap()).unwrap();
        std::fs::write(&a, b"ULog first").unwrap();
        let b = log_path(&root, t);
        assert_eq!(b, root.join("2026-12-25").join("05_30_07_1.ulg"));
        std::fs::write(&b, b"second").unwrap();
        let c = log_path(&root, t + 86_400);
        std::fs::create_dir_all(c.parent().unwrap()).unwrap();
        std::fs::write(&c, b"third day").unwrap();
        let mut store = DirStore::new(root.clone());
        let list = store.list();
        assert_eq!(list.len(), 3);
        assert_eq!(list[0].size, 10);
        assert_eq!(list[1].size, 6);
        assert!(list[2].key.contains("2026-12-26"));
        let mut buf = [0u8; 8];
        assert_eq!(store.read(&list[0], 5, &mut buf), 5);
        assert_eq!(&buf[..5], b"first");
        assert_eq!(store.read(&list[0], 500, &mut buf), 0);
        store.erase_all();
        assert!(store.list().is_empty());
        let _ = std::fs::remove_dir_all(&root);
    }
}
