//! `gridvolume`: values on a grid of voxels read from a Mitsuba `.vol` file, as Mitsuba 3's
//! `GridVolume` (a Dr.Jit `Texture3f`) evaluates them in its RGB variants.
//!
//! A world point p is taken to the volume's unit cube by u = L·p, L = to_world⁻¹, or with
//! `use_grid_bbox` L = B·to_world⁻¹ where B maps the file's box [b₀, b₁] onto the unit cube,
//! B(q) = (q − b₀)/(b₁ − b₀) (Mitsuba's `bbox_transform() * m_to_local`). With the grid's
//! resolution (r_x, r_y, r_z), voxels are cell-centred (voxel i covers [i, i + 1)/r):
//!   `nearest`:   v(u) = V[w(⌊u·r⌋)]
//!   `trilinear`: x = u·r − ½, i = ⌊x⌋, f = x − i:
//!                v(u) = Σ_{c ∈ {0,1}³} Π_k (c_k ? f_k : 1 − f_k) · V[w(i + c)]
//! where w applies the wrap mode to each integer index (Dr.Jit's `tex_wrap`): `clamp`
//! min(max(i, 0), r − 1); `repeat` i mod r; `mirror` m = i mod 2r, then m < r ? m : 2r − 1 − m
//! (the border voxel repeated at the turn, period 2r). Points outside the unit cube are thus
//! defined by the wrap mode, as in Mitsuba.
//!
//! `eval` is RGB: a one-channel grid gives (v, v, v), a three-channel one its channels as
//! stored (RGB variants do no spectral upsampling, so `raw` changes nothing). `eval_1` is
//! the value of a one-channel grid and the luminance 0.212671 R + 0.715160 G + 0.072169 B of
//! a three-channel one. `max` is the largest stored value over all voxels and channels
//! (`max_value` overrides it, as in Mitsuba; the majorant grid reads the voxels instead).
//!
//! The `.vol` file (version 3, little endian): bytes `V O L 3`, i32 encoding (1: float32),
//! i32 r_x, r_y, r_z, i32 channels, six f32 (x_min, y_min, z_min, x_max, y_max, z_max), then
//! the f32 values, `data[((z·r_y + y)·r_x + x)·channels + c]`. The file must be exactly
//! 48 + 4·r_x·r_y·r_z·channels bytes (a truncated or padded file is refused), at most
//! [`MAX_VOL_BYTES`]; resolutions must be ≥ 1; channels 1 or 3 (6, an SGGX phase-function
//! grid, is refused: montelux has no `sggx` phase). A NaN or infinite value is refused
//! (naming the voxel); negative values load (the medium decides what it accepts). The box
//! is checked (finite, positive extent) only when `use_grid_bbox` uses it.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the `.vol` file (searched in the `<path>` folders and the scene's) |
//! | `use_grid_bbox` | boolean | false | place the grid in the file's box (then `to_world`) instead of the unit cube |
//! | `filter_type` | string | `trilinear` | `trilinear` or `nearest` |
//! | `wrap_mode` | string | `clamp` | `clamp`, `repeat` or `mirror`: the value outside the unit cube |
//! | `to_world` | transform | identity | unit cube (or file box) → world |
//! | `max_value` | float | the data's maximum | overrides `max()` |
//! | `raw` | boolean | false | read; no effect in RGB mode |
//! | `accel` | boolean | true | read; no effect (no hardware textures) |

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use glam::{Affine3A, Vec3};

use super::{world_box, Volume};
use crate::geometry::Bounds3;
use crate::input::{excerpt, read_bounded};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::load_options::Interrupt;
use crate::scene::properties::{BuildContext, Properties};

/// Largest `.vol` file (4 GiB: 10⁹ single-channel voxels, a 1000³ grid).
pub const MAX_VOL_BYTES: u64 = 4 << 30;

/// Size of the `.vol` header in bytes.
pub const VOL_HEADER_BYTES: usize = 48;

/// How values between voxel centres are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    Trilinear,
    Nearest,
}

/// What indices outside the grid mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Clamp,
    Repeat,
    Mirror,
}

