//! Files a run writes: each to a temporary name beside it and renamed into place, so a crash
//! never leaves half a file under the real name.

use std::io::Write;
use std::path::{Path, PathBuf};

/// `path` with a hidden temporary name in the same directory (a rename across directories
/// would not be atomic).
pub fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.airfar-tmp"))
}

pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_name(path);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// A line-by-line file that appears under its name only when `finish` succeeds.
pub struct AtomicLines {
    path: PathBuf,
    tmp: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
}

impl AtomicLines {
    pub fn create(path: &Path) -> std::io::Result<AtomicLines> {
        let tmp = temporary_name(path);
        let out = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        Ok(AtomicLines {
            path: path.to_path_buf(),
            tmp,
            out,
        })
    }

    pub fn line(&mut self, text: &str) -> std::io::Result<()> {
        self.out.write_all(text.as_bytes())?;
        self.out.write_all(b"\n")
    }

    pub fn finish(self) -> std::io::Result<()> {
        let file = self.out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path)
    }
}
