//! The one rule for test data outside the repository: the shared validation set
//! `../shared/scenes/` (Mitsuba 3 scenes and references, beside the project root).
//!
//! * Present: the test uses it.
//! * Absent, in a plain clone: the test is skipped — it returns early, and the skip is
//!   recorded (one line per test in the file named by `MONTELUX_SKIP_LOG`, which
//!   `scripts/test.sh` sets and counts, so the run ends with one visible line saying how many
//!   tests were skipped and why). Never a silent pass.
//! * Absent while `MONTELUX_REQUIRE_SHARED` is set (CI sets it): the test fails, naming the
//!   folder, so nothing is skipped where the data must exist.
//!
//! `MONTELUX_SHARED_SCENES` overrides the folder's location.

use std::io::Write;
use std::panic::Location;
use std::path::PathBuf;

/// Where the shared validation set is looked for.
pub fn shared_root() -> PathBuf {
    match std::env::var_os("MONTELUX_SHARED_SCENES") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/scenes")),
    }
}

/// True when CI asks for the shared data to be present (`MONTELUX_REQUIRE_SHARED` set to
/// anything but "" or "0").
pub fn shared_required() -> bool {
    std::env::var("MONTELUX_REQUIRE_SHARED").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// `rel` inside the shared validation set, or None (the test skips) when it is absent in a
/// plain clone. Panics when it is absent and required.
#[track_caller]
pub fn shared(rel: &str) -> Option<PathBuf> {
    let path = shared_root().join(rel);
    if path.exists() {
        return Some(path);
    }
    let caller = Location::caller();
    if shared_required() {
        panic!("{} is required (MONTELUX_REQUIRE_SHARED is set) but absent (test at {}:{})", path.display(), caller.file(), caller.line());
    }
    record_skip(&format!("{}:{}: skipped, needs {}", caller.file(), caller.line(), path.display()));
    None
}

/// The shared validation set itself (see `shared`).
#[track_caller]
pub fn shared_scenes() -> Option<PathBuf> {
    shared("")
}

fn record_skip(line: &str) {
    eprintln!("{line}");
    if let Some(log) = std::env::var_os("MONTELUX_SKIP_LOG").filter(|p| !p.is_empty()) {
        if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(log) {
            let _ = writeln!(f, "{line}");
        }
    }
}