impl Wrap {
    /// The voxel index that stands for the integer index `i` on an axis of `n` voxels (n ≥ 1).
    #[inline]
    pub fn index(self, i: i64, n: usize) -> usize {
        let n = n as i64;
        (match self {
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m < n {
                    m
                } else {
                    2 * n - 1 - m
                }
            }
        }) as usize
    }
}

/// The contents of a `.vol` file.
#[derive(Clone, PartialEq)]
pub struct VolData {
    /// Voxels along x, y, z.
    pub res: [usize; 3],
    /// 1 or 3.
    pub channels: usize,
    /// The box written in the file (min, max), as read (unchecked).
    pub bbox: [Vec3; 2],
    /// `data[((z·r_y + y)·r_x + x)·channels + c]`.
    pub data: Vec<f32>,
}

impl fmt::Debug for VolData {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "VolData {{ res: {:?}, channels: {}, bbox: {:?}, {} values }}", self.res, self.channels, self.bbox, self.data.len())
    }
}

/// Parse a `.vol` file's bytes (format in the module header); errors say what is wrong
/// without naming the file (the caller does). The interrupt is polled while converting.
pub fn parse_vol(bytes: &[u8], interrupt: Interrupt) -> SceneResult<VolData> {
    let bad = |m: String| SceneError::new(m);
    if bytes.len() < VOL_HEADER_BYTES {
        if bytes.len() < 3 || &bytes[..3] != b"VOL" {
            return Err(bad("not a .vol file (it does not start with \"VOL\")".into()));
        }
        return Err(bad(format!("truncated .vol header ({} bytes; the header has {VOL_HEADER_BYTES})", bytes.len())));
    }
    if &bytes[..3] != b"VOL" {
        return Err(bad("not a .vol file (it does not start with \"VOL\")".into()));
    }
    if bytes[3] != 3 {
        return Err(bad(format!(".vol version {} is not supported (only version 3)", bytes[3])));
    }
    let i32_at = |o: usize| i32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let f32_at = |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let encoding = i32_at(4);
    if encoding != 1 {
        return Err(bad(format!(".vol encoding {encoding} is not supported (only 1, float32)")));
    }
    let dims = [i32_at(8), i32_at(12), i32_at(16)];
    if dims.iter().any(|&d| d < 1) {
        return Err(bad(format!("bad .vol resolution {} × {} × {} (each must be ≥ 1)", dims[0], dims[1], dims[2])));
    }
    let channels = i32_at(20);
    match channels {
        1 | 3 => {}
        6 => return Err(bad("a 6-channel .vol file (SGGX phase-function parameters) is not supported: montelux has no sggx phase function".into())),
        c => return Err(bad(format!("a .vol file with {c} channels is not supported (1 or 3)"))),
    }
    let res = dims.map(|d| d as usize);
    let channels = channels as usize;
    let values = (res[0] as u64).checked_mul(res[1] as u64).and_then(|v| v.checked_mul(res[2] as u64)).and_then(|v| v.checked_mul(channels as u64));
    let expected = values.and_then(|v| v.checked_mul(4)).and_then(|b| b.checked_add(VOL_HEADER_BYTES as u64));
    match expected {
        Some(e) if e == bytes.len() as u64 => {}
        Some(e) if e > bytes.len() as u64 => {
            return Err(bad(format!(
                "truncated .vol file: {} × {} × {} voxels × {channels} channels need {e} bytes, the file has {}",
                res[0],
                res[1],
                res[2],
                bytes.len()
            )))
        }
        Some(e) => {
            return Err(bad(format!(
                ".vol file longer than its header says: {} × {} × {} voxels × {channels} channels need {e} bytes, the file has {}",
                res[0],
                res[1],
                res[2],
                bytes.len()
            )))
        }
        None => return Err(bad(format!("absurd .vol size {} × {} × {} × {channels}", res[0], res[1], res[2]))),
    }
    let bbox = [Vec3::new(f32_at(24), f32_at(28), f32_at(32)), Vec3::new(f32_at(36), f32_at(40), f32_at(44))];
    let body = &bytes[VOL_HEADER_BYTES..];
    let mut data = Vec::with_capacity(body.len() / 4);
    const CHUNK: usize = 1 << 20;
    for (k, chunk) in body.chunks(4 * CHUNK).enumerate() {
        if k > 0 {
            interrupt.check()?;
        }
        let base = k * CHUNK;
        for (j, b) in chunk.chunks_exact(4).enumerate() {
            let v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            if !v.is_finite() {
                let i = base + j;
                let (c, voxel) = (i % channels, i / channels);
                let (x, y, z) = (voxel % res[0], (voxel / res[0]) % res[1], voxel / (res[0] * res[1]));
                return Err(bad(format!("the .vol file holds {v} at voxel (x {x}, y {y}, z {z}), channel {c}: values must be finite")));
            }
            data.push(v);
        }
    }
    Ok(VolData { res, channels, bbox, data })
}

