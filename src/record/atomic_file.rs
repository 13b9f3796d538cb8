//! A file written under a temporary name in its target directory and renamed into place only
//! when complete, so a reader of the target name sees either the previous complete file or
//! the new complete one — never a half-written, interrupted or interleaved one.
//!
//! The temporary file is tempfile's ([`tempfile::Builder`]: `.<name>.<random>.tmp`, created
//! exclusively, so two processes recording the same name never write the same bytes; the last
//! rename wins, whole) and [`tempfile::TempPath::persist`] renames it; a temporary path that
//! is neither committed nor discarded is removed when dropped.
//!
//! Only a regular file (or a name that does not exist yet) is ever replaced (issue 39 item 2):
//! a target that is a character or block device or a FIFO (`/dev/null`, `/dev/stdout`, a
//! named pipe) is written as a stream, in place, and never renamed over; a directory, a
//! socket or anything else is refused. A symbolic link is followed: the file it names is
//! replaced and the link kept.

use std::fs::File;
use std::io;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use tempfile::TempPath;

/// A file being written: a temporary file until [`AtomicFile::commit`] renames it to `target`,
/// or (a device, a FIFO) the target itself.
#[derive(Debug)]
pub struct AtomicFile {
    pub target: PathBuf,
    /// The temporary file; `None` for a stream target and once committed or discarded.
    tmp: Option<TempPath>,
}

/// What a target name is now.
enum Target {
    /// A regular file or nothing yet: replaced by a rename, at this path (links resolved).
    Replace(PathBuf),
    /// A device or a FIFO: written in place.
    Stream,
}

/// Writes `bytes` to `path` whole: through a temporary file renamed into place (a reader sees
/// the previous file or the new one), or as a stream into a device or a FIFO.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::io::Write;
    let (mut f, mut atomic) = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    sync(&f)?;
    drop(f);
    atomic.commit()
}

/// `sync_data`, except that a file that cannot be synchronised (a FIFO, `/dev/null`: EINVAL)
/// is not an error.
pub(crate) fn sync(f: &File) -> io::Result<()> {
    match f.sync_data() {
        Err(e) if e.raw_os_error() == Some(libc::EINVAL) => Ok(()),
        r => r,
    }
}

fn classify(target: &Path) -> io::Result<Target> {
    match std::fs::metadata(target) {
        Ok(md) => {
            let t = md.file_type();
            if t.is_file() {
                // Through any links: the file they name is replaced, the links kept.
                Ok(Target::Replace(
                    std::fs::canonicalize(target).unwrap_or_else(|_| target.to_path_buf()),
                ))
            } else if t.is_char_device() || t.is_block_device() || t.is_fifo() {
                Ok(Target::Stream)
            } else if t.is_dir() {
                Err(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "is a directory, not a file",
                ))
            } else {
                Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    "is not a regular file, a device or a FIFO (refused: it is never replaced)",
                ))
            }
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            // A dangling link would be replaced by the rename: refuse it rather than guess.
            if std::fs::symlink_metadata(target).is_ok() {
                return Err(io::Error::new(
                    io::ErrorKind::NotFound,
                    "is a symbolic link to nothing (dangling, or a loop)",
                ));
            }
            Ok(Target::Replace(target.to_path_buf()))
        }
        Err(e) => Err(e),
    }
}

impl AtomicFile {
    /// Creates the temporary file beside `target` (whose directory must exist), or opens
    /// `target` itself when it is a device or a FIFO.
    pub fn create(target: &Path) -> io::Result<(File, AtomicFile)> {
        match classify(target)? {
            Target::Stream => {
                let file = std::fs::OpenOptions::new().write(true).open(target)?;
                Ok((
                    file,
                    AtomicFile {
                        target: target.to_path_buf(),
                        tmp: None,
                    },
                ))
            }
            Target::Replace(resolved) => {
                let dir = match resolved.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                let name = resolved
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "recording".into());
                let (file, tmp) = tempfile::Builder::new()
                    .prefix(&format!(".{name}."))
                    .suffix(".tmp")
                    .tempfile_in(dir)?
                    .into_parts();
                Ok((
                    file,
                    AtomicFile {
                        target: resolved,
                        tmp: Some(tmp),
                    },
                ))
            }
        }
    }

    /// [`AtomicFile::create`] for a recording, whose name the bench makes (`DIR/NAME.mcap`): a
    /// device or a FIFO of that name is refused rather than written into (a FIFO nobody reads
    /// would block the run).
    pub fn create_regular(target: &Path) -> io::Result<(File, AtomicFile)> {
        if let Target::Stream = classify(target)? {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "is a device or a FIFO, not a regular file: a recording is never written into one (nor renamed over it)",
            ));
        }
        Self::create(target)
    }

    /// The temporary file's path (`None` when writing a stream, or once done).
    #[cfg(test)]
    pub fn tmp(&self) -> Option<&Path> {
        self.tmp.as_deref()
    }

    /// Changes the name the file is renamed to when committed (an interrupted recording goes
    /// beside the complete one of its name, not over it).
    pub fn retarget(&mut self, target: &Path) {
        self.target = target.to_path_buf();
    }

    /// Renames the finished temporary file to the target (replacing a previous regular file:
    /// the target is checked again, so a device or FIFO created meanwhile is not replaced).
    pub fn commit(&mut self) -> io::Result<()> {
        let Some(tmp) = self.tmp.take() else {
            return Ok(());
        };
        match classify(&self.target) {
            Ok(Target::Replace(resolved)) => tmp.persist(resolved).map_err(|e| e.error),
            Ok(Target::Stream) => Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "became a device or a FIFO while being written: not replaced",
            )),
            Err(e) => Err(e),
        }
    }

    /// Removes the temporary file; the target (a previous recording) is left as it was.
    pub fn discard(&mut self) {
        if let Some(tmp) = self.tmp.take() {
            let _ = tmp.close();
        }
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
        let tmp = a.tmp().unwrap().to_path_buf();
        assert!(tmp.exists());
        drop(a);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
    }

    #[test]
    fn a_link_is_kept_and_its_file_replaced() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real.json");
        std::fs::write(&real, b"old").unwrap();
        let link = d.path().join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let (mut f, mut a) = AtomicFile::create(&link).unwrap();
        f.write_all(b"new").unwrap();
        a.commit().unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
    }

    #[test]
    fn a_device_is_written_in_place_and_a_directory_refused() {
        let (mut f, mut a) = AtomicFile::create(Path::new("/dev/null")).unwrap();
        f.write_all(b"x").unwrap();
        a.commit().unwrap();
        assert!(std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device());
        let d = tempfile::tempdir().unwrap();
        assert!(AtomicFile::create(d.path()).is_err());
    }
}
