//! Which feature films a render takes (features.rs has what each records), with what options,
//! and the fine emission film's pixel mask.
//!
//! Every render by `path` or `direct` takes albedo, normal and the emission seen directly; a
//! `sampled` film also the fine emission film. That one is an adaptive film used for its
//! pixel mask only: it starts (`fine_start`) with only the pixels active where the emission
//! film's own samples differ (and their 8 neighbours), takes each of them to 64× the image's
//! spp with no early stop (an edge pixel's samples may all fall on one side of the edge, which
//! no stop rule could tell from convergence), and the pixels it leaves take the emission
//! film's sums (`fill_unsampled`). Where more than 1/32 of the pixels vary (an environment
//! behind most of the image) it samples none: the emission film stands in for it.

use super::features::{Feature, FEATURE_SPP, MAX_SPECULAR};
use super::film::{Film, Reconstruction};
use super::method::Method;
use super::options::RenderOptions;

/// The features of a render by `method`: albedo, normal and, for radiance, its directly seen
/// emission (with `fine`, both films: `has_fine_emission`).
pub fn of(method: &Method, fine: bool) -> Vec<Feature> {
    let emission = match *method {
        Method::Path { max_depth, hide_emitters, .. } => {
            Some((if max_depth < 0 { MAX_SPECULAR + 1 } else { (max_depth as u32).min(MAX_SPECULAR + 1) }, hide_emitters))
        }
        Method::Direct { hide_emitters, .. } => Some((1, hide_emitters)),
        _ => None,
    };
    let emission = emission.into_iter().flat_map(|(vertices, hide_first)| [false, true].map(|fine| Feature::Emission { vertices, hide_first, fine }));
    let emission = emission.filter(|f| fine || !matches!(f, Feature::Emission { fine: true, .. }));
    [Feature::Albedo, Feature::Normal].into_iter().chain(emission).collect()
}

/// The options of `feature`'s film in a render whose image has `image_spp` samples per pixel
/// (`options`: the image's, its estimator replaced by the feature).
pub fn film_options(feature: Feature, options: &mut RenderOptions, image_spp: u32) {
    (options.time_limit, options.target_error, options.adaptive) = (None, None, false);
    options.spp = match feature {
        Feature::Emission { fine: false, .. } => image_spp,
        Feature::Emission { fine: true, .. } => {
            options.target_error = Some(FINE_EMISSION_TARGET);
            options.target_fraction = 1.0;
            options.adaptive = true;
            // every pixel of the mask to the full count: an edge pixel's samples may all
            // fall on one side of it, which no stop rule could tell from convergence
            options.max_spp = image_spp.saturating_mul(FINE_EMISSION_SPP_FACTOR).clamp(64, 4096);
            options.min_spp = 2 * options.max_spp;
            options.max_spp
        }
        _ => image_spp.min(FEATURE_SPP),
    };
}

/// The fine emission film is an adaptive film for its pixel mask only; every pixel of the
/// mask takes this many times the image's spp (64 to 4096), its deciding samples as many again.
pub const FINE_EMISSION_SPP_FACTOR: u32 = 64;
const FINE_EMISSION_TARGET: f64 = 0.01;

/// The fine emission film samples at most 1/this of the pixels (else none: `fine_start`), so
/// it costs at most 2·64/32 = 4 emission films (one ray a sample) at the image's spp, about
/// one image of the path tracer.
pub const FINE_EMISSION_MAX_SHARE: usize = 32;

/// Whether a render of these options has a fine emission film: with the `sampled` film only,
/// where a pixel is made of its own samples (a splatting film would lend the pixels it
/// leaves out its neighbours' samples).
pub fn has_fine_emission(options: &RenderOptions) -> bool {
    options.reconstruction == Reconstruction::Sampled
}

/// The fine emission film before its samples: adaptive, sampling only the pixels where the
/// emission film's own samples differ (stderr > 0, or unknown) and their 8 neighbours (an
/// edge whose samples all fell on one side of it); the others are filled in afterwards
/// (`fill_unsampled`).
pub fn fine_start(fine: Film, emission: &Film) -> Film {
    let (w, h) = (emission.width as usize, emission.height as usize);
    let varies: Vec<bool> = emission.pixel_values().map(|p| p.std_error[..3].iter().any(|&s| !(s == 0.0))).collect();
    let near = |x: usize, y: usize| (y.saturating_sub(1)..(y + 2).min(h)).any(|yy| (x.saturating_sub(1)..(x + 2).min(w)).any(|xx| varies[yy * w + xx]));
    let active: Vec<bool> = (0..w * h).map(|p| near(p % w, p / w)).collect();
    // an environment seen behind most of the image varies everywhere: the emission film
    // stands in for the fine one there (its cost would be the image's several times over)
    let sample = active.iter().filter(|&&a| a).count() <= w * h / FINE_EMISSION_MAX_SHARE;
    let mut fine = fine;
    for (p, &a) in active.iter().enumerate() {
        let (t, i) = fine.locate_mut((p % w) as u32, (p / w) as u32);
        t.active[i] = a && sample;
    }
    fine
}

/// Pixels of the fine emission film that took no samples get the emission film's sums (their
/// emission was the same in every one of the image's samples).
pub fn fill_unsampled(fine: &mut Film, emission: &Film) {
    for y in 0..fine.height {
        for x in 0..fine.width {
            let (t, i) = fine.locate_mut(x, y);
            if t.next_sample[i] > 0 {
                continue;
            }
            let (e, j) = emission.locate(x, y);
            // as if it had drawn the emission film's samples (an adaptive pixel of n sample
            // indices has (n + 1)/2 image samples)
            t.next_sample[i] = (2 * emission.samples).saturating_sub(1);
            t.first[i] = e.first[j];
            if let (Some(s), Some(es)) = (t.second.get_mut(i), e.second.get(j)) {
                *s = *es;
            }
        }
    }
}