/// A grid of voxels as the renderer evaluates it (formulas in the module header).
#[derive(Clone, PartialEq)]
pub struct GridVolume {
    res: [usize; 3],
    channels: usize,
    data: Box<[f32]>,
    filter: Filter,
    wrap: Wrap,
    /// World → unit cube (the file's box map included).
    to_local: Affine3A,
    /// World box of the unit cube.
    bbox: Bounds3,
    /// `max()`: `max_value`, or the data's maximum.
    max: f32,
    /// The largest stored value.
    data_max: f32,
}

impl fmt::Debug for GridVolume {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GridVolume")
            .field("res", &self.res)
            .field("channels", &self.channels)
            .field("filter", &self.filter)
            .field("wrap", &self.wrap)
            .field("to_local", &self.to_local)
            .field("max", &self.max)
            .finish_non_exhaustive()
    }
}

impl GridVolume {
    /// A grid from its voxels (`data` laid out as in the file, `res` ≥ 1, 1 or 3 channels,
    /// finite values), seen from the world through `to_local` (world → unit cube).
    pub fn new(res: [usize; 3], channels: usize, data: Vec<f32>, filter: Filter, wrap: Wrap, to_local: Affine3A) -> Result<GridVolume, String> {
        if res.contains(&0) || !(channels == 1 || channels == 3) {
            return Err(format!("bad grid: resolution {res:?}, {channels} channels"));
        }
        let n = res.iter().try_fold(channels, |a, &r| a.checked_mul(r));
        if n != Some(data.len()) {
            return Err(format!("bad grid: {} values for resolution {res:?} × {channels} channels", data.len()));
        }
        if data.iter().any(|v| !v.is_finite()) {
            return Err("bad grid: values must be finite".into());
        }
        if !to_local.is_finite() || to_local.matrix3.determinant() == 0.0 {
            return Err("bad grid: its transform must be finite and invertible".into());
        }
        let data_max = data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let bbox = world_box(&to_local.inverse());
        Ok(GridVolume { res, channels, data: data.into_boxed_slice(), filter, wrap, to_local, bbox, max: data_max, data_max })
    }

    /// The same grid with `max()` overridden (`max_value`).
    pub fn with_max(mut self, max: f32) -> GridVolume {
        self.max = max;
        self
    }

    /// Voxels along x, y, z.
    pub fn res(&self) -> [usize; 3] {
        self.res
    }
    pub fn channels(&self) -> usize {
        self.channels
    }
    pub fn filter(&self) -> Filter {
        self.filter
    }
    pub fn wrap(&self) -> Wrap {
        self.wrap
    }
    /// World → unit cube.
    pub fn to_local(&self) -> Affine3A {
        self.to_local
    }
    /// World box of the unit cube.
    pub fn bbox(&self) -> Bounds3 {
        self.bbox
    }
    /// `max_value`, or the largest stored value.
    pub fn max(&self) -> f32 {
        self.max
    }
    /// The largest stored value (over all voxels and channels).
    pub fn data_max(&self) -> f32 {
        self.data_max
    }

    /// The largest channel of voxel (x, y, z) (indices within the grid).
    #[inline]
    pub fn voxel_max(&self, x: usize, y: usize, z: usize) -> f32 {
        let i = self.offset(x, y, z);
        if self.channels == 1 {
            self.data[i]
        } else {
            self.data[i].max(self.data[i + 1]).max(self.data[i + 2])
        }
    }

