//! Files the vehicle serves from memory under PX4's paths (the component metadata below
//! `/etc/extras`): read-only, listed beside the sandbox's own files, never on disk.

use std::sync::Arc;

/// A set of read-only files, each named by its path below the root (`etc/extras/x.json`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemFiles {
    files: Vec<(String, Arc<[u8]>)>,
}

impl MemFiles {
    /// No files.
    pub fn new() -> Self {
        MemFiles::default()
    }

    /// Adds (or replaces) the file at `path` (leading `/` optional).
    pub fn insert(&mut self, path: &str, bytes: Vec<u8>) {
        let path = path.trim_start_matches('/').to_string();
        self.files.retain(|(p, _)| *p != path);
        self.files.push((path, bytes.into()));
    }

    /// The file at the path of `comps`.
    pub fn get(&self, comps: &[&[u8]]) -> Option<Arc<[u8]>> {
        let want = comps.join(&b'/');
        self.files
            .iter()
            .find(|(p, _)| p.as_bytes() == want.as_slice())
            .map(|(_, b)| b.clone())
    }

    /// What folder `comps` holds of these files: (name, Some(size)) for a file, (name,
    /// None) for a folder; empty when none lies below it.
    pub fn children(&self, comps: &[&[u8]]) -> Vec<(Vec<u8>, Option<u64>)> {
        let mut out: Vec<(Vec<u8>, Option<u64>)> = Vec::new();
        for (p, bytes) in &self.files {
            let parts: Vec<&[u8]> = p.as_bytes().split(|&b| b == b'/').collect();
            if parts.len() <= comps.len() || parts.get(..comps.len()) != Some(comps) {
                continue;
            }
            let Some(name) = parts.get(comps.len()) else {
                continue;
            };
            let entry = if parts.len() == comps.len() + 1 {
                (name.to_vec(), Some(bytes.len() as u64))
            } else {
                (name.to_vec(), None)
            };
            if !out.iter().any(|(n, _)| *n == entry.0) {
                out.push(entry);
            }
        }
        out
    }
}
