//! `montelux render --denoise`: Open Image Denoise on the rendered image, guided by its
//! albedo and normal films. The denoiser is reached through the Python package (`pip
//! install montelux[denoise]` brings `pyoidn`), whose `montelux` command registers a
//! [`DenoiseHook`] before running this command line; the Rust binary alone has none and
//! says so before rendering anything. The result is biased, and named so: the layer
//! `denoised_biased.*` of the EXR and `<stem>.denoised_biased.png`; the unbiased image and
//! its standard errors are written unchanged.

use std::sync::OnceLock;

use montelux::image::Image;

/// The EXR layer (and PNG suffix) of the denoised image.
pub const LAYER: &str = "denoised_biased";

/// What the denoiser returns: more channels of the image (`denoised_biased.R/G/B`, the
/// trust map's channels), each (height × width) values, and a line for the summary.
pub struct Denoised {
    pub channels: Vec<(String, Vec<f32>)>,
    pub summary: String,
}

/// Whether the denoiser can run, or why not.
pub type CheckFn = dyn Fn() -> Result<(), String> + Send + Sync;
/// The denoised channels of a rendered image, or why not.
pub type DenoiseFn = dyn Fn(&Image) -> Result<Denoised, String> + Send + Sync;

/// The hook: `check` says whether the denoiser can run (before the render), `denoise` runs
/// it on the rendered image (all its channels: R G B, stderr.*, albedo.*, normal.*, emission.*).
pub struct DenoiseHook {
    pub check: Box<CheckFn>,
    pub denoise: Box<DenoiseFn>,
}

static HOOK: OnceLock<DenoiseHook> = OnceLock::new();

/// Register the hook (the Python package does, once).
pub fn set_hook(hook: DenoiseHook) {
    let _ = HOOK.set(hook);
}

fn hook() -> anyhow::Result<&'static DenoiseHook> {
    HOOK.get().ok_or_else(|| {
        anyhow::anyhow!(
            "--denoise: the denoiser (Open Image Denoise) goes through the Python package: `pip install montelux[denoise]`, then run the `montelux` command it installs"
        )
    })
}

/// Whether `--denoise` can run, checked before the render.
pub fn check() -> anyhow::Result<()> {
    (hook()?.check)().map_err(|e| anyhow::anyhow!("--denoise: {e}"))
}

/// The denoised channels of a rendered image.
pub fn denoise(image: &Image) -> anyhow::Result<Denoised> {
    (hook()?.denoise)(image).map_err(|e| anyhow::anyhow!("--denoise: {e}"))
}

/// The image with the denoiser's channels appended, and the denoised image alone (R G B,
/// for its PNG).
pub fn with_channels(image: &Image, denoised: &Denoised) -> anyhow::Result<(Image, Image)> {
    let (w, h) = (image.width, image.height);
    let pixels = w * h;
    if let Some((name, _)) = denoised.channels.iter().find(|(_, v)| v.len() != pixels) {
        anyhow::bail!("--denoise: the denoiser's channel {name} is not {w}×{h}");
    }
    let c = image.channels.len();
    let extra = denoised.channels.len();
    let mut names = image.channels.clone();
    names.extend(denoised.channels.iter().map(|(n, _)| n.clone()));
    let mut data = Vec::with_capacity(pixels * (c + extra));
    for p in 0..pixels {
        data.extend_from_slice(&image.data[p * c..(p + 1) * c]);
        data.extend(denoised.channels.iter().map(|(_, v)| v[p]));
    }
    let all = Image::from_data(w, h, names, data)?;
    let rgb_of = |suffix: &str| denoised.channels.iter().position(|(n, _)| *n == format!("{LAYER}.{suffix}"));
    let (Some(r), Some(g), Some(b)) = (rgb_of("R"), rgb_of("G"), rgb_of("B")) else {
        anyhow::bail!("--denoise: the denoiser returned no {LAYER}.R/G/B");
    };
    let mut rgb = Vec::with_capacity(pixels * 3);
    for p in 0..pixels {
        rgb.extend([denoised.channels[r].1[p], denoised.channels[g].1[p], denoised.channels[b].1[p]]);
    }
    let alone = Image::from_data(w, h, ["R", "G", "B"].map(String::from).to_vec(), rgb)?;
    Ok((all, alone))
}
