//! A pass in bands, for other processes (a cluster's workers) to render: the film's tile rows
//! cut into bands; a band's task holds the state of its tiles and of the tile rows just
//! above and below it (film_state.rs); its worker renders the pass's spans as the render
//! loop would (spans.rs) — its own pixels, and of its neighbours only the rows whose samples
//! reach it (the filter's pad) — and folds into its own tiles alone. A pixel's parts are
//! then the same samples in the same order as on one process, so the merged image is the
//! same to the bit, whatever the bands and wherever they ran.
//!
//! Task bytes: "MLXB", band tile rows [r0, r1), the film's index (0: main; outputs.rs) and
//! spp, the pass's sample indices [from, until), then the tiles. Result bytes: the band's
//! tiles, then the camera samples drawn (u64).

use std::ops::Range;

use super::error::RenderError;
use super::film::{Film, TILE_SIZE};
use super::film_state::TileSet;
use super::flushes::Flushes;
use super::lanes;
use super::options::RenderOptions;
use super::render_loop::{film_options, schedule};
use super::spans::{render_span, windows_for, Frame, PassRunner, SpanTiles};
use super::world::World;

const MAGIC: &[u8; 4] = b"MLXB";

/// What a band's task needs besides the scene and the request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Header {
    rows: [u32; 2],
    film_index: u32,
    film_spp: u32,
    from: u32,
    until: u32,
}

/// The tile rows of `bands` bands (at most one per tile row), as even as can be.
pub fn band_rows(tile_rows: u32, bands: usize) -> Vec<Range<u32>> {
    let n = (bands.max(1) as u32).min(tile_rows.max(1));
    (0..n).map(|k| (k * tile_rows / n)..((k + 1) * tile_rows / n)).collect()
}

/// The task of the band of tile rows `rows` for samples [from, until) of film `film_index`
/// (its options made from the main film's `film_spp` samples per pixel, render_loop::film_options).
pub fn band_task(film: &Film, rows: Range<u32>, film_index: usize, film_spp: u32, from: u32, until: u32) -> Vec<u8> {
    let tiles_x = film.tiles_x as usize;
    let tile_rows = film.height.div_ceil(TILE_SIZE);
    // the neighbours' rows reach a band only through the filter's pad
    let halo = u32::from(film.pad() > 0);
    let (lo, hi) = (rows.start.saturating_sub(halo), (rows.end + halo).min(tile_rows));
    let set = TileSet::of(film, lo as usize * tiles_x..hi as usize * tiles_x);
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    for v in [rows.start, rows.end, film_index as u32, film_spp, from, until] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&set.encode());
    out
}

fn header_of(task: &[u8]) -> Result<(Header, &[u8]), String> {
    if task.len() < 28 || &task[..4] != MAGIC {
        return Err("not a montelux band task".into());
    }
    // 28 bytes at least, checked above: six words after the magic
    let v = |k: usize| {
        let mut w = [0u8; 4];
        w.copy_from_slice(&task[4 + 4 * k..8 + 4 * k]);
        u32::from_le_bytes(w)
    };
    Ok((Header { rows: [v(0), v(1)], film_index: v(2), film_spp: v(3), from: v(4), until: v(5) }, &task[28..]))
}

