//! Quoting input in error messages: a short, escaped excerpt, never the input itself.
//!
//! A file read as the wrong type (a line of `/etc/passwd` named as an `.obj`) must not have
//! its contents echoed by "… is not a number". Every reader quotes what it could not read
//! through [`excerpt`]: at most [`MAX_CHARS`] characters between double quotes, `…` after
//! a cut, and every character that is not printable (control characters, format characters
//! such as bidirectional overrides, `"` and `\`) written as its Rust escape (`\n`, `\u{202e}`).
//! Bytes that are not UTF-8 ([`excerpt_bytes`]) become `\xNN`.

/// Most characters of the input an excerpt shows.
pub const MAX_CHARS: usize = 32;

/// `s` quoted for an error message: `"…"`, at most [`MAX_CHARS`] characters of it, escaped.
pub fn excerpt(s: &str) -> String {
    excerpt_bytes(s.as_bytes())
}

/// Bytes quoted as [`excerpt`] does; each byte of invalid UTF-8 shows as `\xNN` (and counts
/// as one character).
pub fn excerpt_bytes(b: &[u8]) -> String {
    let mut out = String::with_capacity(b.len().min(MAX_CHARS) + 8);
    out.push('"');
    let mut shown = 0;
    let mut cut = false;
    'chunks: for chunk in b.utf8_chunks() {
        for c in chunk.valid().chars() {
            if shown == MAX_CHARS {
                cut = true;
                break 'chunks;
            }
            out.extend(c.escape_debug());
            shown += 1;
        }
        for byte in chunk.invalid() {
            if shown == MAX_CHARS {
                cut = true;
                break 'chunks;
            }
            out.push_str(&format!("\\x{byte:02x}"));
            shown += 1;
        }
    }
    if cut {
        out.push('…');
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_quoted_and_escaped() {
        assert_eq!(excerpt("abc"), "\"abc\"");
        assert_eq!(excerpt(""), "\"\"");
        let line = "root:x:0:0:root:/root:/bin/bash-and-a-secret-tail";
        let e = excerpt(line);
        assert_eq!(e, "\"root:x:0:0:root:/root:/bin/bash-…\"");
        assert!(!e.contains("secret"));
        assert_eq!(excerpt("a\"b\\c\n\u{1b}[2J\u{202e}"), "\"a\\\"b\\\\c\\n\\u{1b}[2J\\u{202e}\"");
        assert_eq!(excerpt(&"é".repeat(40)).chars().filter(|&c| c == 'é').count(), MAX_CHARS);
    }

    #[test]
    fn byte_excerpts_escape_invalid_utf8() {
        assert_eq!(excerpt_bytes(b"ab\xffc"), "\"ab\\xffc\"");
        assert_eq!(excerpt_bytes(b"x\x00y"), "\"x\\0y\"");
        let long = [b'z'; 100];
        assert_eq!(excerpt_bytes(&long), format!("\"{}…\"", "z".repeat(MAX_CHARS)));
        let bad = [0xffu8; 100];
        assert_eq!(excerpt_bytes(&bad), format!("\"{}…\"", "\\xff".repeat(MAX_CHARS)));
        assert_eq!(excerpt_bytes(&[0xff; MAX_CHARS]), format!("\"{}\"", "\\xff".repeat(MAX_CHARS)));
        assert_eq!(excerpt_bytes("é".repeat(MAX_CHARS).as_bytes()), excerpt(&"é".repeat(MAX_CHARS)));
    }
}
