//! `montelux merge a.exr b.exr … -o c.exr`: renders of one scene and settings made with other
//! seeds or disjoint sample ranges, combined exactly (render/record.rs): the merged EXR is
//! the render of all their samples, with its error bars and counts, and can be merged or
//! (one seed from sample 0) resumed again.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use montelux::image::{check_output, write_images_with, WriteOptions};
use montelux::render::record::RenderRecord;

#[derive(Args)]
pub struct MergeArgs {
    /// The renders to merge: EXRs that montelux rendered (two or more).
    #[arg(required = true, num_args = 2..)]
    inputs: Vec<PathBuf>,
    /// The merged render, .exr (its PNG is written beside it).
    #[arg(short = 'o', long, value_name = "FILE")]
    output: PathBuf,
}

pub fn run(a: &MergeArgs) -> Result<()> {
    let ext = a.output.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "exr" {
        bail!("-o {}: the merged render must be an .exr (its .png is written beside it)", a.output.display());
    }
    let png = a.output.with_extension("png");
    for path in [&a.output, &png] {
        check_output(path).context("cannot write the merged render")?;
    }
    let mut merged: Option<RenderRecord> = None;
    for path in &a.inputs {
        let record = RenderRecord::read(path).map_err(|e| anyhow::anyhow!("{e}"))?;
        match &mut merged {
            None => merged = Some(record),
            Some(m) => m.merge(&record).map_err(|e| anyhow::anyhow!("cannot merge {} into {}: {e}", path.display(), a.inputs[0].display()))?,
        }
    }
    let merged = merged.expect("two or more inputs");
    let film = &merged.film;
    let image = film.to_image(film.has_error_bars()).context("the merged image")?;
    let encoding = WriteOptions::default();
    write_images_with(&[(&a.output, &image, &encoding), (&png, &image, &encoding)], &merged.attributes()).context("cannot write the merged render")?;
    let pixels = (film.width as u64 * film.height as u64).max(1);
    outln!(
        "wrote {}, {} — {} renders merged, {}×{}, {} spp, mean relative std. error {:.3}%, samples {}",
        a.output.display(),
        png.display(),
        a.inputs.len(),
        film.width,
        film.height,
        film.total_samples() / pixels,
        100.0 * film.mean_relative_stderr(),
        merged.samples.iter().map(|r| format!("seed {} [{}, {})", r.seed, r.from, r.until)).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}
