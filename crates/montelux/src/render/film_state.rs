//! A film's store as bytes, exactly: the state a render resumes from, a band of tiles a
//! worker of another process renders (bands.rs), and the sums two renders merge by.
//!
//! Layout (little-endian): "MLXF", version, width, height, flags (adaptive, error bars,
//! splat), the plain film's sample count, the index of the first tile and the tile count;
//! then each tile: x0, y0, width, height, its pixels' first moments (4 × f64), second
//! moments (8 × f32 bits) with error bars, and adaptive its deciding estimates (2 × f32),
//! next sample indices (u32) and active flags (u8). Every tile must be where a film of that
//! size puts it (`Film::tile_rect`), so bytes from a file are checked, never trusted.
//!
//! Merging (`Film::merge`): the other film's pixels are folded into this one's, pixel by
//! pixel (pixel_moments.rs `fold_stored`), as a render folds its tiles' windows: a merge of
//! disjoint samples is their union's estimate with its error bar.

use super::film::{Film, Pilot, Tile};
use super::pixel_moments::{fold_stored, FirstMoments, SecondMoments};

const MAGIC: &[u8; 4] = b"MLXF";
const VERSION: u32 = 1;

/// Consecutive tiles of a film, with what the film says of them.
#[derive(Clone, Debug)]
pub struct TileSet {
    pub width: u32,
    pub height: u32,
    pub adaptive: bool,
    pub error_bars: bool,
    pub splat: bool,
    pub samples: u32,
    /// Film index of `tiles[0]`.
    pub first_tile: usize,
    pub tiles: Vec<Tile>,
}

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len()).ok_or("the film state ends early (truncated)")?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let mut w = [0u8; 4];
        w.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(w))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let mut w = [0u8; 8];
        w.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(w))
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
}

impl TileSet {
    /// Tiles `range` of the film.
    pub fn of(film: &Film, range: std::ops::Range<usize>) -> TileSet {
        TileSet {
            width: film.width,
            height: film.height,
            adaptive: film.adaptive,
            error_bars: film.has_error_bars(),
            splat: film.splat.is_some(),
            samples: film.samples,
            first_tile: range.start,
            tiles: film.tiles[range].to_vec(),
        }
    }

    pub fn encode(&self) -> Vec<u8> {
        let pixels: usize = self.tiles.iter().map(|t| t.first.len()).sum();
        let mut w = Writer(Vec::with_capacity(40 + pixels * (32 + if self.error_bars { 32 } else { 0 } + if self.adaptive { 13 } else { 0 })));
        w.0.extend_from_slice(MAGIC);
        w.u32(VERSION);
        w.u32(self.width);
        w.u32(self.height);
        w.0.push(u8::from(self.adaptive) | u8::from(self.error_bars) << 1 | u8::from(self.splat) << 2);
        w.u32(self.samples);
        w.u64(self.first_tile as u64);
        w.u64(self.tiles.len() as u64);
        for t in &self.tiles {
            for v in [t.x0, t.y0, t.width, t.height] {
                w.u32(v);
            }
            for f in &t.first {
                for v in [f.weighted[0], f.weighted[1], f.weighted[2], f.weight] {
                    w.u64(v.to_bits());
                }
            }
            if self.error_bars {
                for s in &t.second {
                    for b in s.to_bits() {
                        w.u32(b);
                    }
                }
            }
            if self.adaptive {
                for p in &t.pilot {
                    w.u32(p.mean.to_bits());
                    w.u32(p.square.to_bits());
                }
                for &n in &t.next_sample {
                    w.u32(n);
                }
                w.0.extend(t.active.iter().map(|&a| u8::from(a)));
            }
        }
        w.0
    }

