//! The samples of a span of sample indices [from, until): every tile's samples into its
//! window (tile_window.rs), sample index first, then each window folded into the store of
//! every tile it overlaps, each receiving tile taking its (≤ 9) neighbours' parts in tile
//! order. So a pixel's sums depend only on the span and its own neighbourhood: on any
//! number of threads, on any grouping of tiles, and on any process that holds the tiles
//! near it (bands.rs), the image is the same to the bit.
//!
//! `LocalRunner` runs the spans of a pass on this process's threads (rayon); the render loop
//! (render_loop.rs) sees only the `PassRunner` trait, so a pass may run elsewhere instead.

use std::ops::Range;

use rayon::prelude::*;

use super::companion::Companion;
use super::error::RenderError;
use super::film::{Film, PixelSums, Tile, TILE_SIZE, WINDOW_BUDGET};
use super::flushes::Flushes;
use super::lanes::{self, LaneScene};
use super::method::Method;
use super::options::RenderOptions;
use super::sampler::{Sampler, SamplerType};
use super::splat::Splat;
use super::tile_window::{sample_values, TileWindow};
use super::world::World;

/// Runs the samples of one pass of the render loop.
pub trait PassRunner {
    /// Samples [from, until) of every pixel (adaptive: of every active pixel, from its own
    /// next sample) into `film`, folded at the flushes of `flushes` exactly as
    /// [`render_span`] folds them; returns the camera samples drawn. `options` are those of
    /// this film (for an integrator of several films, the film's own, outputs.rs), `film_index`
    /// which film it is (0: the main one). On an error the film is unchanged.
    fn run(&mut self, options: &RenderOptions, film_index: usize, film: &mut Film, flushes: &Flushes, from: u32, until: u32) -> Result<u64, RenderError>;

    /// About how long a pass should last, in seconds (the loop sizes passes by it).
    fn pass_seconds(&self) -> f64 {
        0.5
    }

    /// Whether `run_companions` fills companion films (companion.rs) in the main film's
    /// passes; where not, the render loop renders them as further films of their own.
    fn fills_companions(&self) -> bool {
        false
    }

    /// `run` of the main film (`film_index` 0), filling the companion films `companions`
    /// (each as large as `film`) from the same samples at the same flushes. Called only
    /// where `fills_companions`.
    fn run_companions(
        &mut self,
        _options: &RenderOptions,
        _film: &mut Film,
        _companions: &mut [(Companion, &mut Film)],
        _flushes: &Flushes,
        _from: u32,
        _until: u32,
    ) -> Result<u64, RenderError> {
        Err(RenderError::InvalidArgument("this pass runner renders companion films as films of their own".into()))
    }
}

/// A film's layout, as the spans need it.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub tiles_x: usize,
    pub pad: u32,
    pub splat: Option<Splat>,
}

impl Frame {
    pub fn of(film: &Film) -> Frame {
        Frame { width: film.width, height: film.height, tiles_x: film.tiles_x as usize, pad: film.pad(), splat: film.splat }
    }
}

/// Samples [from, until) of the tile's active pixels in the film rows `rows` into its
/// window (tile_window.rs), and their companions' values (companion.rs) into the window's
/// companion windows; adaptive, each pixel from its own next sample and its odd samples
/// into its deciding estimate.
#[allow(clippy::too_many_arguments)]
#[inline]
fn render_tile(
    world: &World,
    method: &Method,
    companions: &[Companion],
    sampler_type: SamplerType,
    seed: u64,
    splat: Option<&Splat>,
    tile: &mut Tile,
    window: &mut TileWindow,
    from: u32,
    until: u32,
    adaptive: bool,
    rows: &Range<u32>,
) -> u64 {
    let mut drawn = 0u64;
    let pixels = (tile.width * tile.height) as usize;
    // a sample's numbers follow its pixel of the full film, so a crop draws what the same
    // pixels of the uncropped film draw
    let (crop_x, crop_y, film_width) = (world.crop.0 as u64, world.crop.1 as u64, world.camera.film_width() as u64);
    let first = if adaptive { (0..pixels).filter(|&i| tile.active[i]).map(|i| tile.next_sample[i]).min().unwrap_or(until) } else { from };
    let own_rows = (tile.y0.max(rows.start) - tile.y0) as usize * tile.width as usize
        ..(tile.y0 + tile.height).min(rows.end).saturating_sub(tile.y0) as usize * tile.width as usize;
    for s in first.max(from)..until {
        for i in own_rows.clone() {
            if adaptive && (!tile.active[i] || s < tile.next_sample[i]) {
                continue;
            }
            let (x, y) = (tile.x0 + i as u32 % tile.width, tile.y0 + i as u32 / tile.width);
            let pixel = (y as u64 + crop_y) * film_width + x as u64 + crop_x;
            // adaptive: even samples feed the image, odd ones the pilot; each half must be a
            // low-discrepancy sequence of its own
            let mut sampler = if adaptive {
                Sampler::with_type_interleaved(sampler_type, seed, pixel, s as u64)
            } else {
                Sampler::with_type(sampler_type, seed, pixel, s as u64)
            };
            let u = sampler.next_2d();
            let pilot = adaptive && s % 2 == 1;
            let (pos, weight) = match splat {
                Some(_) => ([x as f32 + u.x, y as f32 + u.y], 1.0),
                None => world.filter.sample(x, y, [u.x, u.y]),
            };
            // the full film's position: from its integer pixel when splatting, so that a crop's
            // sample lands where the full film's does, to the bit
            let fp = match splat {
                Some(_) => glam::Vec2::new((x as u64 + crop_x) as f32 + u.x, (y as u64 + crop_y) as f32 + u.y),
                None => world.film_position(pos[0], pos[1]),
            };
            let ray = world.camera.ray(fp.x, fp.y);
            let l = method.radiance(world, &ray, &mut sampler);
            let v = sample_values(l * weight);
            if pilot {
                tile.pilot[i].add(v[3], s.div_ceil(2));
            } else {
                window.add_sample(splat, i, pos, v);
                for (c, w) in companions.iter().zip(window.companions.iter_mut()) {
                    w.add_sample(splat, i, pos, sample_values(c.value(l) * weight));
                }
            }
            drawn += 1;
        }
    }
    if adaptive {
        for i in 0..pixels {
            if tile.active[i] {
                tile.next_sample[i] = until.max(tile.next_sample[i]);
            }
        }
    }
    drawn
}

