//! The property bag a plugin reads its parameters from (Mitsuba 3's `Properties`), and what
//! a plugin may ask of the scene being built ([`BuildContext`]).
//!
//! The scene reader (load/mitsuba_xml.rs) knows only syntax: it turns each element into a
//! [`Properties`] — typed values by name, each with the file and line it was written at — and
//! hands it to the plugin the registry (registry.rs) names for the element. The plugin reads
//! what it takes, with its defaults (`float("alpha", 0.1)`, `spectrum(cx, "reflectance", …)`),
//! and the reader then calls [`Properties::finish`]: a property nobody read is an error
//! naming it, its file and line (Mitsuba's "unreferenced property").
//!
//! Object-valued properties (a nested or referenced `<texture>`, `<spectrum>`, `<bsdf>`) are
//! built on first read, through the [`BuildContext`], so objects are built in the order the
//! plugins ask for them and a reference cycle is caught where it closes.

use std::cell::Cell;
use std::fmt;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;

use glam::Vec3;

use super::color::{spectrum_to_rgb, SpectrumRole};
use super::error::{SceneError, SceneResult};
use super::load_options::Interrupt;
use super::spectrum::{FloatParam, Spectrum, SpectrumParam};
use super::texture::{Color, RenderTexture, Scalar};
use crate::geometry::{Shape, Transform};
use crate::image::Image;
use crate::input::excerpt;

/// Where an element was written: file and line (for messages about it after loading).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Origin {
    pub file: PathBuf,
    pub line: usize,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file.display(), self.line)
    }
}

/// Where an element is: file, line, and the element as written (`<bsdf type="foo">`).
#[derive(Clone, Debug)]
pub struct Loc {
    pub file: Rc<PathBuf>,
    pub line: usize,
    pub element: String,
}

