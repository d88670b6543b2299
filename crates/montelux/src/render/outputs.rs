//! What a scene's integrator renders, as films of three channels: the main film (the
//! image's R, G, B, and what the stop rules watch) and, for `aov` and `moment`, further
//! films rendered after it with the same seed and sample count. Sample s of pixel p draws
//! the same numbers in every film (render_loop.rs), so every film sees the same camera rays
//! and a nested integrator the same paths: an AOV film is the AOV of the very samples of
//! the radiance film, and `moment`'s second-moment film squares the very samples its
//! first-moment film averages. Each channel keeps the film's standard error.
//!
//! | integrator | main film | further films |
//! |---|---|---|
//! | `path`, `direct`, `depth` | R G B | none |
//! | `aov` with nested n₁ … nₖ | n₁: R G B and n₁.R/G/B | n₂ … nₖ (nᵢ.R/G/B), then the AOV channels three per film |
//! | `aov` without nested | the first three AOV channels (R G B are 0) | the other AOV channels, three per film |
//! | `moment` with nested n₁ … nₖ | n₁: R G B | nᵢ XYZ (nᵢ.X/Y/Z), then nᵢ XYZ² (m2_nᵢ.X/Y/Z) |
//! | any, with features (a denoiser's guides) | as above | then albedo.R/G/B, normal.X/Y/Z and (path, direct) emission.R/G/B |
//!
//! `moment`'s films of n₁ are companions of the main film (companion.rs): each of their
//! samples is a function of the main film's, so the local runner fills them in the main
//! film's own passes (one path per camera sample, not three); a runner that cannot (the
//! bands of a cluster) renders them as further films of their own, to the same bits.
//! A render of several films takes its sample count from the main film (spp, or what a time
//! limit allowed) and renders the others at that count; adaptive sampling and target errors
//! (per-pixel counts that differ between films) are refused for them. The feature films are
//! guides, not estimates a user compares: they take every render's options (an adaptive
//! one's too) and are rendered at the main film's count (albedo and normal at most
//! `FEATURE_SPP`, features.rs; their error bars say how clean they are).

use super::aov::AovSlot;
use super::error::RenderError;
use super::features::Feature;
use super::film::Film;
use super::method::Method;
use super::strategy::{Heuristic, Strategy};
use super::volpath::VolPath;
use crate::image::{Image, ImageError};
use crate::scene::integrators::Integrator;

/// Names of a film's three channels in the image (None: not written).
pub type Names = [Option<String>; 3];

/// A further film: its estimator and its channels' names.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    pub method: Method,
    pub names: Names,
}

/// The image's channels beyond the main film's R, G, B.
#[derive(Clone, Debug, PartialEq)]
pub struct Channels {
    /// The main film is the image's R, G, B (false: R, G, B are 0).
    pub main_rgb: bool,
    /// Further names of the main film's channels.
    pub main_names: Names,
    pub passes: Vec<Pass>,
}

impl Default for Channels {
    fn default() -> Self {
        Channels { main_rgb: true, main_names: [None, None, None], passes: Vec::new() }
    }
}

impl Channels {
    /// One film, R G B only (path, direct, depth).
    pub fn is_plain(&self) -> bool {
        self.main_rgb && self.main_names.iter().all(Option::is_none) && self.passes.is_empty()
    }

    /// One radiance film, R G B, with at most the feature films after it: a render whose
    /// main film alone is what stop rules, resumes and merges deal with.
    pub fn is_radiance_only(&self) -> bool {
        self.main_rgb && self.main_names.iter().all(Option::is_none) && self.passes.iter().all(|p| matches!(p.method, Method::Feature(_)))
    }

    /// With these feature films (feature_films.rs) after the others, once.
    pub fn with_features(mut self, features: Vec<Feature>) -> Channels {
        if !self.has_features() {
            for f in features {
                self.passes.push(Pass { method: Method::Feature(f), names: names3(&format!("{}.", f.layer()), f.suffixes()) });
            }
        }
        self
    }

    pub fn has_features(&self) -> bool {
        self.passes.iter().any(|p| matches!(p.method, Method::Feature(_)))
    }

    /// The image's channels in order (without the error bars'): R G B, then the further ones.
    pub fn names(&self) -> Vec<String> {
        let further = self.main_names.iter().chain(self.passes.iter().flat_map(|p| p.names.iter())).flatten().cloned();
        ["R", "G", "B"].map(String::from).into_iter().chain(further).collect()
    }
}

fn names3(prefix: &str, suffixes: [&str; 3]) -> Names {
    suffixes.map(|s| Some(format!("{prefix}{s}")))
}

/// The estimator of an integrator that renders one film (path, direct, depth).
fn single(integrator: &Integrator, within: &str) -> Result<Method, RenderError> {
    match integrator {
        Integrator::Path(p) => Ok(Method::Path { max_depth: p.max_depth, rr_depth: p.rr_depth, hide_emitters: p.hide_emitters }),
        Integrator::Direct(d) => Ok(Method::Direct {
            strategy: Strategy::Mis,
            heuristic: Heuristic::Power,
            emitter_samples: d.emitter_samples,
            bsdf_samples: d.bsdf_samples,
            hide_emitters: d.hide_emitters,
        }),
        Integrator::Depth(_) => Ok(Method::Depth),
        Integrator::VolPath(v) => {
            Ok(Method::VolPath(VolPath { max_depth: v.max_depth, rr_depth: v.rr_depth, hide_emitters: v.hide_emitters, spectral_mis: v.spectral_mis }))
        }
        Integrator::Refused(r) => Err(RenderError::Unsupported(format!("integrator \"{}\" ({})", r.plugin, r.reason()))),
        Integrator::PTracer(p) if within.is_empty() => Ok(Method::PTracer(super::method::PTracer {
            max_depth: p.max_depth,
            rr_depth: p.rr_depth,
            hide_emitters: p.hide_emitters,
            samples_per_pass: p.samples_per_pass,
        })),
        Integrator::PTracer(_) => Err(RenderError::InvalidArgument(format!(
            "a \"ptracer\" integrator nested in \"{within}\" is not supported (its light paths splat into one film; Mitsuba's AdjointIntegrator has no AOVs either)"
        ))),
        Integrator::Aov(_) | Integrator::Moment(_) => Err(RenderError::InvalidArgument(format!(
            "an \"{}\" integrator nested in \"{within}\" is not supported (montelux nests path, direct, depth, volpath and volpathmis)",
            integrator.name()
        ))),
    }
}

