//! Atomic file writes: the bytes go to a temporary file beside the target, created
//! exclusively by `tempfile` (`.<name>.tmp-<pid>-<random>`, with the permissions a new file
//! gets from the umask, as `File::create` gives), which is flushed, fsynced and then moved
//! over the target (`TempPath::persist`, a rename). rename(2) within one directory is
//! atomic, so a reader sees the old file or the new one, never a part. On any error the
//! temporary is removed (dropping a `TempPath` deletes its file) and the target is
//! untouched. A set of files written together (an EXR and its PNG) is prepared in full first
//! and renamed only when every one of them is ready, so a failure leaves all the old files;
//! a process killed between the renames is the only way to mix old and new. A process
//! killed mid-write leaves a hidden `.tmp-` file behind, never a truncated target; the pid
//! in its name lets the next write of that target remove such leftovers of processes no
//! longer running.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use tempfile::TempPath;

use super::raster::ImageError;

/// A new, exclusively created temporary file beside `path` (removed when dropped).
fn temp_file(path: &Path) -> Result<tempfile::NamedTempFile, ImageError> {
    let name = path.file_name().ok_or_else(|| ImageError::unsupported(path, "the path names no file"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(name);
    prefix.push(format!(".tmp-{}-", std::process::id()));
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // the mode File::create asks for: the umask applies, as to any new file
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir).map_err(|e| ImageError::io(path, without_temp_path(e)))
}

/// tempfile's error less the " at path …" it adds: the message names the target already,
/// and the temporary's random name would only puzzle (kept whole if the form differs).
fn without_temp_path(e: std::io::Error) -> std::io::Error {
    let text = e.to_string();
    match text.rfind(" at path ") {
        Some(i) if e.get_ref().is_some() => std::io::Error::new(e.kind(), &text[..i]),
        _ => e,
    }
}

/// A file written in full to its temporary, waiting to be renamed over its target. Dropped
/// without `commit`, it removes the temporary.
pub(crate) struct Pending {
    tmp: TempPath,
    path: PathBuf,
}

impl Pending {
    /// Move the temporary over the target.
    pub(crate) fn commit(self) -> Result<(), ImageError> {
        self.tmp.persist(&self.path).map_err(|e| ImageError::io(&self.path, e.error))?;
        sync_dir(&self.path);
        Ok(())
    }
}

/// Check, before any work, that `path` can be written: not a directory, in an existing
/// directory where a file can be created (a temporary is made and removed).
pub(crate) fn check_writable(path: &Path) -> Result<(), ImageError> {
    if path.is_dir() {
        return Err(ImageError::unsupported(path, "the path is a directory"));
    }
    temp_file(path)?.close().map_err(|e| ImageError::io(path, without_temp_path(e)))
}

/// Write through `fill` into a temporary file beside `path`, flushed and fsynced, not yet
/// renamed. `fill` returns an error already naming `path`.
pub(crate) fn prepare(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), ImageError>) -> Result<Pending, ImageError> {
    if path.is_dir() {
        return Err(ImageError::unsupported(path, "the path is a directory"));
    }
    remove_stale_temporaries(path);
    let (file, tmp) = temp_file(path)?.into_parts();
    let pending = Pending { tmp, path: path.to_path_buf() };
    let mut w = BufWriter::new(file);
    fill(&mut w)?;
    let file = w.into_inner().map_err(|e| ImageError::io(path, e.into_error()))?;
    file.sync_all().map_err(|e| ImageError::io(path, e))?;
    Ok(pending)
}

/// Write through `fill` into a temporary file, then move it to `path`.
#[cfg(test)]
pub(crate) fn write_with(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), ImageError>) -> Result<(), ImageError> {
    prepare(path, fill)?.commit()
}

/// Remove `.<name>.tmp-<pid>-<random>` files beside `path` left by processes that no longer run
/// (a kill -9 mid-write). Only where a process's liveness can be told (Linux: /proc).
fn remove_stale_temporaries(path: &Path) {
    #[cfg(target_os = "linux")]
    {
        let (Some(name), dir) = (path.file_name(), path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))) else { return };
        let prefix = format!(".{}.tmp-", name.to_string_lossy());
        let Ok(entries) = std::fs::read_dir(dir) else { return };
        for e in entries.flatten() {
            let file = e.file_name();
            let Some(rest) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else { continue };
            let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else { continue };
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = path;
}

/// `bytes` in a temporary beside `path`, ready to be renamed over it.
pub(crate) fn prepare_bytes(path: &Path, bytes: &[u8]) -> Result<Pending, ImageError> {
    prepare(path, |w| w.write_all(bytes).map_err(|e| ImageError::io(path, e)))
}

/// Make the rename durable (best effort: not every platform can open a directory).
fn sync_dir(path: &Path) {
    #[cfg(unix)]
    if let Some(dir) = path.parent() {
        let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}