/// Tiles rendered at once (then folded, film.rs): enough for every thread to have many,
/// within `WINDOW_BUDGET`.
pub(super) fn tiles_in_flight(threads: usize, window_cells: usize, tiles: usize) -> usize {
    let window = (window_cells * std::mem::size_of::<PixelSums>()).max(1) as u64;
    let budget = (WINDOW_BUDGET / window).max(1) as usize;
    (64 * threads.max(1)).min(budget).min(tiles).max(1)
}

/// Windows for the tiles in flight on `threads` threads.
pub(super) fn windows_for(frame: &Frame, threads: usize, tiles: usize) -> Vec<TileWindow> {
    let window_cells = TileWindow::largest_cells(TILE_SIZE, frame.pad);
    vec![TileWindow::default(); tiles_in_flight(threads, window_cells, tiles)]
}

/// What one span renders: the consecutive tiles `tiles` of a film laid out as `frame`, the
/// first being the film's tile `base`; the samples of their pixels in the film rows `rows`
/// are drawn, and folded into the tiles `receivers` (film tile indices) only. A whole film
/// is `base` 0, every tile a receiver, every row drawn.
pub(super) struct SpanTiles<'t> {
    pub tiles: &'t mut [Tile],
    pub base: usize,
    pub receivers: Range<usize>,
    pub rows: Range<u32>,
}

/// Samples [from, until) of the tiles, then the fold of every window into the stores it
/// overlaps: tiles in groups of `windows.len()`, each group rendered in parallel, then
/// folded in parallel over the tiles receiving, each from its (≤ 9) neighbours in tile
/// order. So every pixel gets its parts in tile order, whatever the grouping and threads.
/// The companion films (companion.rs) `companions`, each the same tiles of its own film,
/// are filled from the same samples (each window holding one companion window per film).
/// Returns the samples drawn in the receivers.
#[allow(clippy::too_many_arguments)]
pub(super) fn render_span(
    world: &World,
    lane_scene: Option<&LaneScene>,
    options: &RenderOptions,
    frame: &Frame,
    span: &mut SpanTiles,
    companions: &mut [(Companion, &mut [Tile])],
    windows: &mut [TileWindow],
    from: u32,
    until: u32,
    adaptive: bool,
) -> u64 {
    let kinds: Vec<Companion> = companions.iter().map(|(c, _)| *c).collect();
    let (width, height, pad, tiles_x) = (frame.width, frame.height, frame.pad, frame.tiles_x);
    let (method, seed, sampler_type, splat) = (&options.method, options.seed, options.sampler, frame.splat);
    let (base, n) = (span.base, span.tiles.len());
    let receivers = span.receivers.clone();
    let rows = span.rows.clone();
    let group = windows.len().max(1);
    let mut drawn = 0;
    for start in (0..n).step_by(group) {
        let end = (start + group).min(n);
        let windows = &mut windows[..end - start];
        drawn += span.tiles[start..end]
            .par_iter_mut()
            .zip(windows.par_iter_mut())
            .enumerate()
            .map(|(k, (tile, window))| {
                window.reset([tile.x0, tile.y0, tile.width, tile.height], pad, width, height);
                let drawn = match lane_scene {
                    Some(scene) => {
                        let mesh = (scene.rays == lanes::scene::RayQueries::Packet).then(|| world.accel.sole_mesh()).flatten();
                        let run = lanes::path::TileRun { world, scene, seed, splat: splat.as_ref(), mesh, companions: &kinds };
                        lanes::render_tile(&run, tile, window, from, until, adaptive)
                    }
                    None => render_tile(world, method, &kinds, sampler_type, seed, splat.as_ref(), tile, window, from, until, adaptive, &rows),
                };
                if receivers.contains(&(base + start + k)) {
                    drawn
                } else {
                    0
                }
            })
            .sum::<u64>();
        let windows = &*windows;
        let group = Group { base, tiles_x, receivers: &receivers, start, end };
        group.fold(span.tiles, |j| &windows[j]);
        for (c, (_, tiles)) in companions.iter_mut().enumerate() {
            group.fold(tiles, |j| &windows[j].companions[c]);
        }
    }
    drawn
}

