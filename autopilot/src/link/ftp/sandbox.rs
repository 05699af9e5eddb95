//! One vehicle's FTP sandbox: every path a client names is read inside one folder, and
//! nothing outside it is ever opened, listed, written or removed.
//!
//! A path's leading `/` is the sandbox's root (as PX4 reads every path below its own root
//! folder), `.` and empty components are dropped, and `..` anywhere is refused. What is
//! left is resolved on disk with every symbolic link followed (`canonicalize`) and must
//! still lie inside the sandbox; an entry to be created, removed or renamed is checked
//! through its parent folder and is never followed itself, so a link pointing out of the
//! sandbox can neither be read through nor written through.

use super::payload::FtpError;
use std::ffi::OsStr;
use std::io;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};

/// The components of a client's path, `..` refused.
pub fn components(raw: &[u8]) -> Result<Vec<&OsStr>, FtpError> {
    let mut out = Vec::new();
    for c in raw.split(|&b| b == b'/') {
        match c {
            b"" | b"." => {}
            b".." => return Err(FtpError::FileProtected),
            c => out.push(OsStr::from_bytes(c)),
        }
    }
    Ok(out)
}

/// A folder that paths are resolved into.
#[derive(Debug, Clone)]
pub struct Sandbox {
    root: PathBuf,
}

fn not_found_or(e: &io::Error) -> FtpError {
    if e.kind() == io::ErrorKind::NotFound {
        FtpError::FileNotFound
    } else {
        FtpError::io(e)
    }
}

impl Sandbox {
    /// The sandbox in folder `root` (created when first needed).
    pub fn new(root: PathBuf) -> Self {
        Sandbox { root }
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The root, created if missing, with every link in its own path resolved.
    fn canonical_root(&self) -> Result<PathBuf, FtpError> {
        std::fs::create_dir_all(&self.root).map_err(|e| FtpError::io(&e))?;
        self.root.canonicalize().map_err(|e| FtpError::io(&e))
    }

    /// An existing file or folder named by `comps`, links followed, inside the sandbox.
    pub fn resolve(&self, comps: &[&OsStr]) -> Result<PathBuf, FtpError> {
        let root = self.canonical_root()?;
        let mut p = root.clone();
        p.extend(comps);
        let real = p.canonicalize().map_err(|e| not_found_or(&e))?;
        if real.starts_with(&root) {
            Ok(real)
        } else {
            Err(FtpError::FileProtected)
        }
    }

    /// The entry `comps` names, for creating, removing or renaming it: its parent folder
    /// resolved inside the sandbox, the entry itself not followed. The root itself is
    /// refused (it is not an entry of the sandbox).
    pub fn entry(&self, comps: &[&OsStr]) -> Result<PathBuf, FtpError> {
        let Some((last, parents)) = comps.split_last() else {
            return Err(FtpError::FileProtected);
        };
        let parent = self.resolve(parents)?;
        if !parent.is_dir() {
            return Err(FtpError::FileNotFound);
        }
        Ok(parent.join(last))
    }
}

/// Whether `p` is itself a symbolic link (not followed).
pub fn is_link(p: &Path) -> bool {
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink())
}