/// The main film's estimator and the further films of the scene's integrator (table above).
pub fn plan(integrator: &Integrator) -> Result<(Method, Channels), RenderError> {
    match integrator {
        Integrator::Aov(a) => {
            if let Some(why) = a.aovs.iter().find_map(|i| i.kind.unsupported()) {
                return Err(RenderError::InvalidArgument(why.to_string()));
            }
            let mut nested = Vec::new();
            for (name, it) in &a.nested {
                nested.push((name, single(it, "aov")?));
            }
            // the AOV channels, three per film
            let slots: Vec<(String, AovSlot)> = a
                .aovs
                .iter()
                .flat_map(|item| item.channels().into_iter().enumerate().map(move |(c, n)| (n, AovSlot { kind: item.kind, component: c as u8 })))
                .collect();
            let mut groups: Vec<Pass> = slots
                .chunks(3)
                .map(|g| {
                    let mut s = [None; 3];
                    let mut names: Names = [None, None, None];
                    for (k, (n, slot)) in g.iter().enumerate() {
                        s[k] = Some(*slot);
                        names[k] = Some(n.clone());
                    }
                    Pass { method: Method::Aov { slots: s }, names }
                })
                .collect();
            let mut nested = nested.into_iter();
            let (main, channels) = match nested.next() {
                Some((name, m)) => {
                    let mut passes: Vec<Pass> = nested.map(|(n, m)| Pass { method: m, names: names3(&format!("{n}."), ["R", "G", "B"]) }).collect();
                    passes.append(&mut groups);
                    (m, Channels { main_rgb: true, main_names: names3(&format!("{name}."), ["R", "G", "B"]), passes })
                }
                None if groups.is_empty() => (Method::Aov { slots: [None; 3] }, Channels { main_rgb: false, ..Channels::default() }),
                None => {
                    let first = groups.remove(0);
                    (first.method, Channels { main_rgb: false, main_names: first.names, passes: groups })
                }
            };
            Ok((main, channels))
        }
        Integrator::Moment(m) => {
            let mut nested = Vec::new();
            for (name, it) in &m.nested {
                nested.push((name, single(it, "moment")?));
            }
            let mut passes = Vec::new();
            for square in [false, true] {
                for (name, method) in &nested {
                    let prefix = if square { format!("m2_{name}.") } else { format!("{name}.") };
                    passes.push(Pass { method: Method::Moment { nested: Box::new(method.clone()), square }, names: names3(&prefix, ["X", "Y", "Z"]) });
                }
            }
            Ok((nested[0].1.clone(), Channels { passes, ..Channels::default() }))
        }
        other => Ok((single(other, "")?, Channels::default())),
    }
}

/// The image of a render of several films (module header): R, G, B, every further channel
/// and, with `with_error`, `stderr.<channel>` for each and `spp` (the main film's counts).
pub fn image(main: &Film, channels: &Channels, films: &[Film], with_error: bool) -> Result<Image, ImageError> {
    let (w, h) = (main.width as usize, main.height as usize);
    // (name, film, channel); film None: zeros
    let mut list: Vec<(String, Option<&Film>, usize)> = Vec::new();
    for (k, n) in ["R", "G", "B"].iter().enumerate() {
        list.push((n.to_string(), channels.main_rgb.then_some(main), k));
    }
    let sources = std::iter::once((main, &channels.main_names)).chain(films.iter().zip(channels.passes.iter().map(|p| &p.names)));
    for (film, names) in sources {
        for (k, n) in names.iter().enumerate() {
            if let Some(n) = n {
                list.push((n.clone(), Some(film), k));
            }
        }
    }
    let means: Vec<(Vec<f32>, Vec<f32>)> = std::iter::once(main).chain(films).map(|f| (f.mean_rgb(), f.stderr_rgb())).collect();
    let index = |f: &Film| if std::ptr::eq(f, main) { 0 } else { 1 + films.iter().position(|g| std::ptr::eq(g, f)).unwrap_or(0) };
    let mut names: Vec<String> = list.iter().map(|(n, _, _)| n.clone()).collect();
    if with_error {
        names.extend(list.iter().map(|(n, _, _)| format!("stderr.{n}")));
        names.push("spp".into());
    }
    let counts = main.counts();
    let c = names.len();
    let mut data = vec![0.0f32; w * h * c];
    for p in 0..w * h {
        let row = &mut data[p * c..(p + 1) * c];
        for (j, (_, film, k)) in list.iter().enumerate() {
            let Some(film) = film else { continue };
            let (mean, stderr) = &means[index(film)];
            row[j] = mean[3 * p + k];
            if with_error {
                row[list.len() + j] = stderr[3 * p + k];
            }
        }
        if with_error {
            row[c - 1] = counts[p] as f32;
        }
    }
    Image::from_data(w, h, names, data)
}