impl Loc {
    pub fn origin(&self) -> Origin {
        Origin { file: (*self.file).clone(), line: self.line }
    }
    pub fn err(&self, msg: impl Into<String>) -> SceneError {
        SceneError::new(msg).in_file(&*self.file).at_line(self.line).at_element(self.element.clone())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tag {
    Scene,
    Shape,
    Bsdf,
    Texture,
    /// `<spectrum type="…">`: a spectrum plugin (in Mitsuba, a texture).
    Spectrum,
    Emitter,
    Sensor,
    Film,
    RFilter,
    Sampler,
    Integrator,
    Medium,
    Phase,
    Volume,
}

impl Tag {
    pub fn from_name(s: &str) -> Option<Tag> {
        Some(match s {
            "scene" => Tag::Scene,
            "shape" => Tag::Shape,
            "bsdf" => Tag::Bsdf,
            "texture" => Tag::Texture,
            "emitter" => Tag::Emitter,
            "sensor" => Tag::Sensor,
            "film" => Tag::Film,
            "rfilter" => Tag::RFilter,
            "sampler" => Tag::Sampler,
            "integrator" => Tag::Integrator,
            "medium" => Tag::Medium,
            "phase" => Tag::Phase,
            "volume" => Tag::Volume,
            _ => return None,
        })
    }
    pub fn name(&self) -> &'static str {
        match self {
            Tag::Scene => "scene",
            Tag::Shape => "shape",
            Tag::Bsdf => "bsdf",
            Tag::Texture => "texture",
            Tag::Spectrum => "spectrum",
            Tag::Emitter => "emitter",
            Tag::Sensor => "sensor",
            Tag::Film => "film",
            Tag::RFilter => "rfilter",
            Tag::Sampler => "sampler",
            Tag::Integrator => "integrator",
            Tag::Medium => "medium",
            Tag::Phase => "phase",
            Tag::Volume => "volume",
        }
    }
}

#[derive(Clone, Debug)]
pub enum Value {
    Float(f64),
    Integer(i64),
    Bool(bool),
    Str(String),
    Vector(Vec3),
    Rgb([f32; 3]),
    Spectrum(Spectrum),
    Transform(Transform),
    /// A nested object (node index).
    Object(usize),
    /// `<ref id>`, resolved in pass 2.
    Ref(String),
}

impl Value {
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Float(_) => "a float",
            Value::Integer(_) => "an integer",
            Value::Bool(_) => "a boolean",
            Value::Str(_) => "a string",
            Value::Vector(_) => "a point/vector",
            Value::Rgb(_) => "an rgb colour",
            Value::Spectrum(_) => "a spectrum",
            Value::Transform(_) => "a transform",
            Value::Object(_) => "an object",
            Value::Ref(_) => "a reference",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Prop {
    pub name: String,
    pub value: Value,
    pub loc: Loc,
}

/// A node's properties with "was it read" marks, so unread ones can be reported.
pub struct Properties<'a> {
    /// The element kind and plugin name (`<bsdf type="roughconductor">`: Bsdf, "roughconductor").
    pub tag: Tag,
    pub plugin: &'a str,
    /// Where the element was written.
    pub loc: &'a Loc,
    /// The file says Mitsuba 0.x syntax (version < 2.0), upgraded by the reader.
    pub legacy: bool,
    /// Folders searched for files named here (`filename`), nearest first.
    pub search: &'a [PathBuf],
    props: &'a [Prop],
    used: Vec<Cell<bool>>,
}

impl<'a> Properties<'a> {
    pub fn new(tag: Tag, plugin: &'a str, loc: &'a Loc, props: &'a [Prop], search: &'a [PathBuf], legacy: bool) -> Properties<'a> {
        Properties { tag, plugin, loc, legacy, search, props, used: props.iter().map(|_| Cell::new(false)).collect() }
    }
    /// Every property as written, read or not.
    pub fn all(&self) -> &'a [Prop] {
        self.props
    }
    pub fn err(&self, msg: impl Into<String>) -> SceneError {
        self.loc.err(msg)
    }
    pub fn has(&self, name: &str) -> bool {
        self.props.iter().any(|p| p.name == name)
    }
    pub fn get(&self, name: &str) -> Option<&'a Prop> {
        let i = self.props.iter().position(|p| p.name == name)?;
        self.used[i].set(true);
        Some(&self.props[i])
    }
    pub fn type_err(&self, p: &Prop, want: &str) -> SceneError {
        p.loc.err(format!("{} of <{} type={}> must be {want}, not {}", excerpt(&p.name), self.tag.name(), excerpt(self.plugin), p.value.type_name()))
    }
    pub fn opt_float(&self, name: &str) -> SceneResult<Option<f32>> {
        match self.get(name) {
            None => Ok(None),
            Some(Prop { value: Value::Float(v), .. }) => Ok(Some(*v as f32)),
            Some(Prop { value: Value::Integer(v), .. }) => Ok(Some(*v as f32)),
            Some(p) => Err(self.type_err(p, "a <float>")),
        }
    }
    pub fn float(&self, name: &str, default: f32) -> SceneResult<f32> {
        Ok(self.opt_float(name)?.unwrap_or(default))
    }
    pub fn opt_int(&self, name: &str) -> SceneResult<Option<i64>> {
        match self.get(name) {
            None => Ok(None),
            Some(Prop { value: Value::Integer(v), .. }) => Ok(Some(*v)),
            Some(p) => Err(self.type_err(p, "an <integer>")),
        }
    }
    pub fn int(&self, name: &str, default: i64) -> SceneResult<i64> {
        Ok(self.opt_int(name)?.unwrap_or(default))
    }
    pub fn u32(&self, name: &str, default: u32) -> SceneResult<u32> {
        let p = self.props.iter().find(|p| p.name == name);
        let v = self.int(name, default as i64)?;
        u32::try_from(v).map_err(|_| match p {
            Some(p) => p.loc.err(format!("\"{name}\" must be a non-negative integer below 2³², got {v}")),
            None => self.err(format!("\"{name}\" out of range")),
        })
    }
    pub fn bool(&self, name: &str, default: bool) -> SceneResult<bool> {
        match self.get(name) {
            None => Ok(default),
            Some(Prop { value: Value::Bool(v), .. }) => Ok(*v),
            Some(p) => Err(self.type_err(p, "a <boolean>")),
        }
    }
    pub fn opt_string(&self, name: &str) -> SceneResult<Option<(String, &'a Loc)>> {
        match self.get(name) {
            None => Ok(None),
            Some(Prop { value: Value::Str(v), loc, .. }) => Ok(Some((v.clone(), loc))),
            Some(p) => Err(self.type_err(p, "a <string>")),
        }
    }
    pub fn opt_vector(&self, name: &str) -> SceneResult<Option<Vec3>> {
        match self.get(name) {
            None => Ok(None),
            Some(Prop { value: Value::Vector(v), .. }) => Ok(Some(*v)),
            Some(p) => Err(self.type_err(p, "a <point> or <vector>")),
        }
    }
    pub fn transform(&self, name: &str) -> SceneResult<Option<Transform>> {
        match self.get(name) {
            None => Ok(None),
            Some(Prop { value: Value::Transform(t), .. }) => Ok(Some(*t)),
            Some(p) => Err(self.type_err(p, "a <transform>")),
        }
    }
    /// Object-valued properties (nested or referenced) not yet read, in order.
    pub fn objects(&self) -> Vec<&'a Prop> {
        self.props
            .iter()
            .enumerate()
            .filter(|(i, p)| !self.used[*i].get() && matches!(p.value, Value::Object(_) | Value::Ref(_)))
            .map(|(i, p)| {
                self.used[i].set(true);
                p
            })
            .collect()
    }
    /// Every property must have been read: Mitsuba's "unreferenced property" is an error.
    pub fn finish(&self) -> SceneResult<()> {
        for (i, p) in self.props.iter().enumerate() {
            if !self.used[i].get() {
                let what = if p.name.starts_with("_arg_") { "unexpected nested object".to_string() } else { format!("unknown parameter {}", excerpt(&p.name)) };
                return Err(p.loc.err(format!("{what} for <{} type={}> (unreferenced property)", self.tag.name(), excerpt(self.plugin))));
            }
        }
        Ok(())
    }
}

