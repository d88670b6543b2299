//! Atomic file writes: the bytes go to a temporary file beside the target
//! (`.<name>.tmp-<pid>-<counter>`, created exclusively), which is flushed, fsynced and then
//! renamed over the target. rename(2) within one directory is atomic, so a reader sees the
//! old file or the new one, never a part. On any error the temporary is removed and the
//! target is untouched. A process killed mid-write can leave a hidden `.tmp-` file behind,
//! never a truncated target.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::ImageError;

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn temp_path(path: &Path) -> Result<PathBuf, ImageError> {
    let name = path
        .file_name()
        .ok_or_else(|| ImageError::unsupported(path, "the path names no file"))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp = std::ffi::OsString::from(".");
    tmp.push(name);
    tmp.push(format!(".tmp-{}-{n}", std::process::id()));
    Ok(dir.join(tmp))
}

/// Write through `fill` into a temporary file, then move it to `path`. `fill` returns an
/// error already naming `path`.
pub(crate) fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> Result<(), ImageError>,
) -> Result<(), ImageError> {
    if path.is_dir() {
        return Err(ImageError::unsupported(path, "the path is a directory"));
    }
    let tmp = temp_path(path)?;
    let file = OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| ImageError::io(path, e))?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| ImageError::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| ImageError::io(path, e))?;
        drop(file);
        std::fs::rename(&tmp, path).map_err(|e| ImageError::io(path, e))
    })();
    match result {
        Ok(()) => {
            sync_dir(path);
            Ok(())
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Write `bytes` atomically to `path`.
pub(crate) fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    write_with(path, |w| w.write_all(bytes).map_err(|e| ImageError::io(path, e)))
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
