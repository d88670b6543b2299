//! Reading a user's file within bounds: only a regular file (not `/dev/zero`, a FIFO, a
//! socket or a folder: reading those never ends, blocks, or fails late), no larger than a
//! limit for its kind, and the limit enforced while reading too (a file that grows, or a
//! `/proc` file that reports size 0), so a hostile path cannot make a reader allocate
//! without bound. Errors are `std::io::Error`s whose message says what was refused; the
//! readers wrap them with the file's name.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Largest scene XML file (a scene or an included file; 10⁶ shapes written out take about
/// 100 MB).
pub const MAX_XML_BYTES: u64 = 256 << 20;
/// Largest mesh file (OBJ, PLY, `.serialized`): 32-bit vertex indices bound a mesh anyway.
pub const MAX_MESH_BYTES: u64 = 4 << 30;
/// Largest spectrum file (two columns of text).
pub const MAX_SPECTRUM_BYTES: u64 = 16 << 20;
/// Largest image file (texture or reference image).
pub const MAX_IMAGE_BYTES: u64 = 4 << 30;

fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

fn refuse(kind: io::ErrorKind, msg: String) -> io::Error {
    io::Error::new(kind, msg)
}

fn size_text(n: u64) -> String {
    match n {
        n if n >= 1 << 30 => format!("{} GiB", n >> 30),
        n if n >= 1 << 20 => format!("{} MiB", n >> 20),
        n => format!("{n} bytes"),
    }
}

/// The bytes of the regular file `path`, at most `limit` of them (else an error).
pub fn read_bounded(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    // stat before opening: opening a FIFO for reading would block until a writer comes
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(io::ErrorKind::InvalidInput, format!("{} (refusing to read it: only regular files are read)", kind_of(meta.file_type()))));
    }
    let file = File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(refuse(io::ErrorKind::InvalidInput, format!("{} (refusing to read it: only regular files are read)", kind_of(meta.file_type()))));
    }
    let too_large = |n: String| refuse(io::ErrorKind::InvalidData, format!("{n}: larger than the {} a file of this kind may have", size_text(limit)));
    if meta.len() > limit {
        return Err(too_large(format!("{} bytes", meta.len())));
    }
    let mut buf = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(too_large(format!("more than {limit} bytes")));
    }
    Ok(buf)
}

/// [`read_bounded`] for text: the file must be UTF-8 (the error gives the line of the first
/// invalid byte).
pub fn read_text_bounded(path: &Path, limit: u64) -> io::Result<String> {
    let bytes = read_bounded(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = 1 + e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
        refuse(io::ErrorKind::InvalidData, format!("not UTF-8 text (an invalid byte on line {line})"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_fifos_and_folders_are_refused_before_reading() {
        let e = read_bounded(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(e.to_string().contains("a character device"), "{e}");
        let dir = std::env::temp_dir();
        let e = read_bounded(&dir, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("a folder"), "{e}");
        #[cfg(target_os = "linux")]
        {
            let fifo = dir.join(format!("montelux-fifo-{}", std::process::id()));
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            let e = read_bounded(&fifo, 1 << 20).unwrap_err();
            std::fs::remove_file(&fifo).unwrap();
            assert!(e.to_string().contains("a FIFO"), "{e}");
        }
    }

    #[test]
    fn files_over_the_limit_are_refused() {
        let p = std::env::temp_dir().join(format!("montelux-bounded-{}", std::process::id()));
        std::fs::write(&p, vec![b'x'; 1000]).unwrap();
        assert_eq!(read_bounded(&p, 1000).unwrap().len(), 1000);
        let e = read_bounded(&p, 999).unwrap_err();
        assert!(e.to_string().contains("larger than the 999 bytes"), "{e}");
        std::fs::write(&p, b"ok\n\xff").unwrap();
        let e = read_text_bounded(&p, 1000).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        std::fs::remove_file(&p).unwrap();
        // /proc files report size 0 but have contents: the limit holds while reading
        #[cfg(target_os = "linux")]
        {
            let e = read_bounded(Path::new("/proc/self/maps"), 8).unwrap_err();
            assert!(e.to_string().contains("larger than"), "{e}");
        }
    }
}