/// Render a band's task (`band_task`) for the render of `world` with `options` (the main
/// film's: the task says which film): the band's tiles and the samples drawn, as bytes for
/// [`apply_band`]. `threads` threads (None: all cores).
pub fn render_band(world: &World, options: &RenderOptions, task: &[u8], threads: Option<usize>) -> Result<Vec<u8>, RenderError> {
    let bad = |m: String| RenderError::InvalidArgument(format!("band task: {m}"));
    let (h, tiles) = header_of(task).map_err(bad)?;
    let film_index = h.film_index as usize;
    if film_index > options.channels.passes.len() {
        return Err(bad(format!("film {film_index} of a render of {} films", options.channels.passes.len() + 1)));
    }
    let options = film_options(options, film_index, h.film_spp);
    let mut set = TileSet::decode(tiles).map_err(bad)?;
    let (width, height) = world.size();
    let expected = new_film_layout(world, &options);
    if (set.width, set.height, set.adaptive, set.error_bars, set.splat) != expected {
        return Err(bad(format!(
            "its tiles are of a {}×{} film ({}adaptive, {} error bars, {}), the scene and options here make {}×{} ({}adaptive, {} error bars, {}): the workers must load the same scene",
            set.width,
            set.height,
            if set.adaptive { "" } else { "not " },
            if set.error_bars { "with" } else { "without" },
            if set.splat { "splatted" } else { "sampled" },
            width,
            height,
            if expected.2 { "" } else { "not " },
            if expected.3 { "with" } else { "without" },
            if expected.4 { "splatted" } else { "sampled" },
        )));
    }
    let tiles_x = width.div_ceil(TILE_SIZE) as usize;
    let tile_rows = height.div_ceil(TILE_SIZE);
    let [r0, r1] = h.rows;
    if r0 >= r1 || r1 > tile_rows || set.first_tile > r0 as usize * tiles_x || set.first_tile + set.tiles.len() < r1 as usize * tiles_x {
        return Err(bad(format!("band rows {r0}..{r1} are not within its tiles")));
    }
    let frame = Frame {
        width,
        height,
        tiles_x,
        pad: Film::pad_of(world.filter.x().filter(), options.reconstruction),
        splat: Film::splat_for(world.filter.x().filter(), options.reconstruction),
    };
    let (_, flushes, index_goal) = schedule(&options, width as u64 * height as u64);
    if h.from > h.until || h.until > index_goal {
        return Err(bad(format!("samples {}..{} of a render of {index_goal}", h.from, h.until)));
    }
    let pool = match threads {
        Some(n) => {
            Some(rayon::ThreadPoolBuilder::new().num_threads(n).build().map_err(|e| RenderError::InvalidArgument(format!("cannot start {n} threads: {e}")))?)
        }
        None => None,
    };
    // the main film only, as LocalRunner (spans.rs) does: the same image as a local render
    let lane_scene = if film_index == 0 { lanes::scene_for(options.kernel, world, &options.method, options.sampler)? } else { None };
    let receivers = r0 as usize * tiles_x..(r1 as usize * tiles_x).min(set.first_tile + set.tiles.len());
    let rows = (r0 * TILE_SIZE).saturating_sub(frame.pad)..(r1 * TILE_SIZE + frame.pad).min(height);
    let threads_here = pool.as_ref().map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    let mut windows = windows_for(&frame, threads_here, set.tiles.len());
    let adaptive = set.adaptive;
    let mut work = || {
        let mut drawn = 0;
        let mut at = h.from;
        while at < h.until {
            let to = flushes.next_after(at).min(h.until);
            let mut span = SpanTiles { tiles: &mut set.tiles, base: set.first_tile, receivers: receivers.clone(), rows: rows.clone() };
            drawn += render_span(world, lane_scene.as_ref(), &options, &frame, &mut span, &mut [], &mut windows, at, to, adaptive);
            at = to;
        }
        drawn
    };
    let drawn: u64 = match &pool {
        Some(p) => p.install(work),
        None => work(),
    };
    let start = receivers.start - set.first_tile;
    let own = TileSet {
        first_tile: receivers.start,
        tiles: set.tiles.drain(start..start + receivers.len()).collect(),
        samples: if adaptive { set.samples } else { h.until },
        ..set
    };
    let mut out = own.encode();
    out.extend_from_slice(&drawn.to_le_bytes());
    Ok(out)
}

/// (width, height, adaptive, error bars, splat) of the film these options make.
fn new_film_layout(world: &World, options: &RenderOptions) -> (u32, u32, bool, bool, bool) {
    let (width, height) = world.size();
    let adaptive = options.adaptive && options.target_error.is_some();
    let error_bars = options.error_bars || (options.target_error.is_some() && !adaptive);
    (width, height, adaptive, error_bars, Film::splat_for(world.filter.x().filter(), options.reconstruction).is_some())
}