    /// The tiles of `bytes`, each checked against the film's layout.
    pub fn decode(bytes: &[u8]) -> Result<TileSet, String> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(4).ok() != Some(MAGIC.as_slice()) {
            return Err("not a montelux film state (bad magic)".into());
        }
        let version = r.u32()?;
        if version != VERSION {
            return Err(format!("film state version {version}; this montelux reads version {VERSION}"));
        }
        let (width, height) = (r.u32()?, r.u32()?);
        if width == 0 || height == 0 || width > 1 << 20 || height > 1 << 20 {
            return Err(format!("film state of size {width}×{height}"));
        }
        let flags = r.u8()?;
        if flags > 7 {
            return Err(format!("film state flags {flags:#x}"));
        }
        let (adaptive, error_bars, splat) = (flags & 1 != 0, flags & 2 != 0, flags & 4 != 0);
        let samples = r.u32()?;
        let (first_tile, count) = (r.u64()?, r.u64()?);
        let total = (width.div_ceil(super::film::TILE_SIZE) as u64) * (height.div_ceil(super::film::TILE_SIZE) as u64);
        if first_tile.checked_add(count).is_none_or(|end| end > total) {
            return Err(format!("film state holds tiles {first_tile}..+{count} of a film of {total}"));
        }
        // every tile holds at least its rectangle (16 bytes): a count the bytes cannot hold is
        // refused before anything is allocated for it
        let left = (bytes.len() - r.at) as u64;
        if count > left / 16 {
            return Err(format!("film state says {count} tiles, and {left} bytes cannot hold them"));
        }
        let mut tiles = Vec::with_capacity(count as usize);
        for k in 0..count as usize {
            let index = first_tile as usize + k;
            let rect = [r.u32()?, r.u32()?, r.u32()?, r.u32()?];
            if rect != Film::tile_rect(width, height, index) {
                return Err(format!("film state: tile {index} at {rect:?}, where a {width}×{height} film has {:?}", Film::tile_rect(width, height, index)));
            }
            let mut t = Tile::empty(rect, adaptive, error_bars);
            for f in t.first.iter_mut() {
                let v = [r.u64()?, r.u64()?, r.u64()?, r.u64()?].map(f64::from_bits);
                *f = FirstMoments { weighted: [v[0], v[1], v[2]], weight: v[3] };
            }
            if error_bars {
                for s in t.second.iter_mut() {
                    let mut b = [0u32; 8];
                    for x in b.iter_mut() {
                        *x = r.u32()?;
                    }
                    *s = SecondMoments::from_bits(b);
                }
            }
            if adaptive {
                for p in t.pilot.iter_mut() {
                    *p = Pilot { mean: f32::from_bits(r.u32()?), square: f32::from_bits(r.u32()?) };
                }
                for n in t.next_sample.iter_mut() {
                    *n = r.u32()?;
                }
                for a in t.active.iter_mut() {
                    *a = match r.u8()? {
                        0 => false,
                        1 => true,
                        b => return Err(format!("film state: an active flag of {b}")),
                    };
                }
            }
            tiles.push(t);
        }
        if r.at != bytes.len() {
            return Err(format!("film state: {} bytes after its last tile", bytes.len() - r.at));
        }
        Ok(TileSet { width, height, adaptive, error_bars, splat, samples, first_tile: first_tile as usize, tiles })
    }

    /// Put these tiles into `film` in place of its own, after checking they are of it.
    pub fn apply_to(self, film: &mut Film) -> Result<(), String> {
        self.check_matches(film)?;
        let start = self.first_tile;
        for (k, t) in self.tiles.into_iter().enumerate() {
            film.tiles[start + k] = t;
        }
        Ok(())
    }

    fn check_matches(&self, film: &Film) -> Result<(), String> {
        let mine = (self.width, self.height, self.adaptive, self.error_bars, self.splat);
        let theirs = (film.width, film.height, film.adaptive, film.has_error_bars(), film.splat.is_some());
        if mine != theirs {
            return Err(format!(
                "film state of a {}×{} film ({}) does not fit a {}×{} film ({})",
                self.width,
                self.height,
                describe(self.adaptive, self.error_bars, self.splat),
                film.width,
                film.height,
                describe(film.adaptive, film.has_error_bars(), film.splat.is_some())
            ));
        }
        if self.first_tile + self.tiles.len() > film.tiles.len() {
            return Err("film state holds more tiles than the film".into());
        }
        Ok(())
    }
}

fn describe(adaptive: bool, error_bars: bool, splat: bool) -> String {
    format!(
        "{}, {}, {}",
        if adaptive { "adaptive" } else { "not adaptive" },
        if error_bars { "with error bars" } else { "without error bars" },
        if splat { "splatted" } else { "sampled" }
    )
}

