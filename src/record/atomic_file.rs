//! A file written under a temporary name in its target directory and renamed into place only
//! when complete, so a reader of the target name sees either the previous complete file or
//! the new complete one — never a half-written, interrupted or interleaved one.
//!
//! The temporary name is unique per process and file (`.<name>.<pid>.<n>.tmp`), so two
//! processes recording the same name never write the same bytes: each writes its own
//! temporary file and the last rename wins, whole.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file being written: `tmp` until [`AtomicFile::commit`] renames it to `target`.
#[derive(Debug)]
pub struct AtomicFile {
    pub target: PathBuf,
    pub tmp: PathBuf,
    done: bool,
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

impl AtomicFile {
    /// Creates the temporary file beside `target` (whose directory must exist).
    pub fn create(target: &Path) -> std::io::Result<(File, AtomicFile)> {
        let dir = target.parent().unwrap_or(Path::new("."));
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "recording".into());
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        Ok((
            file,
            AtomicFile {
                target: target.to_path_buf(),
                tmp,
                done: false,
            },
        ))
    }

    /// Changes the name the file is renamed to when committed (an interrupted recording goes
    /// beside the complete one of its name, not over it).
    pub fn retarget(&mut self, target: &Path) {
        self.target = target.to_path_buf();
    }

    /// Renames the finished temporary file to the target (replacing any previous file).
    pub fn commit(&mut self) -> std::io::Result<()> {
        if self.done {
            return Ok(());
        }
        self.done = true;
        std::fs::rename(&self.tmp, &self.target).inspect_err(|_| {
            let _ = std::fs::remove_file(&self.tmp);
        })
    }

    /// Removes the temporary file; the target (a previous recording) is left as it was.
    pub fn discard(&mut self) {
        if !self.done {
            self.done = true;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Drop for AtomicFile {
    /// A file neither committed nor discarded is incomplete: it never replaces the target.
    fn drop(&mut self) {
        self.discard();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn the_target_changes_only_on_commit() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("a.mcap");
        std::fs::write(&target, b"old").unwrap();
        let (mut f, mut a) = AtomicFile::create(&target).unwrap();
        f.write_all(b"new").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        a.commit().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        let (mut f, a) = AtomicFile::create(&target).unwrap();
        f.write_all(b"half").unwrap();
        let tmp = a.tmp.clone();
        drop(a);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }
}
