//! What an EXR written by montelux carries so that a render can be resumed or merged: which
//! scene (its fingerprint, scene/fingerprint.rs), which settings (everything that decides
//! the image besides the samples: size, crop, filter, film, sampler, estimator, error bars,
//! adaptivity), which samples (seed and sample-index ranges), and the film's store itself
//! (film_state.rs). As one EXR header attribute, `montelux.render` (bytes, deflated: a text
//! head of `scene`, `settings` and `samples` lines — `seed:from-until` ranges, `;`-separated
//! — then the film's state); viewers skip it.
//!
//! Merging two records needs equal scenes and settings and disjoint samples (another seed,
//! or other sample indices of the same seed); the film is the fold of both (film_state.rs),
//! so the merge is the render of the union of the samples, with its error bars. Resuming
//! needs one seed and samples from 0: the render goes on from its last sample index.

use std::io::{Read, Write};

use super::film::Film;
use super::film_state::TileSet;
use super::options::RenderOptions;
use super::world::World;
use crate::image::Attribute;

/// Sample indices [from, until) of every pixel, drawn with `seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleRange {
    pub seed: u64,
    pub from: u32,
    pub until: u32,
}

#[derive(Clone, Debug)]
pub struct RenderRecord {
    pub scene: u64,
    pub settings: String,
    pub samples: Vec<SampleRange>,
    pub film: Film,
}

/// The settings line of a render of `world` with `options` (module header).
pub fn settings(world: &World, options: &RenderOptions) -> String {
    let (w, h) = world.size();
    let adaptive = options.adaptive && options.target_error.is_some();
    let mut s = format!(
        "size {w}x{h} crop {},{} filter {:?} reconstruction {} sampler {} method {:?} error_bars {}",
        world.crop.0,
        world.crop.1,
        world.filter.x().filter(),
        options.reconstruction.name(),
        options.sampler.name(),
        options.method,
        options.error_bars || (options.target_error.is_some() && !adaptive),
    );
    if adaptive {
        // which pixels retire depends on these
        s.push_str(&format!(" adaptive target {:?} fraction {:?} min_spp {}", options.target_error, options.target_fraction, options.min_spp));
    }
    s
}

fn ranges_text(ranges: &[SampleRange]) -> String {
    ranges.iter().map(|r| format!("{}:{}-{}", r.seed, r.from, r.until)).collect::<Vec<_>>().join(";")
}

fn parse_ranges(text: &str) -> Result<Vec<SampleRange>, String> {
    text.split(';')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let bad = || format!("{ATTRIBUTE}: samples {p:?} is not seed:from-until");
            let (seed, span) = p.split_once(':').ok_or_else(bad)?;
            let (from, until) = span.split_once('-').ok_or_else(bad)?;
            let r = SampleRange { seed: seed.parse().map_err(|_| bad())?, from: from.parse().map_err(|_| bad())?, until: until.parse().map_err(|_| bad())? };
            if r.from > r.until {
                return Err(bad());
            }
            Ok(r)
        })
        .collect()
}

/// Ranges sorted, and those of one seed that meet joined.
fn coalesce(mut ranges: Vec<SampleRange>) -> Vec<SampleRange> {
    ranges.sort_by_key(|r| (r.seed, r.from));
    let mut out: Vec<SampleRange> = Vec::new();
    for r in ranges {
        match out.last_mut() {
            Some(last) if last.seed == r.seed && last.until == r.from => last.until = r.until,
            _ => out.push(r),
        }
    }
    out
}

/// The name of the one EXR attribute a record is written as.
pub const ATTRIBUTE: &str = "montelux.render";

/// The EXR attribute of a record of these parts (module header): one attribute, as the EXR
/// writer orders several by a hash map, and a file must be the same bytes on every run.
pub fn record_attributes(scene: u64, settings: &str, samples: &[SampleRange], film: &Film) -> Vec<(String, Attribute)> {
    let mut deflated = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    let head = format!("montelux-render 1\nscene {scene:016x}\nsettings {settings}\nsamples {}\n\n", ranges_text(samples));
    deflated.write_all(head.as_bytes()).expect("writing to memory");
    deflated.write_all(&film.to_state()).expect("writing to memory");
    vec![(ATTRIBUTE.into(), Attribute::Bytes(deflated.finish().expect("writing to memory")))]
}