/// What an object-valued property designates, once built.
#[derive(Clone, Debug)]
pub enum Object {
    /// A constant spectrum (a `<spectrum type=…>` plugin).
    Spectrum(Spectrum),
    /// Index into the scene's textures.
    Texture(usize),
    /// Index into the scene's BSDFs.
    Bsdf(usize),
}

/// Why the renderer cannot evaluate a plugin it loaded (a "not supported yet", reported when
/// a shape uses it, never skipped).
#[derive(Clone, Debug, PartialEq)]
pub struct Unevaluable {
    pub what: String,
    /// Where the plugin at fault was written, when the message should name its user (the
    /// shape) and this place: "… (used by shape "x"; defined at file:line)".
    pub at: Option<Origin>,
    /// Whether the message names the user.
    pub names_user: bool,
}

impl Unevaluable {
    /// A message that stands alone ("diffuse reflectance: a mesh_attribute texture here").
    pub fn new(what: impl Into<String>) -> Self {
        Unevaluable { what: what.into(), at: None, names_user: false }
    }
    /// A message completed by the shape using the plugin and where the plugin was written.
    pub fn of_plugin(what: impl Into<String>) -> Self {
        Unevaluable { what: what.into(), at: None, names_user: true }
    }
    /// The message, "(used by {user}; defined at {file:line})" added where it names its user.
    pub fn message(&self, user: &str) -> String {
        match (&self.at, self.names_user) {
            (_, false) => self.what.clone(),
            (Some(o), true) => format!("{} (used by {user}; defined at {o})", self.what),
            (None, true) => format!("{} (used by {user})", self.what),
        }
    }
}

/// A plugin as the renderer evaluates it, or why it cannot.
pub type Built<T> = Result<T, Unevaluable>;

/// What building a plugin may ask of the scene being built (implemented by the reader).
pub trait BuildContext {
    /// The kind, plugin name and element (`<texture type="bitmap">`) of the object an
    /// object-valued property designates, without building it.
    fn describe(&self, via: &Prop) -> SceneResult<(Tag, String, String)>;
    /// Build (or find, if built before) the texture, spectrum or BSDF `via` designates.
    fn build(&mut self, via: &Prop) -> SceneResult<Object>;
    /// Texture `i` as the renderer evaluates it; None: a kind it cannot evaluate.
    fn texture(&self, i: usize) -> Option<&RenderTexture>;
    /// Every texture so far, a zero constant standing in for those it cannot evaluate (for
    /// constructors that look at texture means).
    fn textures(&self) -> &[RenderTexture];
    /// The shape a sensor is attached to (`<shape><sensor …/></shape>`): its index, the
    /// shape, and whether its normals are flipped; None for anything else.
    fn attached_shape(&self) -> Option<(usize, &Shape, bool)>;
    /// The load's interrupt check (for long reads: meshes).
    fn interrupt(&self) -> Interrupt<'_>;
    /// The file named by the string property `name`, found in the search folders: (path,
    /// the name as written).
    fn resolve_file(&self, props: &Properties, name: &str) -> SceneResult<(PathBuf, String)>;
    /// The image named by `filename` (loaded once per file; `raw`: values as stored).
    fn load_image(&mut self, props: &Properties, raw: bool) -> SceneResult<(PathBuf, Arc<Image>)>;
    /// The sensors nested in the sensor being built (`batch`'s sub-sensors), in order; each
    /// call takes them.
    fn take_nested_sensors(&mut self) -> Vec<super::sensor::Sensor> {
        Vec::new()
    }
}