    #[inline]
    fn offset(&self, x: usize, y: usize, z: usize) -> usize {
        ((z * self.res[1] + y) * self.res[0] + x) * self.channels
    }

    /// Voxel (x, y, z) as RGB (a single channel splat).
    #[inline]
    fn texel(&self, x: usize, y: usize, z: usize) -> Vec3 {
        let i = self.offset(x, y, z);
        if self.channels == 1 {
            Vec3::splat(self.data[i])
        } else {
            Vec3::new(self.data[i], self.data[i + 1], self.data[i + 2])
        }
    }

    /// ⌊x⌋ as an integer index (clamped far outside the grid, where every wrap mode has
    /// long since repeated or clamped).
    #[inline]
    fn floor_index(x: f32) -> i64 {
        x.floor().clamp(-1.0e9, 1.0e9) as i64
    }

    /// The value at unit-cube point u (three channels).
    #[inline]
    pub fn lookup(&self, u: Vec3) -> Vec3 {
        if !u.is_finite() {
            return Vec3::ZERO;
        }
        let r = Vec3::new(self.res[0] as f32, self.res[1] as f32, self.res[2] as f32);
        let w = self.wrap;
        match self.filter {
            Filter::Nearest => {
                let p = u * r;
                let ix = w.index(Self::floor_index(p.x), self.res[0]);
                let iy = w.index(Self::floor_index(p.y), self.res[1]);
                let iz = w.index(Self::floor_index(p.z), self.res[2]);
                self.texel(ix, iy, iz)
            }
            Filter::Trilinear => {
                let p = u * r - Vec3::splat(0.5);
                let f = p.floor();
                let t = p - f;
                let (i, j, k) = (Self::floor_index(f.x), Self::floor_index(f.y), Self::floor_index(f.z));
                let (x0, x1) = (w.index(i, self.res[0]), w.index(i + 1, self.res[0]));
                let (y0, y1) = (w.index(j, self.res[1]), w.index(j + 1, self.res[1]));
                let (z0, z1) = (w.index(k, self.res[2]), w.index(k + 1, self.res[2]));
                let lerp = |a: Vec3, b: Vec3, s: f32| a * (1.0 - s) + b * s;
                let c00 = lerp(self.texel(x0, y0, z0), self.texel(x1, y0, z0), t.x);
                let c10 = lerp(self.texel(x0, y1, z0), self.texel(x1, y1, z0), t.x);
                let c01 = lerp(self.texel(x0, y0, z1), self.texel(x1, y0, z1), t.x);
                let c11 = lerp(self.texel(x0, y1, z1), self.texel(x1, y1, z1), t.x);
                lerp(lerp(c00, c10, t.y), lerp(c01, c11, t.y), t.z)
            }
        }
    }

    /// The value at world point p (three channels).
    #[inline]
    pub fn eval(&self, p: Vec3) -> Vec3 {
        self.lookup(self.to_local.transform_point3(p))
    }

    /// One value at world point p: the value (one channel) or the luminance (three).
    #[inline]
    pub fn eval_1(&self, p: Vec3) -> f32 {
        let v = self.eval(p);
        if self.channels == 1 {
            v.x
        } else {
            super::luminance(v)
        }
    }
}

/// The map B of the file's box [b₀, b₁] onto the unit cube, B(q) = (q − b₀)/(b₁ − b₀);
/// an error unless the box is finite with a positive extent on every axis.
pub fn bbox_transform(bbox: [Vec3; 2]) -> Result<Affine3A, String> {
    let [lo, hi] = bbox;
    let ext = hi - lo;
    if !(lo.is_finite() && hi.is_finite() && ext.is_finite() && ext.min_element() > 0.0) {
        return Err(format!("use_grid_bbox: the file's box ({lo}, {hi}) must be finite with max > min on every axis"));
    }
    let inv = ext.recip();
    Ok(Affine3A::from_scale(inv) * Affine3A::from_translation(-lo))
}

