//! The atomic write every output file goes through: the bytes go to a temporary file beside
//! the target (`.<name>.<pid>.<n>.tmp`, unique to the process and the write), which is
//! flushed, synced and then renamed onto the target, so the file at the target is written
//! whole or not at all. A write that fails, or an [`AtomicFile`] dropped before
//! [`AtomicFile::commit`], removes its temporary file. The folder must exist.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A failed atomic write: the file that could not be written (the target: its temporary
/// file is an implementation detail, and removed), at which step, and the I/O cause (a
/// full disk, a permission; shown in the message, not chained, so it prints once).
#[derive(Debug, thiserror::Error)]
#[error("cannot write {} ({action}): {cause}", path.display())]
pub struct WriteError {
    /// "creating its temporary file", "writing" or "renaming it into place".
    pub action: &'static str,
    pub path: PathBuf,
    pub cause: std::io::Error,
}

fn fail<'a>(
    action: &'static str,
    path: &'a Path,
) -> impl FnOnce(std::io::Error) -> WriteError + 'a {
    move |cause| WriteError {
        action,
        path: path.to_path_buf(),
        cause,
    }
}

const CREATE: &str = "creating its temporary file";
const WRITE: &str = "writing";
const RENAME: &str = "renaming it into place";

/// A fresh temporary name beside `path`: `DIR/.<name>.<pid>.<n>.tmp`, `n` counting the
/// process's writes (so two writers of one file never share a temporary file).
pub fn tmp_path(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = std::ffi::OsString::from(".");
    name.push(path.file_name().unwrap_or_default());
    name.push(format!(".{}.{}.tmp", std::process::id(), n));
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.join(name),
        _ => PathBuf::from(name),
    }
}

/// A file being written atomically: write into it (it is buffered), then [`commit`]
/// (`AtomicFile::commit`) to move it into place; dropped uncommitted, it leaves nothing.
pub struct AtomicFile {
    out: Option<BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
}

impl AtomicFile {
    /// Open the temporary file for `path`. Errors: a path without a file name, and a
    /// temporary file that cannot be created (a missing folder, say).
    pub fn create(path: &Path) -> Result<AtomicFile, WriteError> {
        if path.file_name().is_none() {
            return Err(WriteError {
                action: CREATE,
                path: path.to_path_buf(),
                cause: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "path has no file name",
                ),
            });
        }
        let tmp = tmp_path(path);
        let file = File::create(&tmp).map_err(fail(CREATE, path))?;
        Ok(AtomicFile {
            out: Some(BufWriter::new(file)),
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// Flush, sync and rename onto the target.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let Some(out) = self.out.take() else {
            unreachable!("an AtomicFile is committed once");
        };
        let file = out
            .into_inner()
            .map_err(|e| fail(WRITE, &self.path)(e.into_error()))?;
        file.sync_all().map_err(fail(WRITE, &self.path))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(fail(RENAME, &self.path))?;
        // Renamed: nothing left to remove.
        self.tmp = PathBuf::new();
        Ok(())
    }

    /// A write into this file that failed, as the error naming the target.
    pub fn write_failed(&self, cause: std::io::Error) -> WriteError {
        fail(WRITE, &self.path)(cause)
    }

    fn out(&mut self) -> &mut BufWriter<File> {
        self.out.as_mut().expect("an uncommitted AtomicFile")
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.out().write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out().flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        drop(self.out.take());
        if !self.tmp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Remove the temporaries in `dir` left by writers that were killed (SIGKILL leaves no
/// chance to clean up): `.<name>.<pid>.<n>.tmp` whose process is gone. A live writer's are
/// kept (another process may be writing there), and so is everything where process ids
/// cannot be told (no `/proc`). The number removed.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return Ok(0);
    }
    let mut removed = 0;
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
            continue;
        };
        let mut parts = stem.rsplitn(3, '.');
        let (_, pid) = (parts.next(), parts.next());
        let Some(pid) = pid.and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != std::process::id() && !proc.join(pid.to_string()).exists() {
            std::fs::remove_file(e.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(fail(WRITE, path))?;
    f.commit()
}
