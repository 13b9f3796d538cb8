//! Reading input files with a size limit, so that no file (`/dev/zero`, a huge or growing file)
//! can exhaust memory and none (a FIFO) can block: every file the bench reads (scenario, URDF,
//! points file, study and shard files) goes through [`read_text`], mesh files through
//! [`regular_file`].
//!
//! | input | limit |
//! |---|---|
//! | scenario file | [`MAX_SCENARIO_BYTES`] (1 MiB) |
//! | URDF file | [`MAX_URDF_BYTES`] (16 MiB) |
//! | study / shard file (`merge`) | [`MAX_STUDY_BYTES`] (128 MiB) |
//! | points file | 16 MiB and 20 000 points |

use std::io::Read;
use std::path::Path;

/// Largest scenario file, bytes (1 MiB).
pub(crate) const MAX_SCENARIO_BYTES: u64 = 1 << 20;
/// Largest URDF file, bytes (16 MiB).
pub(crate) const MAX_URDF_BYTES: u64 = 16 << 20;
/// Largest study or shard file, bytes (128 MiB): `merge` holds a file parsed, about 8 times
/// its size (a 445 MB file took 3.5 GB): at most about 1 GB. A study of more points per file
/// runs as more shards (`--shard K/N`); a Monte Carlo point of three controllers takes about
/// 3 KB, some 40 000 points per file.
pub(crate) const MAX_STUDY_BYTES: u64 = 128 << 20;

/// Why `path` cannot be read: a missing file, a link to nothing or a loop of links (which the
/// standard library reports as "not found" or ELOOP), or the system's reason.
pub(crate) fn not_readable(path: &Path, e: &std::io::Error) -> String {
    let link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if e.raw_os_error() == Some(libc::ELOOP) || (link && e.kind() == std::io::ErrorKind::NotFound) {
        return "cannot read: it is a symbolic link that leads nowhere (a loop of links, or a link to a file that does not exist)".to_string();
    }
    match e.kind() {
        std::io::ErrorKind::NotFound => "cannot read: the file does not exist".to_string(),
        _ => format!("cannot read: {e}"),
    }
}

/// What a path that is not a regular file is, for "'x' {what}": missing, a link that leads
/// nowhere (a loop or a dangling link: `exists()` says false for both), a directory, or other.
pub(crate) fn not_a_file(path: &Path) -> &'static str {
    let link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if !path.exists() {
        if link {
            "is a symbolic link that leads nowhere (a loop of links, or a link to a file that does not exist)"
        } else {
            "does not exist"
        }
    } else if path.is_dir() {
        "is a directory, not a file"
    } else {
        "is not a regular file"
    }
}

/// Whether `path` (symbolic links followed) is a regular file of at most `limit` bytes, so
/// that reading it neither blocks (a FIFO) nor runs without end (`/dev/zero`); the error is a
/// sentence as [`read_text`]'s.
pub(crate) fn regular_file(path: &Path, limit: u64) -> Result<u64, String> {
    let meta = std::fs::metadata(path).map_err(|e| not_readable(path, &e))?;
    if !meta.is_file() {
        return Err("cannot read: it is not a regular file (a directory, device or FIFO)".into());
    }
    if meta.len() > limit {
        return Err(format!(
            "is {} bytes, larger than the limit of {limit} bytes",
            meta.len()
        ));
    }
    Ok(meta.len())
}

/// Reads the UTF-8 text of `path`, refusing directories, devices and anything longer than
/// `limit` bytes (without reading more than `limit + 1` bytes). The error is one sentence
/// without the file name (callers prefix it with the file and field), starting "cannot read"
/// or "is ... bytes".
pub(crate) fn read_text(path: &Path, limit: u64) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| not_readable(path, &e))?;
    if meta.is_dir() {
        return Err("cannot read: it is a directory, not a file".into());
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() || t.is_block_device() || t.is_socket() {
            return Err("cannot read: it is a device or socket, not a file".into());
        }
        // Opening a FIFO blocks until a writer comes, maybe never.
        if t.is_fifo() {
            return Err("cannot read: it is a FIFO (named pipe), not a file".into());
        }
    }
    if meta.is_file() && meta.len() > limit {
        return Err(format!(
            "is {} bytes, larger than the limit of {limit} bytes",
            meta.len()
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!("is larger than the limit of {limit} bytes"));
    }
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_devices_directories_and_large_files() {
        assert!(read_text(Path::new("/dev/zero"), 100)
            .unwrap_err()
            .contains("device"));
        assert!(read_text(Path::new("/"), 100)
            .unwrap_err()
            .contains("directory"));
        assert!(regular_file(Path::new("/dev/urandom"), 100).is_err());
        assert!(read_text(Path::new("/no/such/file"), 100)
            .unwrap_err()
            .contains("does not exist"));
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("big.toml");
        std::fs::write(&f, vec![b'a'; 101]).unwrap();
        assert!(read_text(&f, 100).unwrap_err().contains("limit of 100"));
        assert_eq!(read_text(&f, 101).unwrap().len(), 101);
    }
}
