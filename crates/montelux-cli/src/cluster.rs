//! `montelux render --scheduler ADDRESS`: a render whose passes run on a Dask cluster. The
//! cluster is reached through the Python package (`pip install montelux[distributed]`),
//! whose `montelux` command registers a [`ClusterHook`] before running this command line;
//! the Rust binary alone has none and says so.

use std::sync::OnceLock;

use montelux::render::spans::PassRunner;
use montelux::scene::Scene;

/// What a hook is given: the scheduler's address, the scene (and its `-D` values; whether
/// it is the built-in Cornell box) and the render's request as text (RenderRequest::to_text).
pub struct ClusterRender<'a> {
    pub address: &'a str,
    pub scene: &'a Scene,
    pub params: &'a [(String, String)],
    pub builtin: bool,
    pub request: String,
}

/// Makes the pass runner of a cluster render, or says why it cannot.
pub type ClusterHook = dyn Fn(&ClusterRender) -> Result<Box<dyn PassRunner>, String> + Send + Sync;

static HOOK: OnceLock<Box<ClusterHook>> = OnceLock::new();

/// Register the hook (the Python package does, once).
pub fn set_hook(hook: Box<ClusterHook>) {
    let _ = HOOK.set(hook);
}

/// The pass runner for `--scheduler`.
pub fn runner(render: &ClusterRender) -> anyhow::Result<Box<dyn PassRunner>> {
    let Some(hook) = HOOK.get() else {
        anyhow::bail!(
            "--scheduler {}: rendering on a Dask cluster goes through the Python package: `pip install montelux[distributed]`, then run the `montelux` command it installs",
            render.address
        );
    };
    hook(render).map_err(|e| anyhow::anyhow!("--scheduler {}: {e}", render.address))
}