/// A group of a span's tiles rendered together, [start, end) of the span's tiles (the first
/// being the film's tile `base`), and the film tiles that receive folds.
struct Group<'r> {
    base: usize,
    tiles_x: usize,
    receivers: &'r Range<usize>,
    start: usize,
    end: usize,
}

impl Group<'_> {
    /// Fold the group's windows (`window(j)`: that of its j-th tile) into the receiving
    /// tiles of `tiles` near them, each from its (≤ 9) neighbours in tile order.
    fn fold<'w>(&self, tiles: &mut [Tile], window: impl Fn(usize) -> &'w TileWindow + Sync) {
        let Group { base, tiles_x, receivers, start, end } = *self;
        let n = tiles.len();
        let (lo, hi) = (start.saturating_sub(tiles_x + 1), (end + tiles_x + 1).min(n));
        tiles[lo..hi].par_iter_mut().enumerate().for_each(|(k, tile)| {
            let t = base + lo + k;
            if !receivers.contains(&t) {
                return;
            }
            let (tx, ty) = ((t % tiles_x) as i64, (t / tiles_x) as i64);
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    let (sx, sy) = (tx + dx, ty + dy);
                    if sx < 0 || sy < 0 || sx >= tiles_x as i64 {
                        continue;
                    }
                    let source = (sy * tiles_x as i64 + sx) as usize;
                    if source < base {
                        continue;
                    }
                    let source = source - base;
                    if (start..end).contains(&source) && window(source - start).touched {
                        tile.fold(window(source - start));
                    }
                }
            }
        });
    }
}

/// Runs passes on this process's threads (the pool, or rayon's global one).
pub struct LocalRunner<'a> {
    pub world: &'a World,
    pub lane_scene: Option<LaneScene>,
    pub pool: Option<&'a rayon::ThreadPool>,
    pub windows: Vec<TileWindow>,
}

impl PassRunner for LocalRunner<'_> {
    fn run(&mut self, options: &RenderOptions, film_index: usize, film: &mut Film, flushes: &Flushes, from: u32, until: u32) -> Result<u64, RenderError> {
        Ok(self.run_films(options, film_index, film, &mut [], flushes, from, until))
    }

    fn fills_companions(&self) -> bool {
        true
    }

    fn run_companions(
        &mut self,
        options: &RenderOptions,
        film: &mut Film,
        companions: &mut [(Companion, &mut Film)],
        flushes: &Flushes,
        from: u32,
        until: u32,
    ) -> Result<u64, RenderError> {
        Ok(self.run_films(options, 0, film, companions, flushes, from, until))
    }
}

impl LocalRunner<'_> {
    /// Samples [from, until) into `film` (film `film_index` of the render) and its
    /// `companions`, folded at the flushes; the samples drawn.
    #[allow(clippy::too_many_arguments)]
    fn run_films(
        &mut self,
        options: &RenderOptions,
        film_index: usize,
        film: &mut Film,
        companions: &mut [(Companion, &mut Film)],
        flushes: &Flushes,
        from: u32,
        until: u32,
    ) -> u64 {
        let adaptive = film.adaptive;
        let frame = Frame::of(film);
        if self.windows.is_empty() {
            let threads = self.pool.map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
            self.windows = windows_for(&frame, threads, film.tiles.len());
        }
        for w in &mut self.windows {
            w.companions.resize_with(companions.len(), TileWindow::default);
        }
        // the lane tables are the main film's (an aov / moment integrator's further films,
        // and the denoiser's feature films, are other estimators: the scalar kernel's)
        let lane_scene = self.lane_scene.as_ref().filter(|_| film_index == 0);
        let (world, windows) = (self.world, &mut self.windows);
        let mut work = || {
            let mut drawn = 0;
            let mut at = from;
            while at < until {
                let to = flushes.next_after(at).min(until);
                let receivers = 0..film.tiles.len();
                let mut span = SpanTiles { tiles: &mut film.tiles, base: 0, receivers, rows: 0..frame.height };
                let mut others: Vec<(Companion, &mut [Tile])> = companions.iter_mut().map(|(c, f)| (*c, &mut f.tiles[..])).collect();
                drawn += render_span(world, lane_scene, options, &frame, &mut span, &mut others, windows, at, to, adaptive);
                if !adaptive {
                    film.samples = to;
                    for (_, f) in companions.iter_mut() {
                        f.samples = to;
                    }
                }
                at = to;
            }
            drawn
        };
        match self.pool {
            Some(p) => p.install(work),
            None => work(),
        }
    }
}
