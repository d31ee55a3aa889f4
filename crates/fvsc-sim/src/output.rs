//! Output files: checked before any work, written atomically.
//!
//! [`check_output`] refuses a path whose extension is not one of the writer's, whose directory
//! is missing (or is not a directory) or which names a directory, so a study fails before its
//! first run instead of after its last. [`write_atomic`] writes to a new file beside the target
//! (created exclusively: an existing file or symlink of that name is an error, never followed)
//! and renames it into place, so a writer killed mid-write leaves the previous file intact.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Result, SimError};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The directory `path` is written into (`.` for a bare file name).
fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Checks that `path` can be written by a writer of `extensions` (without the dot): its
/// extension is one of them, its directory exists and is a directory, and `path` is not a
/// directory. `field` names the argument in the error (`--out`, `path`).
pub fn check_output(path: &Path, extensions: &[&str], field: &str) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !extensions.contains(&ext) {
        return Err(SimError::spec(
            field,
            format!(
                "{}: the extension must be {} (got {:?})",
                path.display(),
                extensions
                    .iter()
                    .map(|e| format!(".{e}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                ext
            ),
        ));
    }
    let dir = directory_of(path);
    if !dir.is_dir() {
        return Err(SimError::spec(
            field,
            format!(
                "{}: the directory {} does not exist or is not a directory",
                path.display(),
                dir.display()
            ),
        ));
    }
    if path.is_dir() {
        return Err(SimError::spec(
            field,
            format!("{} is a directory", path.display()),
        ));
    }
    Ok(())
}

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A new, exclusively created file beside `path` (`.{name}.{pid}.{n}.tmp`), and its path.
fn temporary_beside(path: &Path) -> Result<(File, PathBuf)> {
    let dir = directory_of(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    for _ in 0..64 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{n}.tmp", std::process::id()));
        // create_new: O_CREAT | O_EXCL, which fails on any existing entry, symlinks included.
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io(&tmp)(e)),
        }
    }
    Err(SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other("no free temporary name beside it"),
    })
}

/// Writes `path` atomically: `fill` writes the content into a temporary file beside it, which
/// is flushed, synced and renamed over `path`. On any error the temporary file is removed and
/// `path` is left as it was.
pub fn write_atomic(path: &Path, fill: impl FnOnce(&mut File) -> Result<()>) -> Result<()> {
    let (mut file, tmp) = temporary_beside(path)?;
    let done = fill(&mut file)
        .and_then(|()| file.flush().map_err(io(&tmp)))
        .and_then(|()| file.sync_all().map_err(io(&tmp)));
    drop(file);
    let done = done.and_then(|()| std::fs::rename(&tmp, path).map_err(io(path)));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// Writes the bytes `data` to `path` atomically ([`write_atomic`]).
pub fn write_bytes_atomic(path: &Path, data: &[u8]) -> Result<()> {
    write_atomic(path, |f| f.write_all(data).map_err(io(path)))
}

/// `field` as one CSV field (RFC 4180): quoted, with inner quotes doubled, when it holds a
/// comma, a quote or a line break; as it is otherwise.
pub fn csv_field(field: &str) -> std::borrow::Cow<'_, str> {
    if field.contains([',', '"', '\n', '\r']) {
        std::borrow::Cow::Owned(format!("\"{}\"", field.replace('"', "\"\"")))
    } else {
        std::borrow::Cow::Borrowed(field)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_quote_what_needs_it() {
        assert_eq!(csv_field("pd"), "pd");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_field("l1\nl2"), "\"l1\nl2\"");
    }

    #[test]
    fn outputs_are_checked_and_written_whole() {
        let dir = std::env::temp_dir().join(format!("fvsc-output-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("r.csv");
        assert!(check_output(&target, &["csv"], "--out").is_ok());
        let e = check_output(&dir.join("r.txt"), &["csv", "json"], "--out").unwrap_err();
        assert!(e.to_string().contains(".csv, .json"), "{e}");
        let e = check_output(&dir.join("missing/r.csv"), &["csv"], "--out").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        write_bytes_atomic(&target, b"old").unwrap();
        let failed = write_atomic(&target, |f| {
            f.write_all(b"partial").unwrap();
            Err(SimError::spec("x", "fails mid-write"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1, "the temporary file is removed");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