impl<'a> Properties<'a> {
    /// A spectrum or a texture (`<rgb>`, `<spectrum>`, `<float>`, a nested or referenced
    /// `<texture>`/`<spectrum type=…>`), `default` when absent.
    pub fn spectrum(&self, cx: &mut dyn BuildContext, name: &str, default: SpectrumParam) -> SceneResult<SpectrumParam> {
        let Some(p) = self.get(name) else { return Ok(default) };
        Ok(match &p.value {
            Value::Float(v) => SpectrumParam::uniform(*v as f32),
            Value::Integer(v) => SpectrumParam::uniform(*v as f32),
            Value::Rgb(c) => SpectrumParam::rgb(*c),
            Value::Spectrum(s) => SpectrumParam::Value(s.clone()),
            Value::Object(_) | Value::Ref(_) => {
                let (tag, _, element) = cx.describe(p)?;
                match tag {
                    Tag::Texture | Tag::Spectrum => match cx.build(p)? {
                        Object::Spectrum(s) => SpectrumParam::Value(s),
                        Object::Texture(t) => SpectrumParam::Texture(t),
                        Object::Bsdf(_) => return Err(p.loc.err(format!("\"{name}\" must be a spectrum or a texture, not {element}"))),
                    },
                    _ => return Err(p.loc.err(format!("\"{name}\" must be a spectrum or a texture, not {element}"))),
                }
            }
            _ => return Err(self.type_err(p, "a spectrum (<rgb>, <spectrum>, <float> or a <texture>)")),
        })
    }

    /// An emitter's radiance, intensity or irradiance. Mitsuba's RGB variants take a plain
    /// number there — `<float>`, `<integer>`, `<spectrum type="uniform">`, or the default — as
    /// the grey (v, v, v), but a `<spectrum value="v"/>` as a flat spectrum, v·xyz_to_srgb(1, 1, 1)
    /// (see `scene::color`). The former are stored as `Spectrum::Rgb([v; 3])`, so that an
    /// emitter's `Spectrum::Uniform` always means the latter.
    pub fn emission(&self, cx: &mut dyn BuildContext, name: &str, default: f32) -> SceneResult<SpectrumParam> {
        let grey = |v: f32| SpectrumParam::rgb([v; 3]);
        let uniform_plugin = match self.get(name) {
            None => return Ok(grey(default)),
            Some(Prop { value: Value::Float(v), .. }) => return Ok(grey(*v as f32)),
            Some(Prop { value: Value::Integer(v), .. }) => return Ok(grey(*v as f32)),
            Some(p @ Prop { value: Value::Object(_) | Value::Ref(_), .. }) => {
                let (tag, plugin, _) = cx.describe(p)?;
                tag == Tag::Spectrum && plugin == "uniform"
            }
            Some(_) => false,
        };
        Ok(match self.spectrum(cx, name, grey(default))? {
            SpectrumParam::Value(Spectrum::Uniform(v)) if uniform_plugin => grey(v),
            other => other,
        })
    }

    /// A scalar or a texture read as one value; `default` None: required.
    pub fn float_param(&self, cx: &mut dyn BuildContext, name: &str, default: Option<f32>) -> SceneResult<FloatParam> {
        let Some(p) = self.get(name) else {
            return default.map(FloatParam::Value).ok_or_else(|| self.err(format!("missing required parameter \"{name}\"")));
        };
        Ok(match &p.value {
            Value::Float(v) => FloatParam::Value(*v as f32),
            Value::Integer(v) => FloatParam::Value(*v as f32),
            Value::Spectrum(Spectrum::Uniform(v)) => FloatParam::Value(*v),
            Value::Rgb(c) if c[0] == c[1] && c[1] == c[2] => FloatParam::Value(c[0]),
            Value::Object(_) | Value::Ref(_) => {
                let (tag, _, element) = cx.describe(p)?;
                match tag {
                    Tag::Texture | Tag::Spectrum => match cx.build(p)? {
                        Object::Spectrum(Spectrum::Uniform(v)) => FloatParam::Value(v),
                        Object::Spectrum(_) => return Err(p.loc.err(format!("\"{name}\" must be a scalar, not a coloured spectrum"))),
                        Object::Texture(t) => FloatParam::Texture(t),
                        Object::Bsdf(_) => return Err(p.loc.err(format!("\"{name}\" must be a float or a texture, not {element}"))),
                    },
                    _ => return Err(p.loc.err(format!("\"{name}\" must be a float or a texture, not {element}"))),
                }
            }
            _ => return Err(self.type_err(p, "a <float> or a <texture>")),
        })
    }