/// A string parameter among `choices` (the first is the default).
pub(super) fn choice<T: Copy>(props: &Properties, name: &str, choices: &[(&str, T)]) -> SceneResult<T> {
    match props.opt_string(name)? {
        None => Ok(choices[0].1),
        Some((s, loc)) => match choices.iter().find(|(n, _)| *n == s) {
            Some((_, v)) => Ok(*v),
            None => {
                let names: Vec<&str> = choices.iter().map(|c| c.0).collect();
                Err(loc.err(format!("unknown {name} {} (expected {})", excerpt(&s), names.join(", "))))
            }
        },
    }
}

/// `to_world` as an affine map (identity when absent).
pub(super) fn to_world(props: &Properties) -> SceneResult<Affine3A> {
    let loc = props.all().iter().find(|p| p.name == "to_world").map(|p| p.loc.clone());
    match props.transform("to_world")? {
        None => Ok(Affine3A::IDENTITY),
        Some(t) => {
            let a = Affine3A::from_mat4(t.matrix);
            if !a.is_finite() || !(a.matrix3.determinant().abs() > 0.0) || !a.inverse().is_finite() {
                let loc = loc.as_ref().unwrap_or(props.loc);
                return Err(loc.err("to_world must be an invertible affine transform"));
            }
            Ok(a)
        }
    }
}

/// The `gridvolume` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext) -> SceneResult<Volume> {
    let (path, name) = cx.resolve_file(props, "filename")?;
    let file_loc = props.get("filename").map(|p| p.loc.clone()).unwrap_or_else(|| props.loc.clone());
    let use_grid_bbox = props.bool("use_grid_bbox", false)?;
    let filter = choice(props, "filter_type", &[("trilinear", Filter::Trilinear), ("nearest", Filter::Nearest)])?;
    let wrap = choice(props, "wrap_mode", &[("clamp", Wrap::Clamp), ("repeat", Wrap::Repeat), ("mirror", Wrap::Mirror)])?;
    props.bool("raw", false)?;
    props.bool("accel", true)?;
    let to_world = to_world(props)?;
    let max_value = props.opt_float("max_value")?;
    if let Some(m) = max_value {
        if !m.is_finite() {
            let loc = props.all().iter().find(|p| p.name == "max_value").map(|p| &p.loc).unwrap_or(props.loc);
            return Err(loc.err(format!("max_value must be finite, got {m}")));
        }
    }
    let fail = |msg: String| file_loc.err(format!("filename {} ({}): {msg}", excerpt(&name), path.display()));
    let vol = load_vol(&path, cx.interrupt()).map_err(|e| if e.is_interrupted() { e.in_file(&path) } else { fail(e.message) })?;
    let mut to_local = to_world.inverse();
    if use_grid_bbox {
        to_local = bbox_transform(vol.bbox).map_err(fail)? * to_local;
    }
    let grid = GridVolume::new(vol.res, vol.channels, vol.data, filter, wrap, to_local).map_err(fail)?;
    let grid = match max_value {
        Some(m) => grid.with_max(m),
        None => grid,
    };
    Ok(Volume::Grid(Arc::new(grid)))
}

/// Read and parse the `.vol` file at `path` (bounded read).
pub fn load_vol(path: &Path, interrupt: Interrupt) -> SceneResult<VolData> {
    let bytes = read_bounded(path, MAX_VOL_BYTES).map_err(|e| SceneError::new(format!("cannot read: {e}")))?;
    parse_vol(&bytes, interrupt)
}

/// The bytes of a `.vol` file holding `data` (for tests and tools).
pub fn write_vol(res: [usize; 3], channels: usize, bbox: [Vec3; 2], data: &[f32]) -> Vec<u8> {
    let mut out = Vec::with_capacity(VOL_HEADER_BYTES + 4 * data.len());
    out.extend_from_slice(b"VOL");
    out.push(3);
    out.extend_from_slice(&1i32.to_le_bytes());
    for r in res {
        out.extend_from_slice(&(r as i32).to_le_bytes());
    }
    out.extend_from_slice(&(channels as i32).to_le_bytes());
    for v in [bbox[0].x, bbox[0].y, bbox[0].z, bbox[1].x, bbox[1].y, bbox[1].z] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}