impl Film {
    /// The film of a whole film's tiles, read without its scene (to merge files, record.rs):
    /// its pixel values and state are exact; a splatted film's splat is the box, as it only
    /// marks the reconstruction here (no sample is added to such a film).
    pub fn from_tiles(set: TileSet) -> Film {
        let splat = if set.splat { super::splat::Splat::new(crate::scene::sensor::RFilter::Box) } else { None };
        Film {
            width: set.width,
            height: set.height,
            tiles_x: set.width.div_ceil(super::film::TILE_SIZE),
            adaptive: set.adaptive,
            splat,
            samples: set.samples,
            tiles: set.tiles,
        }
    }

    /// The whole store as bytes (module header).
    pub fn to_state(&self) -> Vec<u8> {
        TileSet::of(self, 0..self.tiles.len()).encode()
    }

    /// Replace this film's store with the state `bytes` (made by `to_state` of a film of
    /// the same size, reconstruction, error bars and adaptivity; else an error saying which
    /// differs).
    pub fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        let set = TileSet::decode(bytes)?;
        if set.first_tile != 0 || set.tiles.len() != self.tiles.len() {
            return Err(format!(
                "the film state holds tiles {}..{} of {}, not the whole film",
                set.first_tile,
                set.first_tile + set.tiles.len(),
                self.tiles.len()
            ));
        }
        self.samples = set.samples;
        set.apply_to(self)
    }

    /// Fold `other`'s samples into this film (a render of the same scene with other samples:
    /// another seed, or a disjoint range of sample indices). Both must be plain (not
    /// adaptive: their pixels' counts differ) and alike in size, reconstruction and error
    /// bars.
    pub fn merge(&mut self, other: &Film) -> Result<(), String> {
        if self.adaptive || other.adaptive {
            return Err("renders made with adaptive sampling cannot be merged (each pixel has its own sample count and deciding estimate); merge renders made with spp or a time limit".into());
        }
        TileSet::of(other, 0..0).check_matches(self)?;
        let errors = self.has_error_bars();
        for (mine, theirs) in self.tiles.iter_mut().zip(&other.tiles) {
            for i in 0..mine.first.len() {
                let part_second = if errors { Some(&theirs.second[i]) } else { None };
                let second = if errors { Some(&mut mine.second[i]) } else { None };
                fold_stored(&mut mine.first[i], second, &theirs.first[i], part_second);
            }
        }
        self.samples = self.samples.checked_add(other.samples).ok_or("the merged render would have more than 2³² − 1 samples per pixel")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::film::Reconstruction;
    use crate::render::tile_window::TileWindow;
    use crate::scene::sensor::RFilter;

    fn film_with_samples(adaptive: bool, seed: u64) -> Film {
        films_of(adaptive, &[seed])
    }

    /// A film that folded the windows of every seed's samples in turn.
    fn films_of(adaptive: bool, seeds: &[u64]) -> Film {
        let mut film = Film::new(37, 21, adaptive, true, RFilter::Gaussian { stddev: 0.5 }, Reconstruction::Splat);
        let pad = film.pad();
        let splat = film.splat.unwrap();
        let mut window = TileWindow::default();
        let n = film.tiles.len();
        for (seed, t) in seeds.iter().flat_map(|&s| (0..n).map(move |t| (s, t))) {
            let mut rng = crate::mc::rng::Pcg32::new(seed, t as u64);
            let tile = &film.tiles[t];
            window.reset([tile.x0, tile.y0, tile.width, tile.height], pad, film.width, film.height);
            for _ in 0..50 {
                let x = tile.x0 as f64 + rng.next_f64() * tile.width as f64;
                let y = tile.y0 as f64 + rng.next_f64() * tile.height as f64;
                let rgb = [rng.next_f64(), 2.0 * rng.next_f64(), 0.5];
                let luminance = crate::render::film::LUMINANCE.iter().zip(rgb).map(|(w, c)| w * c).sum();
                let l = [rgb[0], rgb[1], rgb[2], luminance];
                window.add_splat(&splat, x, y, l);
            }
            for k in 0..film.tiles.len() {
                film.tiles[k].fold(&window);
            }
        }
        film.samples = 3;
        if adaptive {
            film.tiles[1].next_sample[5] = 7;
            film.tiles[1].active[5] = false;
            film.tiles[2].pilot[0].add(0.25, 1);
        }
        film
    }

    #[test]
    fn film_state_round_trips_to_the_bit() {
        for adaptive in [false, true] {
            let film = film_with_samples(adaptive, 3);
            let bytes = film.to_state();
            let mut back = Film::new(37, 21, adaptive, true, RFilter::Gaussian { stddev: 0.5 }, Reconstruction::Splat);
            back.restore(&bytes).unwrap();
            assert_eq!(back.to_state(), bytes);
            assert_eq!(back.samples, 3);
            let (a, b) = (film.pixels(), back.pixels());
            for (p, q) in a.iter().zip(&b) {
                assert_eq!(p.mean.map(f64::to_bits), q.mean.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn film_states_that_do_not_fit_are_refused() {
        let film = film_with_samples(false, 3);
        let bytes = film.to_state();
        let mut other = Film::new(36, 21, false, true, RFilter::Gaussian { stddev: 0.5 }, Reconstruction::Splat);
        let e = other.restore(&bytes).unwrap_err();
        assert!(e.contains("tile") || e.contains("fit"), "{e}");
        let mut same = Film::new(37, 21, false, false, RFilter::Gaussian { stddev: 0.5 }, Reconstruction::Splat);
        assert!(same.restore(&bytes).unwrap_err().contains("without error bars"));
        // every truncation and a trailing byte are errors, never a panic
        let mut fresh = Film::new(37, 21, false, true, RFilter::Gaussian { stddev: 0.5 }, Reconstruction::Splat);
        for cut in [0, 3, 4, 20, 41, bytes.len() / 2, bytes.len() - 1] {
            assert!(fresh.restore(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(fresh.restore(&longer).unwrap_err().contains("after"));
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert!(fresh.restore(&bad).unwrap_err().contains("magic"));
        // a header that claims more tiles than its bytes hold is refused before any allocation
        // (found by the film_state fuzz target: it asked for 75 GB)
        let mut huge = b"MLXF\x01\0\0\0\x06\0\x06\0\0\0\x06\0\0\0\x06\x02".to_vec();
        huge.extend_from_slice(&[0; 11]);
        huge.push(1);
        huge.extend_from_slice(&[0x21, 0, 0, 0, 0, 0, 0, 0]);
        huge.extend_from_slice(&[0; 7]);
        huge.extend_from_slice(&[6, 0, 0x3e, 0, 0, 0, 0, 0, 0x56, 0x3c, 0x99, 0x27, 0x52, 0x3c, 0xca, 0x3f, 0xe5]);
        assert!(TileSet::decode(&huge).is_err());
    }

    #[test]
    fn merged_films_hold_the_union_of_their_samples() {
        // the union's estimate: merge two films, and compare with one film that folded the
        // windows of both (the same samples, grouped otherwise: equal to rounding)
        let a = film_with_samples(false, 3);
        let b = film_with_samples(false, 4);
        let mut merged = a.clone();
        merged.merge(&b).unwrap();
        assert_eq!(merged.samples, 6);
        let both = films_of(false, &[3, 4]);
        let (pm, pu) = (merged.pixels(), both.pixels());
        for k in 0..pm.len() {
            for c in 0..4 {
                // means in f64; errors from f32 second moments, folded in another grouping
                let close = |x: f64, y: f64, tol: f64| (x.is_nan() && y.is_nan()) || (x - y).abs() <= tol * y.abs().max(1e-12);
                assert!(close(pm[k].mean[c], pu[k].mean[c], 1e-12), "pixel {k} channel {c}: {} vs {}", pm[k].mean[c], pu[k].mean[c]);
                assert!(close(pm[k].std_error[c], pu[k].std_error[c], 1e-4), "pixel {k} channel {c}: {} vs {}", pm[k].std_error[c], pu[k].std_error[c]);
            }
        }
        let adaptive = film_with_samples(true, 5);
        assert!(merged.clone().merge(&adaptive).unwrap_err().contains("adaptive"));
    }
}