    /// The texture an object-valued property designates (a constant spectrum is refused).
    pub fn texture_of(&self, cx: &mut dyn BuildContext, p: &Prop) -> SceneResult<usize> {
        let (tag, _, element) = cx.describe(p)?;
        match tag {
            Tag::Texture | Tag::Spectrum => match cx.build(p)? {
                Object::Texture(t) => Ok(t),
                _ => Err(p.loc.err("expected a texture, got a constant spectrum")),
            },
            _ => Err(p.loc.err(format!("\"{}\" must be a texture, not {element}", p.name))),
        }
    }
}

/// Whether texture `i` may be used where `what` is read: mesh attributes everywhere except
/// where a texture's mean is needed (the plastics' sampling weight) or a map is read by uv.
pub fn usable(cx: &dyn BuildContext, i: usize, attributes: bool, what: &str) -> Built<()> {
    match cx.texture(i) {
        Some(t) if t.needs_mesh() && !attributes => Err(Unevaluable::new(format!("{what}: a mesh_attribute texture here"))),
        Some(_) => Ok(()),
        None => Err(Unevaluable::new(format!("{what}: this texture kind"))),
    }
}

/// A spectral parameter as the renderer's colour (linear sRGB, converted as Mitsuba 3's RGB
/// variants do), or a texture; `attributes`: mesh-attribute textures allowed.
pub fn color(cx: &dyn BuildContext, s: &SpectrumParam, role: SpectrumRole, what: &str, attributes: bool) -> Built<Color> {
    match s {
        SpectrumParam::Value(v) => {
            spectrum_to_rgb(v, role).map(|c| Color::Constant(Vec3::from(c))).map_err(|e| Unevaluable::new(format!("{what}: {e}; this spectrum")))
        }
        SpectrumParam::Texture(i) => usable(cx, *i, attributes, what).map(|_| Color::Texture(*i as u32)),
    }
}

/// A spectral parameter that must be one colour (no texture), as the renderer's linear sRGB.
pub fn constant_color(s: &SpectrumParam, role: SpectrumRole, what: &str) -> Built<Vec3> {
    match s {
        SpectrumParam::Value(v) => spectrum_to_rgb(v, role).map(Vec3::from).map_err(|e| Unevaluable::new(format!("{what}: {e}; this spectrum"))),
        SpectrumParam::Texture(_) => Err(Unevaluable::new(format!("{what}: a textured value"))),
    }
}

/// A scalar parameter as the renderer reads it; `attributes`: mesh-attribute textures allowed.
pub fn scalar(cx: &dyn BuildContext, f: &FloatParam, what: &str, attributes: bool) -> Built<Scalar> {
    match f {
        FloatParam::Value(v) => Ok(Scalar::Constant(*v)),
        FloatParam::Texture(i) => usable(cx, *i, attributes, what).map(|_| Scalar::Texture(*i as u32)),
    }
}

/// The numbers of a list separated by commas or white space.
pub fn tokens(s: &str) -> impl Iterator<Item = &str> {
    s.split(|c: char| c == ',' || c.is_whitespace()).filter(|t| !t.is_empty())
}

/// A finite number.
pub fn parse_f64(s: &str) -> Result<f64, String> {
    let t = s.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("{} is not a finite number", excerpt(s))),
        Err(_) => Err(format!("could not parse floating point value {}", excerpt(s))),
    }
}

/// A list of finite numbers (`"0.1, 0.2 0.3"`).
pub fn parse_floats(s: &str) -> Result<Vec<f64>, String> {
    tokens(s).map(parse_f64).collect()
}
