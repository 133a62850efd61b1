//! Files a run writes: each to a temporary name beside it and renamed into place, so a crash
//! never leaves half a file under the real name.

use super::run::{io, ReplayError};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Makes `dir` ready to be written: new, empty, or an earlier output of ours, known by its
/// `marker` file, whose `replaced` entries (files or directories) are removed first. Anything
/// else is refused as bad input; `what` says what the directory should have been.
pub fn reuse_output_dir(
    dir: &Path,
    marker: &str,
    what: &str,
    replaced: &[&str],
) -> Result<(), ReplayError> {
    if dir.exists() {
        if !dir.is_dir() {
            return Err(ReplayError::Input(format!(
                "{}: is a file, not {what}",
                dir.display()
            )));
        }
        let empty = std::fs::read_dir(dir).map_err(io(dir))?.next().is_none();
        if !empty && !dir.join(marker).exists() {
            return Err(ReplayError::Input(format!(
                "{}: exists and is not {what} (no {marker}); not writing into it",
                dir.display()
            )));
        }
        for entry in replaced {
            let p = dir.join(entry);
            if p.is_dir() {
                std::fs::remove_dir_all(&p).map_err(io(&p))?;
            } else if p.exists() {
                std::fs::remove_file(&p).map_err(io(&p))?;
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(io(dir))
}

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
    write_atomic_with(path, |file| file.write_all(bytes))
}

/// Like `write_atomic`, with `fill` writing the contents: when it fails, the temporary file is
/// removed and whatever was at `path` is left as it was.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let tmp = temporary_name(path);
    let written = std::fs::File::create(&tmp).and_then(|mut file| {
        fill(&mut file)?;
        file.sync_all()
    });
    match written.and_then(|()| std::fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(dir: &Path) -> String {
        match reuse_output_dir(dir, "run.json", "an airfar run directory", &["snapshots"]) {
            Err(ReplayError::Input(why)) => why,
            other => panic!(
                "{}: expected a refusal as bad input, got {other:?}",
                dir.display()
            ),
        }
    }

    #[test]
    fn a_file_or_a_directory_of_other_things_is_refused_and_left_as_it_was() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("notes.txt");
        std::fs::write(&file, "mine").unwrap();
        assert!(refusal(&file).ends_with("notes.txt: is a file, not an airfar run directory"));
        let foreign = tmp.path().join("photos");
        std::fs::create_dir_all(foreign.join("snapshots")).unwrap();
        assert!(refusal(&foreign).contains("(no run.json); not writing into it"));
        assert!(foreign.join("snapshots").is_dir());
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    }

    #[test]
    fn an_earlier_output_loses_what_is_replaced_and_keeps_the_rest() {
        let tmp = tempfile::tempdir().unwrap();
        let run = tmp.path().join("run");
        let reuse = || reuse_output_dir(&run, "run.json", "a run", &["snapshots"]).unwrap();
        reuse();
        assert!(run.is_dir());
        std::fs::write(run.join("run.json"), "{}").unwrap();
        std::fs::create_dir_all(run.join("snapshots/old")).unwrap();
        std::fs::write(run.join("mine.txt"), "kept").unwrap();
        reuse();
        assert!(!run.join("snapshots").exists());
        assert!(run.join("mine.txt").is_file() && run.join("run.json").is_file());
    }
}
