//! Interrupting the commands that load and render scenes (`render`, `info`): the first Ctrl-C
//! (or SIGTERM, SIGHUP: `timeout`, a closed terminal) stops what is running at its next
//! check — a scene load ends with an "interrupted" error (the loader polls the flag every few
//! thousand elements or mesh records: `montelux::scene::load_options`), a render stops
//! after its current pass and writes what it has —; the second exits at once, writing
//! nothing. Either way the exit status is 130, as shells report SIGINT.

use std::fmt;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use indicatif::ProgressBar;

use montelux::scene::{load_file_with, Interrupt, LoadOptions, Scene};

/// Exit status after Ctrl-C, SIGTERM or SIGHUP.
pub(crate) const EXIT_CANCELLED: i32 = 130;

/// Set by the first interrupt; polled by the loader and by the render's progress callback.
pub(crate) static CANCEL: AtomicBool = AtomicBool::new(false);
/// A scene is being loaded (what the first interrupt stops, for its message).
static LOADING: AtomicBool = AtomicBool::new(false);

/// The error of a command stopped by an interrupt: `main_with_args` exits with
/// [`EXIT_CANCELLED`] for it.
#[derive(Debug)]
pub(crate) struct Interrupted(pub String);

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Install the handler (once a process; `bar` is the progress bar its messages go around).
pub(crate) fn install(bar: ProgressBar) {
    CANCEL.store(false, Ordering::SeqCst);
    let handler_bar = bar.clone();
    let installed = ctrlc::set_handler(move || {
        let bar = &handler_bar;
        let loading = LOADING.load(Ordering::SeqCst);
        if CANCEL.swap(true, Ordering::SeqCst) {
            bar.abandon();
            eprintln!("montelux: interrupted again; {}", if loading { "quitting" } else { "no image written" });
            std::process::exit(EXIT_CANCELLED);
        }
        if loading {
            bar.suspend(|| eprintln!("montelux: interrupted; stopping the scene load (interrupt again to quit at once)"));
        } else {
            bar.suspend(|| eprintln!("montelux: interrupted; stopping after this pass to write the image (interrupt again to quit without it)"));
        }
    });
    if let Err(e) = installed {
        bar.suspend(|| eprintln!("montelux: warning: Ctrl-C will not stop the command cleanly: {e}"));
    }
}

/// Load the scene file (or the built-in Cornell box), stopping at the first interrupt.
pub(crate) fn load_scene(path: Option<&Path>, params: &[(String, String)]) -> Result<Scene> {
    let Some(path) = path else {
        return Scene::cornell_box_with(params).context("the built-in Cornell box");
    };
    LOADING.store(true, Ordering::SeqCst);
    let loaded = load_file_with(path, &LoadOptions { params, interrupt: Interrupt::flag(&CANCEL) });
    LOADING.store(false, Ordering::SeqCst);
    match loaded {
        Ok(scene) => Ok(scene),
        Err(e) if e.is_interrupted() => Err(Interrupted(e.to_string()).into()),
        Err(e) => Err(e.into()),
    }
}