impl RenderRecord {
    /// The record of a film rendered with `options` (seed) over sample indices [from, until).
    pub fn new(scene: u64, world: &World, options: &RenderOptions, film: Film, from: u32) -> RenderRecord {
        let until = if film.adaptive { film.tiles.iter().flat_map(|t| t.next_sample.iter().copied()).max().unwrap_or(0) } else { film.samples };
        RenderRecord { scene, settings: settings(world, options), samples: vec![SampleRange { seed: options.seed, from, until }], film }
    }

    /// The EXR attributes (module header).
    pub fn attributes(&self) -> Vec<(String, Attribute)> {
        record_attributes(self.scene, &self.settings, &self.samples, &self.film)
    }

    /// The record in an EXR's attributes; an error saying what is missing or wrong (an EXR
    /// not written by a render of montelux has none).
    pub fn from_attributes(attributes: &[(String, Attribute)]) -> Result<RenderRecord, String> {
        let Some((_, value)) = attributes.iter().find(|(n, _)| n == ATTRIBUTE) else {
            return Err(format!("it has no {ATTRIBUTE} attribute: only an EXR that montelux rendered (0.1 or later) can be resumed or merged"));
        };
        let Attribute::Bytes(deflated) = value else {
            return Err(format!("its {ATTRIBUTE} attribute is not bytes"));
        };
        let mut all = Vec::new();
        flate2::read::ZlibDecoder::new(deflated.as_slice())
            .take(crate::input::bounded::MAX_IMAGE_BYTES)
            .read_to_end(&mut all)
            .map_err(|e| format!("{ATTRIBUTE}: {e}"))?;
        let split = all.windows(2).position(|w| w == b"\n\n").ok_or_else(|| format!("{ATTRIBUTE}: no header"))?;
        let head = std::str::from_utf8(&all[..split]).map_err(|_| format!("{ATTRIBUTE}: the header is not text"))?;
        let state = &all[split + 2..];
        let mut lines = head.lines();
        if lines.next() != Some("montelux-render 1") {
            return Err(format!("{ATTRIBUTE}: not a montelux render record of version 1"));
        }
        let mut field = |name: &str| {
            let line = lines.next().unwrap_or_default();
            line.strip_prefix(name).and_then(|v| v.strip_prefix(' ')).map(str::to_string).ok_or_else(|| format!("{ATTRIBUTE}: no {name} line"))
        };
        let scene = u64::from_str_radix(&field("scene")?, 16).map_err(|e| format!("{ATTRIBUTE}: scene: {e}"))?;
        let settings = field("settings")?;
        let samples = parse_ranges(&field("samples")?)?;
        let set = TileSet::decode(state)?;
        let whole = (set.width.div_ceil(super::film::TILE_SIZE) * set.height.div_ceil(super::film::TILE_SIZE)) as usize;
        if set.first_tile != 0 || set.tiles.len() != whole {
            return Err(format!("{ATTRIBUTE} holds part of a film, not all of it"));
        }
        let film = Film::from_tiles(set);
        Ok(RenderRecord { scene, settings, samples, film })
    }