/// Put a band's result (`render_band`) into the film; the samples it drew.
pub fn apply_band(film: &mut Film, result: &[u8]) -> Result<u64, String> {
    if result.len() < 8 {
        return Err("a band result ends early".into());
    }
    let (tiles, drawn) = result.split_at(result.len() - 8);
    let set = TileSet::decode(tiles)?;
    let samples = set.samples;
    set.apply_to(film)?;
    if !film.adaptive {
        film.samples = samples;
    }
    let mut w = [0u8; 8];
    w.copy_from_slice(drawn);
    Ok(u64::from_le_bytes(w))
}

/// Runs passes by handing band tasks to `execute` (which returns their results, in order,
/// or None to cancel the pass), e.g. a cluster's workers (the Python package's Dask
/// runner), or in-process for tests.
pub struct BandRunner<F: FnMut(Vec<Vec<u8>>) -> Option<Vec<Vec<u8>>>> {
    pub bands: usize,
    pub execute: F,
    pub pass_seconds: f64,
}

impl<F: FnMut(Vec<Vec<u8>>) -> Option<Vec<Vec<u8>>>> PassRunner for BandRunner<F> {
    fn run(&mut self, options: &RenderOptions, film_index: usize, film: &mut Film, _flushes: &Flushes, from: u32, until: u32) -> Result<u64, RenderError> {
        let tile_rows = film.height.div_ceil(TILE_SIZE);
        let tasks: Vec<Vec<u8>> =
            band_rows(tile_rows, self.bands).into_iter().map(|rows| band_task(film, rows, film_index, options.made_from_spp, from, until)).collect();
        let n = tasks.len();
        let Some(results) = (self.execute)(tasks) else { return Err(RenderError::Cancelled) };
        if results.len() != n {
            return Err(RenderError::InvalidArgument(format!("{} band results for {n} band tasks", results.len())));
        }
        // check every result before the film changes: a pass is applied whole or not at all
        let mut next = film.clone();
        let mut drawn = 0;
        for r in &results {
            drawn += apply_band(&mut next, r).map_err(|e| RenderError::InvalidArgument(format!("a band result: {e}")))?;
        }
        *film = next;
        Ok(drawn)
    }

    fn pass_seconds(&self) -> f64 {
        self.pass_seconds
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::film::Reconstruction;
    use crate::render::method::Method;
    use crate::render::render_loop::{new_film, render, render_with, RenderOutput, StopReason};
    use crate::render::sampler::SamplerType;
    use crate::render::strategy::Strategy;

    fn cornell(res: u32) -> World {
        let scene = crate::scene::Scene::cornell_box_with(&[("res".into(), res.to_string())]).unwrap();
        World::new(&scene).unwrap()
    }

    fn bits(out: &RenderOutput) -> (Vec<u32>, Vec<u32>, Vec<u32>, u64, StopReason) {
        let b = |v: Vec<f32>| v.into_iter().map(f32::to_bits).collect::<Vec<_>>();
        (b(out.film.mean_rgb()), b(out.film.stderr_rgb()), out.film.counts(), out.samples, out.stop)
    }

    /// In-process bands, each rendered on one thread from its encoded task.
    fn banded(world: &World, options: &RenderOptions, bands: usize) -> RenderOutput {
        let mut runner = BandRunner {
            bands,
            pass_seconds: 0.01,
            execute: |tasks: Vec<Vec<u8>>| Some(tasks.iter().map(|t| render_band(world, options, t, Some(1)).unwrap()).collect()),
        };
        render_with(world, options, Some(&mut runner), None, &mut |_| true).unwrap()
    }

    #[test]
    fn bands_render_the_image_of_one_process_to_the_bit() {
        // a film of partial tiles (40 × 40: 3 × 3 tiles), the splatting film's Gaussian
        // reaching across band edges, and the importance-sampled film
        let world = cornell(40);
        for (what, reconstruction, sampler) in [
            ("splat", Reconstruction::Splat, SamplerType::Independent),
            ("sampled", Reconstruction::Sampled, SamplerType::Independent),
            ("sobol", Reconstruction::Splat, SamplerType::Sobol),
        ] {
            let mut o = RenderOptions::new(Method::Path { max_depth: 4, rr_depth: 3, hide_emitters: false }, 9);
            (o.seed, o.reconstruction, o.sampler, o.threads) = (7, reconstruction, sampler, Some(2));
            let one = bits(&render(&world, &o, &mut |_| true).unwrap());
            for bands in [1, 2, 3] {
                assert!(bits(&banded(&world, &o, bands)) == one, "{what}, {bands} bands: the image differs");
            }
        }
    }

    #[test]
    fn bands_follow_the_stop_rules_of_one_process() {
        let world = cornell(24);
        for adaptive in [false, true] {
            let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 1);
            (o.target_error, o.target_fraction, o.max_spp, o.min_spp, o.adaptive, o.seed, o.threads) = (Some(0.1), 0.9, 2048, 8, adaptive, 3, Some(1));
            let one = render(&world, &o, &mut |_| true).unwrap();
            assert_eq!(one.stop, StopReason::TargetErrorReached);
            assert!(bits(&banded(&world, &o, 2)) == bits(&one), "adaptive {adaptive}: the image differs");
        }
    }

    #[test]
    fn a_resumed_render_is_the_render_that_had_gone_on() {
        // 128²: flushes every 16 samples (flushes.rs), so a stop at 16 is one of the longer
        // render's flushes and the resumed image is its image to the bit; at 24², a stop at
        // 16 is not, and the sums are grouped otherwise (equal to rounding)
        for (res, exact) in [(128, true), (24, false)] {
            let world = cornell(res);
            let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 32);
            (o.seed, o.threads) = (5, Some(2));
            let whole = render(&world, &o, &mut |_| true).unwrap();
            o.spp = 16;
            let half = render(&world, &o, &mut |_| true).unwrap();
            o.spp = 32;
            let mut film = new_film(&world, &o);
            film.restore(&half.film.to_state()).unwrap();
            let resumed = render_with(&world, &o, None, Some(film), &mut |_| true).unwrap();
            assert_eq!(resumed.samples, whole.samples - half.samples, "only the new samples are drawn");
            assert_eq!(resumed.film.counts(), whole.film.counts());
            if exact {
                assert!(bits(&resumed).0 == bits(&whole).0 && bits(&resumed).1 == bits(&whole).1, "{res}²: the resumed image differs");
            } else {
                for (a, b) in resumed.film.mean_rgb().iter().zip(whole.film.mean_rgb()) {
                    assert!((a - b).abs() <= 1e-5 * b.abs().max(1e-6), "{res}²: {a} vs {b}");
                }
            }
        }
        // asking for no more than it has is refused
        let world = cornell(24);
        let mut o = RenderOptions::new(Method::direct(Strategy::Mis), 16);
        o.threads = Some(1);
        let half = render(&world, &o, &mut |_| true).unwrap();
        let mut film = new_film(&world, &o);
        film.restore(&half.film.to_state()).unwrap();
        let e = render_with(&world, &o, None, Some(film), &mut |_| true).unwrap_err().to_string();
        assert!(e.contains("already has 16 samples"), "{e}");
    }

    #[test]
    fn bad_band_tasks_are_refused_not_panicked_on() {
        let world = cornell(24);
        let o = RenderOptions::new(Method::direct(Strategy::Mis), 4);
        let film = new_film(&world, &o);
        let task = band_task(&film, 0..1, 0, 4, 0, 2);
        assert!(render_band(&world, &o, &task, Some(1)).is_ok());
        for cut in [0, 10, 27, 40, task.len() - 1] {
            assert!(render_band(&world, &o, &task[..cut], Some(1)).is_err(), "cut {cut}");
        }
        let other = cornell(32);
        let e = render_band(&other, &o, &task, Some(1)).unwrap_err().to_string();
        assert!(e.contains("same scene"), "{e}");
        let beyond = band_task(&film, 0..1, 0, 4, 0, 9);
        assert!(render_band(&world, &o, &beyond, Some(1)).unwrap_err().to_string().contains("samples 0..9"));
    }

    #[test]
    fn bands_are_even_and_cover_the_rows() {
        assert_eq!(band_rows(16, 2), vec![0..8, 8..16]);
        assert_eq!(band_rows(5, 3), vec![0..1, 1..3, 3..5]);
        assert_eq!(band_rows(2, 8), vec![0..1, 1..2]);
    }
}