    /// The record of the EXR at `path`; errors name the file.
    pub fn read(path: &std::path::Path) -> Result<RenderRecord, String> {
        let attributes = crate::image::read_exr_attributes(path).map_err(|e| e.to_string())?;
        RenderRecord::from_attributes(&attributes).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The seed a resume of this record draws with (its only seed), to resolve the options by.
    pub fn seed(&self) -> Option<u64> {
        match self.samples.as_slice() {
            [r] => Some(r.seed),
            _ => None,
        }
    }

    /// The film to resume (render_loop.rs `render_with`) for a render of the scene of
    /// fingerprint `scene`, `world` and `options`: this record's, checked (`resume_point`)
    /// and in a film of these options.
    pub fn resume_film(&self, scene: u64, world: &World, options: &RenderOptions) -> Result<Film, String> {
        let point = self.resume_point(scene, &settings(world, options))?;
        if point.seed != options.seed {
            return Err(format!("it was rendered with seed {}; resume it with that seed (or none), not {}", point.seed, options.seed));
        }
        let mut film = super::render_loop::new_film(world, options);
        film.restore(&self.film.to_state())?;
        Ok(film)
    }

    /// Fold `other` into this record (module header).
    pub fn merge(&mut self, other: &RenderRecord) -> Result<(), String> {
        if self.scene != other.scene {
            return Err(format!("they are renders of different scenes (fingerprints {:016x} and {:016x})", self.scene, other.scene));
        }
        if self.settings != other.settings {
            return Err(format!("they were rendered with different settings:\n  {}\n  {}", self.settings, other.settings));
        }
        for a in &self.samples {
            for b in &other.samples {
                if a.seed == b.seed && a.from < b.until && b.from < a.until {
                    return Err(format!(
                        "both hold samples {}..{} of seed {}: the same samples would count twice (render the other with another seed, or resume it)",
                        a.from.max(b.from),
                        a.until.min(b.until),
                        a.seed
                    ));
                }
            }
        }
        self.film.merge(&other.film)?;
        self.samples = coalesce(self.samples.iter().chain(&other.samples).copied().collect());
        Ok(())
    }

    /// Where a resumed render goes on: the seed, after checking the record holds one range
    /// of it from sample 0 and was made of this scene with these settings.
    pub fn resume_point(&self, scene: u64, settings: &str) -> Result<SampleRange, String> {
        if self.scene != scene {
            return Err(format!("it is a render of another scene (fingerprint {:016x}; this scene's is {scene:016x})", self.scene));
        }
        if self.settings != settings {
            return Err(format!("it was rendered with other settings:\n  it:   {}\n  here: {settings}", self.settings));
        }
        match self.samples.as_slice() {
            [r] if r.from == 0 => Ok(*r),
            _ => Err(format!("it holds the samples {}: only a render of one seed from sample 0 can be resumed", ranges_text(&self.samples))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_ranges_round_trip_and_join() {
        let r = vec![SampleRange { seed: 2, from: 16, until: 32 }, SampleRange { seed: 1, from: 0, until: 8 }, SampleRange { seed: 2, from: 0, until: 16 }];
        assert_eq!(parse_ranges(&ranges_text(&r)).unwrap(), r);
        assert_eq!(coalesce(r), vec![SampleRange { seed: 1, from: 0, until: 8 }, SampleRange { seed: 2, from: 0, until: 32 }]);
        for bad in ["1:2", "x:0-1", "1:5-2", "1:0-"] {
            assert!(parse_ranges(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn hostile_records_are_errors_not_panics() {
        let film = Film::new(20, 20, false, true, crate::scene::sensor::RFilter::Box, super::super::film::Reconstruction::Splat);
        let good = record_attributes(7, "size 20x20", &[SampleRange { seed: 1, from: 0, until: 4 }], &film);
        let record = RenderRecord::from_attributes(&good).unwrap();
        assert_eq!((record.scene, record.film.width, record.samples.len(), record.settings.as_str()), (7, 20, 1, "size 20x20"));
        let with = |value: Attribute| RenderRecord::from_attributes(&[(ATTRIBUTE.to_string(), value)]).map(|_| ()).unwrap_err();
        assert!(with(Attribute::Bytes(vec![1, 2, 3])).contains(ATTRIBUTE));
        let Attribute::Bytes(deflated) = &good[0].1 else { panic!() };
        assert!(!with(Attribute::Bytes(deflated[..deflated.len() / 2].to_vec())).is_empty());
        let deflate = |b: &[u8]| {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            z.write_all(b).unwrap();
            Attribute::Bytes(z.finish().unwrap())
        };
        for bad in [
            &b"montelux-render 1\nscene zz\nsettings s\nsamples 1:0-4\n\nMLXF"[..],
            b"montelux-render 2\n\n",
            b"no header",
            b"montelux-render 1\nscene 07\nsettings s\nsamples 1:0-4\n\nMLXF\x01",
        ] {
            assert!(!with(deflate(bad)).is_empty());
        }
        assert!(with(Attribute::Text("x".into())).contains("not bytes"));
        assert!(RenderRecord::from_attributes(&[]).unwrap_err().contains("only an EXR that montelux rendered"));
    }
}
