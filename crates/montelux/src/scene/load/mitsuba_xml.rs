//! Mitsuba 3 XML scene files (`version="3.x"`, and the 0.x–2.x versions Mitsuba 3 reads).
//!
//! Loading runs in two passes, as Mitsuba's own parser does:
//!
//! 1. **parse**: the XML (and every `<include>`) becomes a flat list of object nodes with
//!    typed properties; `$name` parameters are substituted in every attribute (`<default>`s
//!    fill in what the caller did not pass; the first definition wins), ids are registered,
//!    `<path>` adds search folders, transforms are composed (each operation applies after the
//!    ones before it: T ← op · T), and files older than 2.0 get Mitsuba's upgrade
//!    (camelCase names → snake_case; `diffuse_reflectance` of `diffuse` → `reflectance`;
//!    `uoffset`/`voffset`/`uscale`/`vscale` → `to_uv`).
//! 2. **build**: each node becomes a typed object of the [`Scene`]: the plugin that
//!    `scene/registry.rs` names for it reads its own parameters from the node's
//!    [`Properties`] (`scene/properties.rs`; this reader knows no plugin's parameters, only
//!    the elements' structure); references are resolved (forward references work; reference
//!    cycles are errors), every property must be one the plugin reads (Mitsuba's
//!    "unreferenced property" is an error here), and missing required parameters, missing
//!    files and wrong value types are errors.
//!
//! Every error names the file, the line and the element (`<bsdf type="foo">`), quoting the
//! document's own text only as a short escaped excerpt (`input::excerpt`).
//!
//! Time is linear in the size of the document: line numbers come from a table of line
//! starts (binary search on a node's byte offset), duplicate properties from a hash set, and
//! `$name` substitution looks names up by the lengths defined. The interrupt of
//! [`LoadOptions`] is polled every few thousand elements and built objects.
//! Relative filenames are searched in: the folders of `<path>` elements (latest first), the
//! folder of the file that holds the element and of the files including it, and the scene's
//! folder (`base_dir` for [`load_string`]).
//!
//! | element / plugin | supported | notes |
//! |---|---|---|
//! | `<scene version>` | yes | any x.y.z; < 2.0 upgraded as Mitsuba 3 does |
//! | `<default>`, `$name` | yes | caller's params override defaults; unknown `$name` is an error; a caller's param neither declared nor used is an error (Mitsuba's "unused parameters"); `\$` escapes |
//! | `<include filename [name]>` | yes | relative to the including file; cycles detected; at most 10 000 documents and 512 MiB read in all; a `<scene>` root is merged |
//! | `<path value>` | yes | child of the root only; folder must exist |
//! | `id`, `<ref id [name]>`, `<alias id as>` | yes | refs to bsdfs, textures, spectra, emitters, shapegroups |
//! | `<float> <integer> <boolean> <string> <rgb> <spectrum> <point> <vector>` | yes | `<spectrum value="0.5">`, `"400:0.1, 500:0.2"`, `filename` (two columns λ value) |
//! | `<spectrum type>` | `uniform`, `srgb`, `regular`, `irregular`, `blackbody` | others: error |
//! | `<transform>` | `translate rotate scale matrix lookat` | matrix row-major, 16 or 9 values |
//! | shapes | `obj ply serialized rectangle cube sphere disk cylinder sdfgrid ellipsoids ellipsoidsmesh linearcurve bsplinecurve shapegroup instance` | meshes transformed to world at load; instances by reference (see below); no area emitter on `sdfgrid`, `ellipsoids`, `ellipsoidsmesh`, `linearcurve`, `bsplinecurve` |
//! | shapes | not: `heightfield`, `merge` | error naming the plugin |
//! | bsdfs | `diffuse twosided conductor roughconductor dielectric thindielectric roughdielectric plastic roughplastic mask bumpmap normalmap blendbsdf null principled principledthin pplastic measured hair` | built by their plugins (scene/bsdf/); Mitsuba's defaults |
//! | bsdfs | not: `polarizer`, `retarder`, `circular`, `null`, … | error |
//! | textures | `bitmap` (PNG/JPEG/BMP/EXR/HDR/PFM via `image::read_texture`), `checkerboard`, `mesh_attribute`, `rawconstant` | `volume`: error |
//! | emitters | `area` (on a shape), `point`, `spot`, `projector`, `constant`, `envmap`, `directional`, `sunsky` (RGB) | `directionalarea`: error |
//! | sensors | `perspective`, `thinlens`, `orthographic`, `batch` (of perspective and orthographic sensors), `radiancemeter`, `irradiancemeter` (nested in its `<shape>`) | `distant`: error; one sensor per scene |
//! | film | `hdrfilm` (crop window: `crop_offset_x/y`, `crop_width/height`) | `specfilm`: error |
//! | rfilter | `box`, `gaussian`, `tent` | `mitchell`, `catmullrom`, `lanczos`: error |
//! | sampler | `independent stratified multijitter ldsampler orthogonal` | mapped to our point sets (see `settings`) |
//! | integrator | `path direct depth aov moment volpath volpathmis ptracer`; read, refused at render time: `stokes prb …` | built by their plugins (scene/integrators/) |
//! | `<medium>` | `homogeneous`, `heterogeneous` (scene/media/) | a shape's `interior` / `exterior`, the sensor's (any name), an emitter's (read, not needed) |
//! | `<phase>` | `isotropic`, `hg`, `rayleigh`, `blendphase`, `tabphase` (scene/phase/) | `sggx` (microflakes): error |
//! | `<volume>` | `constvolume`, `gridvolume` (scene/volumes/) | refs to media, phases and volumes by id as to other objects |
//!
//! Instancing: `<shape type="shapegroup" id>` holds shapes (any shape plugin, in the
//! group's object space) but renders nothing itself; each `<shape type="instance">` records
//! (group, `to_world`) and the renderer builds the group's acceleration structure once and
//! instances it (`geometry/instance.rs`): no copies. As in Mitsuba, shapes in groups may
//! not carry area emitters (or sensors), and groups hold no instances or groups. At most
//! `MAX_INSTANCED_SHAPES` shapes in all (the scene's and every instance's group shapes).

use std::cell::Cell;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};

use crate::geometry::{Shape, Transform};
use crate::image::Image;
use crate::input::bounded::{MAX_SPECTRUM_BYTES, MAX_XML_BYTES};
use crate::input::{excerpt, read_text_bounded};
use crate::scene::bsdf::nested::BsdfContext;
use crate::scene::description::{Scene, SceneBsdf, SceneEmitter, SceneGroup, SceneInstance, SceneMedium, SceneShape, SceneTexture};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::integrators::{Integrator, IntegratorContext};
use crate::scene::phase::{Phase, PhaseContext};
use crate::scene::properties::{parse_f64, parse_floats, tokens, BuildContext, Loc, Object, Prop, Properties, Tag, Unevaluable, Value};
use crate::scene::registry::{self, Material};
use crate::scene::sensor::{Film, RFilter, Sensor};
use crate::scene::sensors::perspective;
use crate::scene::settings::Sampler;
use crate::scene::spectrum::Spectrum;
use crate::scene::texture::{ConstantTexture, RenderTexture};
use crate::scene::textures::TexturePlugin;
use crate::scene::volumes::{Volume, VolumeContext};

use crate::scene::load_options::{Interrupt, LoadOptions};

/// Load a scene file; `params` override its `<default>`s (like `mitsuba -D name=value`).
pub fn load_file(path: &Path, params: &[(String, String)]) -> SceneResult<Scene> {
    load_file_with(path, &LoadOptions::new(params))
}

/// [`load_file`] with an interrupt check (`options.rs`).
pub fn load_file_with(path: &Path, options: &LoadOptions) -> SceneResult<Scene> {
    let text = read_text_bounded(path, MAX_XML_BYTES).map_err(|e| SceneError::io(path, e))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let mut scene = load(&text, path, &dir, options)?;
    scene.source = Some(path.to_path_buf());
    scene.files.insert(0, path.to_path_buf());
    Ok(scene)
}

/// Load a scene from XML text; relative filenames are resolved against `base_dir`.
/// Errors name the file as `<string>`.
pub fn load_string(xml: &str, base_dir: &Path, params: &[(String, String)]) -> SceneResult<Scene> {
    load_string_with(xml, base_dir, &LoadOptions::new(params))
}

/// [`load_string`] with an interrupt check (`options.rs`).
pub fn load_string_with(xml: &str, base_dir: &Path, options: &LoadOptions) -> SceneResult<Scene> {
    load(xml, Path::new("<string>"), base_dir, options)
}

fn load(text: &str, file: &Path, dir: &Path, options: &LoadOptions) -> SceneResult<Scene> {
    if let Some((_, v)) = options.params.iter().find(|(k, _)| k.is_empty()) {
        return Err(SceneError::new(format!("a parameter with an empty name (value {})", excerpt(v))).in_file(file));
    }
    let mut parser = Parser::new(options.params, options.interrupt);
    let mut search = vec![dir.to_path_buf()];
    let canonical = std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf());
    parser.include_stack.push(canonical);
    parser.expanded_bytes = text.len();
    parser.parse_text(text, Rc::new(file.to_path_buf()), dir, None, None, &mut search, &mut 0)?;
    parser.check_params_used().map_err(|e| e.in_file(file))?;
    parser.final_search = search;
    parser.prop_names = HashSet::new();
    let mut scene = Builder::new(&parser).build_scene()?;
    scene.origin = crate::scene::fingerprint::of_text(text, options.params);
    Ok(scene)
}

// ============================================================================================
//   Pass 1: XML → nodes
// ============================================================================================

#[derive(Clone, Debug)]
struct Node {
    tag: Tag,
    plugin: String,
    id: Option<String>,
    loc: Loc,
    props: Vec<Prop>,
    /// Search folders in force where the node was written.
    search: Vec<PathBuf>,
    /// The node's file has version < 2.0 (Mitsuba 0.x syntax, upgraded).
    legacy: bool,
}

struct Parser<'a> {
    nodes: Vec<Node>,
    ids: HashMap<String, usize>,
    /// The `$name` parameters in force.
    params: Params,
    /// (node, property name) of every property so far: duplicates are errors.
    prop_names: HashSet<(usize, String)>,
    include_stack: Vec<PathBuf>,
    final_search: Vec<PathBuf>,
    /// Bytes produced by `$name` substitution so far (bounded by [`MAX_SUBSTITUTED_BYTES`]).
    substituted: Cell<usize>,
    /// Object elements open around the one being parsed (bounded by [`MAX_NESTING`]).
    depth: usize,
    /// Documents read so far, the main one included (bounded by [`MAX_DOCUMENTS`]), and
    /// their bytes (bounded by [`MAX_EXPANDED_BYTES`]).
    documents: usize,
    expanded_bytes: usize,
    /// Elements parsed so far (the interrupt is polled every `POLL_EVERY`).
    elements: usize,
    interrupt: Interrupt<'a>,
    /// Every file read besides the main one (includes, spectra), in the order read.
    files: Vec<PathBuf>,
}

/// The `$name` parameters: the caller's, then each `<default>` the caller did not give (the
/// first definition wins). At a `$` the longest defined name that follows is substituted.
struct Params {
    entries: Vec<Param>,
    /// name (without `$`) → index in `entries`
    index: HashMap<String, usize>,
    /// The distinct lengths of the names, longest first.
    lengths: Vec<usize>,
    /// The names of the `<default>`s, in the order they were read (repeats skipped).
    declared: Vec<String>,
}

struct Param {
    name: String,
    value: String,
    /// Given by the caller (not by a `<default>`).
    from_caller: bool,
    /// Substituted somewhere, or named by a `<default>`.
    used: Cell<bool>,
}

impl Params {
    fn new(given: &[(String, String)]) -> Params {
        let mut p = Params { entries: Vec::new(), index: HashMap::new(), lengths: Vec::new(), declared: Vec::new() };
        for (k, v) in given {
            p.add(k, v, true);
        }
        p
    }
    /// Add `name` unless it is defined already (the first definition wins).
    fn add(&mut self, name: &str, value: &str, from_caller: bool) {
        if self.index.contains_key(name) {
            return;
        }
        self.index.insert(name.to_string(), self.entries.len());
        self.entries.push(Param { name: name.to_string(), value: value.to_string(), from_caller, used: Cell::new(false) });
        if let Err(at) = self.lengths.binary_search_by(|l| name.len().cmp(l)) {
            self.lengths.insert(at, name.len());
        }
    }
    /// The longest defined name that `text` starts with.
    fn longest_prefix(&self, text: &str) -> Option<&Param> {
        self.lengths.iter().find_map(|&l| text.get(..l).and_then(|name| self.index.get(name)).map(|&i| &self.entries[i]))
    }
}

/// Per-file state while parsing one document.
struct FileCtx {
    file: Rc<PathBuf>,
    dir: PathBuf,
    legacy: bool,
    /// Byte offset of the start of each line (the first is 0): a node's line is found by
    /// binary search, not by rescanning the text before it.
    line_starts: Vec<usize>,
}

impl FileCtx {
    fn line(&self, n: roxmltree::Node) -> usize {
        line_of(&self.line_starts, n.range().start)
    }
}

/// Offsets where the lines of `text` start.
fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0).chain(text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i + 1)).collect()
}

/// The 1-based line holding byte `pos` (as roxmltree's `text_pos_at` counts: 1 + the
/// newlines before it).
fn line_of(starts: &[usize], pos: usize) -> usize {
    starts.partition_point(|&s| s <= pos)
}

const MAX_INCLUDE_DEPTH: usize = 32;
/// Most documents one load reads, the main file and every `<include>` (each include reads
/// its file again: a "diamond" of files including the next one twice doubles at each
/// level).
const MAX_DOCUMENTS: usize = 10_000;
/// Most XML bytes one load reads, all documents together.
const MAX_EXPANDED_BYTES: usize = 512 << 20;
/// Deepest nesting of objects in the XML, and longest chain of objects built through one
/// another (refs included): both recurse, so unbounded depth would overflow the stack.
const MAX_NESTING: usize = 100;
/// Most text `$name` substitution may produce, all attributes together: `<default>`s built
/// from other `<default>`s grow exponentially ("billion laughs").
const MAX_SUBSTITUTED_BYTES: usize = 16 << 20;

fn describe(tag: &str, attrs: &[(String, String)]) -> String {
    let mut s = format!("<{}", short(tag));
    for key in ["type", "name", "id", "filename", "value"] {
        if let Some((_, v)) = attrs.iter().find(|(k, _)| k == key) {
            s.push_str(&format!(" {key}={}", excerpt(v)));
            if key == "type" || key == "name" {
                break;
            }
        }
    }
    s.push('>');
    s
}

/// `s` escaped and cut as [`excerpt`] does, without the quotes (for tag names).
fn short(s: &str) -> String {
    let e = excerpt(s);
    e[1..e.len() - 1].to_string()
}

impl<'a> Parser<'a> {
    fn new(params: &[(String, String)], interrupt: Interrupt<'a>) -> Parser<'a> {
        Parser {
            nodes: Vec::new(),
            ids: HashMap::new(),
            params: Params::new(params),
            prop_names: HashSet::new(),
            include_stack: Vec::new(),
            final_search: Vec::new(),
            substituted: Cell::new(0),
            depth: 0,
            documents: 1,
            expanded_bytes: 0,
            elements: 0,
            interrupt,
            files: Vec::new(),
        }
    }

    /// Replace each `$name` by its value — at each `$`, the longest defined name that
    /// follows; values are inserted as they are, not searched again — and `\$` by a literal
    /// `$`. A `$` followed by no defined name is an error.
    fn substitute(&self, value: &str, loc: &Loc) -> SceneResult<String> {
        if !value.contains('$') {
            return Ok(value.to_string());
        }
        let mut out = String::with_capacity(value.len());
        let (mut copied, mut from) = (0, 0);
        while let Some(off) = value[from..].find('$') {
            let at = from + off;
            if at > 0 && value.as_bytes()[at - 1] == b'\\' {
                out.push_str(&value[copied..at - 1]);
                out.push('$');
                (copied, from) = (at + 1, at + 1);
                continue;
            }
            let Some(param) = self.params.longest_prefix(&value[at + 1..]) else {
                let name: String = value[at + 1..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                let name = short(&name);
                return Err(loc.err(format!("undefined parameter ${name} (define it with <default name=\"{name}\" value=\"…\"/> or pass it as a parameter)")));
            };
            param.used.set(true);
            out.push_str(&value[copied..at]);
            if self.substituted.get() + out.len() + param.value.len() > MAX_SUBSTITUTED_BYTES {
                return Err(loc.err(format!(
                    "$name substitution produces more than {} MiB of attribute text (<default>s defined from one another?)",
                    MAX_SUBSTITUTED_BYTES >> 20
                )));
            }
            out.push_str(&param.value);
            copied = at + 1 + param.name.len();
            from = copied;
        }
        out.push_str(&value[copied..]);
        self.substituted.set(self.substituted.get() + out.len());
        Ok(out)
    }

    /// Every parameter the caller gave must have been used: substituted as `$name`, or
    /// named by a `<default>` (as in Mitsuba 3, a mistyped `-D resx=96` is an error, not a
    /// render at the scene's own size).
    fn check_params_used(&self) -> SceneResult<()> {
        let unused: Vec<String> =
            self.params.entries.iter().filter(|p| p.from_caller && !p.used.get()).map(|p| format!("${}={}", short(&p.name), excerpt(&p.value))).collect();
        if unused.is_empty() {
            return Ok(());
        }
        let declared = if self.params.declared.is_empty() {
            "the scene declares no parameters (it has no <default>)".to_string()
        } else {
            let names: Vec<String> = self.params.declared.iter().map(|n| short(n)).collect();
            format!("the scene's parameters: {}", names.join(", "))
        };
        let (s, them) = if unused.len() == 1 { ("", "it") } else { ("s", "them") };
        Err(SceneError::new(format!(
            "unused parameter{s} {} (the scene neither declares {them} with a <default> nor uses {them} as $name); {declared}",
            unused.join(", ")
        )))
    }

    /// Parse one document. `parent`: the node its content joins (None for the main file);
    /// `include_name`: the `name` of the `<include>` for a non-scene root.
    #[allow(clippy::too_many_arguments)]
    fn parse_text(
        &mut self,
        text: &str,
        file: Rc<PathBuf>,
        dir: &Path,
        parent: Option<usize>,
        include_name: Option<String>,
        search: &mut Vec<PathBuf>,
        args: &mut usize,
    ) -> SceneResult<()> {
        let doc = roxmltree::Document::parse(text).map_err(|e| SceneError::new(format!("malformed XML: {e}")).in_file(&*file).at_line(e.pos().row as usize))?;
        let line_starts = line_starts(text);
        let root = doc.root_element();
        let line = line_of(&line_starts, root.range().start);
        let root_loc = Loc { file: file.clone(), line, element: format!("<{}>", short(root.tag_name().name())) };
        let version = match root.attribute("version") {
            Some(v) => self.substitute(v, &root_loc)?,
            None => return Err(root_loc.err("the root element needs a version attribute (e.g. version=\"3.0.0\")")),
        };
        let ver = parse_version(&version).ok_or_else(|| root_loc.err(format!("invalid version number {}", excerpt(&version))))?;
        let ctx = FileCtx { file, dir: dir.to_path_buf(), legacy: ver < (2, 0, 0), line_starts };
        let is_scene = root.tag_name().name() == "scene";
        match (parent, is_scene) {
            (None, true) => {
                let attrs = self.attributes(root, &ctx, &["version"], &["version"], &root_loc)?;
                let loc = Loc { element: describe("scene", &attrs), ..root_loc };
                self.nodes.push(Node { tag: Tag::Scene, plugin: "scene".into(), id: None, loc, props: vec![], search: search.clone(), legacy: ctx.legacy });
                let mut args = 0;
                for child in root.children().filter(|c| c.is_element()) {
                    self.parse_element(child, 0, true, &ctx, search, &mut args)?;
                }
            }
            (Some(p), true) => {
                for child in root.children().filter(|c| c.is_element()) {
                    self.parse_element(child, p, true, &ctx, search, args)?;
                }
            }
            (Some(p), false) => {
                let before = self.nodes[p].props.len();
                self.parse_element(root, p, false, &ctx, search, args)?;
                if let (Some(name), Some(prop)) = (include_name, self.nodes[p].props.get_mut(before)) {
                    let old = std::mem::replace(&mut prop.name, name.clone());
                    self.prop_names.remove(&(p, old));
                    if !self.prop_names.insert((p, name.clone())) {
                        return Err(root_loc.err(format!("property {} is given more than once", excerpt(&name))));
                    }
                }
            }
            (None, false) => return Err(root_loc.err(format!("the root element must be <scene>, not <{}>", short(root.tag_name().name())))),
        }
        Ok(())
    }

    /// Substituted attributes of `el`, checked against `allowed` (and `required`).
    fn attributes(&self, el: roxmltree::Node, ctx: &FileCtx, allowed: &[&str], required: &[&str], loc: &Loc) -> SceneResult<Vec<(String, String)>> {
        let _ = ctx;
        let mut out = Vec::new();
        for a in el.attributes() {
            let v = self.substitute(a.value(), loc)?;
            out.push((a.name().to_string(), v));
        }
        let element = describe(el.tag_name().name(), &out);
        for (k, _) in &out {
            if !allowed.contains(&k.as_str()) {
                return Err(Loc { element, ..loc.clone() }.err(format!("unexpected attribute {} (allowed: {})", excerpt(k), allowed.join(", "))));
            }
        }
        for r in required {
            if !out.iter().any(|(k, _)| k == r) {
                return Err(Loc { element, ..loc.clone() }.err(format!("missing attribute \"{r}\"")));
            }
        }
        Ok(out)
    }

    fn add_prop(&mut self, parent: usize, name: String, value: Value, loc: Loc, legacy: bool) -> SceneResult<()> {
        let name = if legacy { camel_to_snake(&name) } else { name };
        if !self.prop_names.insert((parent, name.clone())) {
            return Err(loc.err(format!("property {} is given more than once", excerpt(&name))));
        }
        self.nodes[parent].props.push(Prop { name, value, loc });
        Ok(())
    }

    fn parse_element(
        &mut self,
        el: roxmltree::Node,
        parent: usize,
        parent_is_root: bool,
        ctx: &FileCtx,
        search: &mut Vec<PathBuf>,
        args: &mut usize,
    ) -> SceneResult<()> {
        let tag_name = el.tag_name().name();
        let line = ctx.line(el);
        let raw: Vec<(String, String)> = el.attributes().map(|a| (a.name().to_string(), a.value().to_string())).collect();
        let loc = Loc { file: ctx.file.clone(), line, element: describe(tag_name, &raw) };
        self.elements += 1;
        self.interrupt.every(self.elements).map_err(|e| e.in_file(&*ctx.file).at_line(line))?;
        let get = |attrs: &[(String, String)], k: &str| attrs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        let next_arg = |args: &mut usize| {
            let n = format!("_arg_{args}");
            *args += 1;
            n
        };
        let no_children = |loc: &Loc| -> SceneResult<()> {
            if let Some(c) = el.children().find(|c| c.is_element()) {
                return Err(loc.err(format!("<{}> cannot occur inside a property element", short(c.tag_name().name()))));
            }
            Ok(())
        };

        let object_tag = if tag_name == "spectrum" && el.attribute("type").is_some() { Some(Tag::Spectrum) } else { Tag::from_name(tag_name) };
        if let Some(tag) = object_tag {
            if tag == Tag::Scene {
                return Err(loc.err("<scene> can only be the root element"));
            }
            if self.depth >= MAX_NESTING {
                return Err(loc.err(format!("objects nested deeper than {MAX_NESTING}")));
            }
            // `version` appears on the root object of an included non-scene file
            let attrs = self.attributes(el, ctx, &["type", "id", "name", "version"], &["type"], &loc)?;
            let loc = Loc { element: describe(tag_name, &attrs), ..loc };
            let plugin = get(&attrs, "type").unwrap_or_default();
            let id = get(&attrs, "id");
            let idx = self.nodes.len();
            if let Some(id) = &id {
                if let Some(&prev) = self.ids.get(id) {
                    let p = &self.nodes[prev].loc;
                    return Err(loc.err(format!("duplicate id {} (first defined at {}:{})", excerpt(id), p.file.display(), p.line)));
                }
                self.ids.insert(id.clone(), idx);
            }
            self.nodes.push(Node { tag, plugin, id, loc: loc.clone(), props: vec![], search: search.clone(), legacy: ctx.legacy });
            let name = match get(&attrs, "name") {
                Some(n) => n,
                None => next_arg(args),
            };
            self.add_prop(parent, name, Value::Object(idx), loc, ctx.legacy)?;
            self.depth += 1;
            let mut child_args = 0;
            for child in el.children().filter(|c| c.is_element()) {
                self.parse_element(child, idx, false, ctx, search, &mut child_args)?;
            }
            self.depth -= 1;
            return Ok(());
        }

        match tag_name {
            "float" | "integer" | "boolean" | "string" | "rgb" => {
                let attrs = self.attributes(el, ctx, &["name", "value"], &["name", "value"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                no_children(&loc)?;
                let name = get(&attrs, "name").unwrap_or_default();
                let v = get(&attrs, "value").unwrap_or_default();
                let value = match tag_name {
                    "float" => Value::Float(parse_f64(&v).map_err(|m| loc.err(m))?),
                    "integer" => Value::Integer(v.trim().parse::<i64>().map_err(|_| loc.err(format!("could not parse integer value {}", excerpt(&v))))?),
                    "boolean" => match v.trim().to_ascii_lowercase().as_str() {
                        "true" => Value::Bool(true),
                        "false" => Value::Bool(false),
                        _ => return Err(loc.err(format!("could not parse boolean value {} (must be \"true\" or \"false\")", excerpt(&v)))),
                    },
                    "string" => Value::Str(v),
                    _ => {
                        let t = parse_floats(&v).map_err(|m| loc.err(m))?;
                        match t.len() {
                            1 => Value::Rgb([t[0] as f32; 3]),
                            3 => Value::Rgb([t[0] as f32, t[1] as f32, t[2] as f32]),
                            n => return Err(loc.err(format!("<rgb> needs one or three values, got {n}"))),
                        }
                    }
                };
                self.add_prop(parent, name, value, loc, ctx.legacy)
            }
            "spectrum" => {
                let attrs = self.attributes(el, ctx, &["name", "value", "filename"], &["name"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                no_children(&loc)?;
                let name = get(&attrs, "name").unwrap_or_default();
                let spectrum = match (get(&attrs, "value"), get(&attrs, "filename")) {
                    (Some(v), None) => parse_spectrum(&v).map_err(|m| loc.err(m))?,
                    (None, Some(f)) => {
                        let path = resolve_in(&f, search, &[]).ok_or_else(|| loc.err(format!("spectrum file {} not found", excerpt(&f))))?;
                        let text = read_text_bounded(&path, MAX_SPECTRUM_BYTES).map_err(|e| loc.err(format!("cannot read \"{}\": {e}", path.display())))?;
                        self.files.push(path.clone());
                        spectrum_from_file(&text).map_err(|m| loc.err(format!("{}: {m}", path.display())))?
                    }
                    _ => return Err(loc.err("<spectrum> needs either a \"value\" or a \"filename\" attribute (not both)")),
                };
                self.add_prop(parent, name, Value::Spectrum(spectrum), loc, ctx.legacy)
            }
            "point" | "vector" => {
                let attrs = self.attributes(el, ctx, &["name", "value", "x", "y", "z"], &["name"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                no_children(&loc)?;
                let name = get(&attrs, "name").unwrap_or_default();
                let v = xyz(&attrs, None, &loc)?;
                self.add_prop(parent, name, Value::Vector(v), loc, ctx.legacy)
            }
            "transform" => {
                let attrs = self.attributes(el, ctx, &["name"], &["name"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                let mut t = Transform::IDENTITY;
                for op in el.children().filter(|c| c.is_element()) {
                    let op_line = ctx.line(op);
                    let op_loc = Loc { file: ctx.file.clone(), line: op_line, element: format!("<{}>", short(op.tag_name().name())) };
                    let m = self.transform_op(op, ctx, &op_loc)?;
                    t = m.compose(&t);
                }
                let name = get(&attrs, "name").unwrap_or_default();
                self.add_prop(parent, name, Value::Transform(t), loc, ctx.legacy)
            }
            "ref" => {
                let attrs = self.attributes(el, ctx, &["id", "name"], &["id"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                no_children(&loc)?;
                let name = match get(&attrs, "name") {
                    Some(n) => n,
                    None => next_arg(args),
                };
                self.add_prop(parent, name, Value::Ref(get(&attrs, "id").unwrap_or_default()), loc, ctx.legacy)
            }
            "alias" => {
                let attrs = self.attributes(el, ctx, &["id", "as"], &["id", "as"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                let (src, dst) = (get(&attrs, "id").unwrap_or_default(), get(&attrs, "as").unwrap_or_default());
                if self.ids.contains_key(&dst) {
                    return Err(loc.err(format!("alias destination id {} already exists", excerpt(&dst))));
                }
                let idx = *self.ids.get(&src).ok_or_else(|| loc.err(format!("alias source id {} not found", excerpt(&src))))?;
                self.ids.insert(dst, idx);
                Ok(())
            }
            "default" => {
                let attrs = self.attributes(el, ctx, &["name", "value"], &["name", "value"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                let name = get(&attrs, "name").unwrap_or_default();
                if name.is_empty() {
                    return Err(loc.err("<default> needs a non-empty name"));
                }
                self.params.add(&name, &get(&attrs, "value").unwrap_or_default(), false);
                if let Some(&i) = self.params.index.get(&name) {
                    self.params.entries[i].used.set(true);
                }
                if !self.params.declared.contains(&name) {
                    self.params.declared.push(name);
                }
                Ok(())
            }
            "path" => {
                let attrs = self.attributes(el, ctx, &["value"], &["value"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                if !parent_is_root {
                    return Err(loc.err("<path> can only be a child of the root element"));
                }
                let v = PathBuf::from(get(&attrs, "value").unwrap_or_default());
                let mut dir = if v.is_absolute() { v.clone() } else { ctx.dir.join(&v) };
                if !dir.is_dir() && !v.is_absolute() {
                    if let Some(found) = resolve_in(&v.to_string_lossy(), search, &[]) {
                        dir = found;
                    }
                }
                if !dir.is_dir() {
                    return Err(loc.err(format!("<path>: folder \"{}\" not found", dir.display())));
                }
                search.insert(0, dir);
                Ok(())
            }
            "include" => {
                let attrs = self.attributes(el, ctx, &["filename", "name"], &["filename"], &loc)?;
                let loc = Loc { element: describe(tag_name, &attrs), ..loc };
                let f = get(&attrs, "filename").unwrap_or_default();
                let mut inc_search = search.clone();
                inc_search.insert(0, ctx.dir.clone());
                let path = resolve_in(&f, &inc_search, &[]).ok_or_else(|| loc.err(format!("included file {} not found", excerpt(&f))))?;
                let canonical = std::fs::canonicalize(&path).unwrap_or_else(|_| path.clone());
                if let Some(i) = self.include_stack.iter().position(|p| *p == canonical) {
                    let chain: Vec<String> = self.include_stack[i..].iter().chain(std::iter::once(&canonical)).map(|p| p.display().to_string()).collect();
                    return Err(loc.err(format!("cyclic include: {}", chain.join(" → "))));
                }
                if self.include_stack.len() >= MAX_INCLUDE_DEPTH {
                    return Err(loc.err(format!("includes nested deeper than {MAX_INCLUDE_DEPTH}")));
                }
                if self.documents >= MAX_DOCUMENTS {
                    return Err(loc.err(format!(
                        "more than {MAX_DOCUMENTS} documents read in all (each <include> reads its file again: files including one another repeatedly?)"
                    )));
                }
                let text = read_text_bounded(&path, MAX_XML_BYTES).map_err(|e| loc.err(format!("cannot read included file \"{}\": {e}", path.display())))?;
                self.files.push(path.clone());
                self.documents += 1;
                self.expanded_bytes += text.len();
                if self.expanded_bytes > MAX_EXPANDED_BYTES {
                    return Err(loc.err(format!(
                        "more than {} MiB of XML read in all, includes counted each time they are read (files including one another repeatedly?)",
                        MAX_EXPANDED_BYTES >> 20
                    )));
                }
                let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
                self.include_stack.push(canonical);
                let r = self.parse_text(&text, Rc::new(path), &dir, Some(parent), get(&attrs, "name"), &mut inc_search, args);
                self.include_stack.pop();
                r
            }
            "translate" | "rotate" | "scale" | "lookat" | "matrix" => Err(loc.err(format!("<{tag_name}> can only appear inside a <transform>"))),
            other => Err(loc.err(format!("unknown element <{}>", short(other)))),
        }
    }

    /// One operation of a `<transform>` as a matrix.
    fn transform_op(&self, op: roxmltree::Node, ctx: &FileCtx, loc: &Loc) -> SceneResult<Transform> {
        let name = op.tag_name().name();
        if let Some(c) = op.children().find(|c| c.is_element()) {
            return Err(loc.err(format!("<{}> cannot occur inside <{name}>", short(c.tag_name().name()))));
        }
        let get = |attrs: &[(String, String)], k: &str| attrs.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
        match name {
            "translate" => {
                let attrs = self.attributes(op, ctx, &["value", "x", "y", "z"], &[], loc)?;
                Ok(Transform::translate(xyz(&attrs, Some(0.0), loc)?))
            }
            "scale" => {
                let attrs = self.attributes(op, ctx, &["value", "x", "y", "z"], &[], loc)?;
                let s = xyz(&attrs, Some(1.0), loc)?;
                Transform::scale(s).ok_or_else(|| loc.err(format!("scale {s} has a zero factor: the transform would be singular")))
            }
            "rotate" => {
                let attrs = self.attributes(op, ctx, &["value", "x", "y", "z", "angle"], &["angle"], loc)?;
                let axis = xyz(&attrs, Some(0.0), loc)?;
                let angle = parse_f64(&get(&attrs, "angle").unwrap_or_default()).map_err(|m| loc.err(m))? as f32;
                Transform::rotate(axis, angle).ok_or_else(|| loc.err("rotation axis cannot be zero"))
            }
            "lookat" => {
                let attrs = self.attributes(op, ctx, &["origin", "target", "up"], &["origin", "target"], loc)?;
                let o = vec3_from(&get(&attrs, "origin").unwrap_or_default(), loc)?;
                let t = vec3_from(&get(&attrs, "target").unwrap_or_default(), loc)?;
                let mut up = match get(&attrs, "up") {
                    Some(u) if !u.trim().is_empty() => vec3_from(&u, loc)?,
                    _ => Vec3::ZERO,
                };
                if up == Vec3::ZERO {
                    let d = (t - o).normalize_or_zero();
                    up = coordinate_system(d);
                }
                Transform::look_at(o, t, up).ok_or_else(|| loc.err("invalid lookat: origin equals target, or up is parallel to the view direction"))
            }
            "matrix" => {
                let attrs = self.attributes(op, ctx, &["value"], &["value"], loc)?;
                let v = parse_floats(&get(&attrs, "value").unwrap_or_default()).map_err(|m| loc.err(m))?;
                let m = match v.len() {
                    16 => Mat4::from_cols_array(&std::array::from_fn(|i| v[i] as f32)).transpose(),
                    9 => {
                        let m3 = Mat3::from_cols_array(&std::array::from_fn(|i| v[i] as f32)).transpose();
                        Mat4::from_mat3(m3)
                    }
                    n => return Err(loc.err(format!("<matrix> needs 9 or 16 values, got {n}"))),
                };
                Transform::from_matrix(m).ok_or_else(|| loc.err("the matrix is singular or not finite"))
            }
            other => Err(loc.err(format!("unexpected <{}> inside <transform> (expected translate, rotate, scale, lookat or matrix)", short(other)))),
        }
    }
}

fn parse_version(s: &str) -> Option<(u32, u32, u32)> {
    let parts: Vec<&str> = s.trim().split('.').collect();
    if parts.is_empty() || parts.len() > 3 {
        return None;
    }
    let mut v = [0u32; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p.parse().ok()?;
    }
    Some((v[0], v[1], v[2]))
}

/// Mitsuba's rule: an uppercase letter after a lowercase one starts a new `_`-separated word;
/// a run of uppercase letters stays in that word (`intIOR` → `int_ior`, `toWorld` → `to_world`).
fn camel_to_snake(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    let mut out = String::with_capacity(s.len() + 4);
    let mut i = 0;
    while i < c.len() {
        if i > 0 && c[i - 1].is_ascii_lowercase() && c[i].is_ascii_uppercase() {
            out.push('_');
            out.push(c[i].to_ascii_lowercase());
            while i + 1 < c.len() && c[i + 1].is_ascii_uppercase() {
                i += 1;
                out.push(c[i].to_ascii_lowercase());
            }
        } else {
            out.push(c[i]);
        }
        i += 1;
    }
    out
}

fn vec3_from(s: &str, loc: &Loc) -> SceneResult<Vec3> {
    let v = parse_floats(s).map_err(|m| loc.err(m))?;
    if v.len() != 3 {
        return Err(loc.err(format!("expected 3 values, got {} in {}", v.len(), excerpt(s))));
    }
    Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
}

/// x/y/z attributes or `value` (1 value: all three; 3 values). `default`: value of a missing
/// component (None: all three are required).
fn xyz(attrs: &[(String, String)], default: Option<f32>, loc: &Loc) -> SceneResult<Vec3> {
    let get = |k: &str| attrs.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str());
    if let Some(v) = get("value") {
        if get("x").is_some() || get("y").is_some() || get("z").is_some() {
            return Err(loc.err("cannot mix \"value\" with \"x\"/\"y\"/\"z\""));
        }
        let t = parse_floats(v).map_err(|m| loc.err(m))?;
        return match t.len() {
            1 => Ok(Vec3::splat(t[0] as f32)),
            3 => Ok(Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32)),
            n => Err(loc.err(format!("\"value\" needs 1 or 3 numbers, got {n}"))),
        };
    }
    let mut out = [0f32; 3];
    for (i, k) in ["x", "y", "z"].iter().enumerate() {
        out[i] = match (get(k), default) {
            (Some(s), _) => parse_f64(s).map_err(|m| loc.err(m))? as f32,
            (None, Some(d)) => d,
            (None, None) => return Err(loc.err(format!("missing attribute \"{k}\" (or give \"value\")"))),
        };
    }
    Ok(Vec3::from(out))
}

/// The first vector of Mitsuba's `coordinate_system(n)` (Duff et al. 2017), used as `up`
/// when a lookat gives none.
fn coordinate_system(n: Vec3) -> Vec3 {
    let sign = 1f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    Vec3::new(n.x * n.x * a * sign + 1.0, sign * b, -sign * n.x)
}

fn parse_spectrum(s: &str) -> Result<Spectrum, String> {
    let toks: Vec<&str> = tokens(s).collect();
    if toks.len() == 1 && !toks[0].contains(':') {
        return Ok(Spectrum::Uniform(parse_f64(toks[0])? as f32));
    }
    if toks.is_empty() {
        return Err("empty spectrum value".into());
    }
    let mut wl = Vec::new();
    let mut vals = Vec::new();
    for t in toks {
        let (a, b) = t.split_once(':').ok_or_else(|| format!("invalid spectrum entry {} (expected wavelength:value pairs)", excerpt(t)))?;
        wl.push(parse_f64(a)? as f32);
        vals.push(parse_f64(b)? as f32);
    }
    Spectrum::sampled(wl, vals)
}

fn spectrum_from_file(text: &str) -> Result<Spectrum, String> {
    let (mut wl, mut vals) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let t: Vec<&str> = l.split_whitespace().collect();
        if t.len() < 2 {
            return Err(format!("line {}: expected \"wavelength value\"", i + 1));
        }
        wl.push(parse_f64(t[0]).map_err(|m| format!("line {}: {m}", i + 1))? as f32);
        vals.push(parse_f64(t[1]).map_err(|m| format!("line {}: {m}", i + 1))? as f32);
    }
    Spectrum::sampled(wl, vals)
}

/// `name` if absolute and present, else the first `dir/name` that exists in `dirs`, then in
/// `more`.
fn resolve_in(name: &str, dirs: &[PathBuf], more: &[PathBuf]) -> Option<PathBuf> {
    let p = Path::new(name);
    if p.is_absolute() {
        return p.exists().then(|| p.to_path_buf());
    }
    dirs.iter().chain(more).map(|d| d.join(p)).find(|c| c.exists())
}

// ============================================================================================
//   Pass 2: nodes → Scene
// ============================================================================================

/// The property bag of a node, for the plugin that reads it.
fn props_of(node: &Node) -> Properties<'_> {
    Properties::new(node.tag, &node.plugin, &node.loc, &node.props, &node.search, node.legacy)
}

/// Longest chain of nested BSDFs a material may have (deeper: refused where used).
const MAX_BSDF_HEIGHT: usize = 16;
/// Shapes in all, the scene's and those its instances flatten to (shape ids are u32).
const MAX_INSTANCED_SHAPES: u64 = 1 << 30;

#[derive(Clone, Copy, Debug)]
enum Built {
    Bsdf(usize),
    Texture(usize),
    Emitter(usize),
    Group(usize),
    Medium(usize),
    Volume(usize),
    Phase(usize),
}

struct Builder<'p> {
    p: &'p Parser<'p>,
    /// Objects built so far (the interrupt is polled every `POLL_EVERY`).
    objects: usize,
    shapes: Vec<SceneShape>,
    bsdfs: Vec<SceneBsdf>,
    bsdf_origins: Vec<crate::scene::properties::Origin>,
    emitters: Vec<SceneEmitter>,
    emitter_origins: Vec<crate::scene::properties::Origin>,
    textures: Vec<SceneTexture>,
    /// `textures` as the renderer evaluates them, a zero constant for those it cannot.
    all_textures: Vec<RenderTexture>,
    /// Per BSDF being built, the BSDFs it took so far.
    nested: Vec<Vec<usize>>,
    /// A `<sensor>` found in the shape being read, and the sensors attached to shapes
    /// (sensor node, shape index); the sensor's shape, once chosen.
    pending_sensor: Option<usize>,
    /// The sub-sensors of the `batch` sensor being built, for its plugin to take.
    nested_sensors: Vec<Sensor>,
    attached_sensors: Vec<(usize, usize)>,
    sensor_shape: Option<usize>,
    groups: Vec<SceneGroup>,
    instances: Vec<SceneInstance>,
    /// Shape ids the instances flatten to so far (bounded: `MAX_INSTANCED_SHAPES`).
    instanced_shapes: u64,
    media: Vec<SceneMedium>,
    /// The sensor's medium, once read.
    sensor_medium: Option<usize>,
    /// Volumes and phase functions built so far (by `Built::Volume` / `Built::Phase` index).
    volumes: Vec<Volume>,
    phases: Vec<Phase>,
    built: HashMap<usize, Built>,
    in_progress: Vec<usize>,
    images: HashMap<(PathBuf, bool), Arc<Image>>,
    /// Every file a plugin named and the build found (meshes, images, …).
    files: std::cell::RefCell<Vec<PathBuf>>,
}

const SUPPORTED: &[(Tag, &[&str])] = &[
    (Tag::Shape, &[]),
    (Tag::Bsdf, &[]),
    (Tag::Texture, &[]),
    (Tag::Spectrum, &[]),
    (Tag::Emitter, &[]),
    (Tag::Sensor, &[]),
    (Tag::Film, &[]),
    (Tag::RFilter, &[]),
    (Tag::Sampler, &[]),
];

impl BuildContext for Builder<'_> {
    fn describe(&self, via: &Prop) -> SceneResult<(Tag, String, String)> {
        let n = self.node(self.target(via)?);
        Ok((n.tag, n.plugin.clone(), n.loc.element.clone()))
    }

    fn build(&mut self, via: &Prop) -> SceneResult<Object> {
        let i = self.target(via)?;
        match self.node(i).tag {
            Tag::Texture | Tag::Spectrum => self.build_texture_node(i, via),
            Tag::Bsdf => {
                let b = self.build_bsdf(i, via)?;
                if let Some(top) = self.nested.last_mut() {
                    top.push(b);
                }
                Ok(Object::Bsdf(b))
            }
            _ => Err(via.loc.err(format!("{} must be a texture, spectrum or bsdf, not {}", excerpt(&via.name), self.node(i).loc.element))),
        }
    }

    fn texture(&self, i: usize) -> Option<&RenderTexture> {
        self.textures.get(i)?.texture.as_ref()
    }

    fn textures(&self) -> &[RenderTexture] {
        &self.all_textures
    }

    fn interrupt(&self) -> Interrupt<'_> {
        self.p.interrupt
    }

    fn take_nested_sensors(&mut self) -> Vec<Sensor> {
        std::mem::take(&mut self.nested_sensors)
    }
    fn attached_shape(&self) -> Option<(usize, &Shape, bool)> {
        let i = self.sensor_shape?;
        self.shapes.get(i).map(|s| (i, &s.shape, s.flip_normals))
    }

    fn resolve_file(&self, props: &Properties, name: &str) -> SceneResult<(PathBuf, String)> {
        let Some((f, loc)) = props.opt_string(name)? else {
            return Err(props.err(format!("missing required parameter \"{name}\"")));
        };
        match resolve_in(&f, props.search, &self.p.final_search) {
            Some(p) => {
                self.files.borrow_mut().push(p.clone());
                Ok((p, f))
            }
            None => {
                let dirs: Vec<String> = props.search.iter().chain(&self.p.final_search).map(|d| d.display().to_string()).collect();
                let mut dedup: Vec<String> = Vec::new();
                for d in dirs {
                    if !dedup.contains(&d) {
                        dedup.push(d);
                    }
                }
                Err(loc.err(format!("file {} not found (searched: {})", excerpt(&f), dedup.join(", "))))
            }
        }
    }

    fn load_image(&mut self, props: &Properties, raw: bool) -> SceneResult<(PathBuf, Arc<Image>)> {
        let (path, _) = self.resolve_file(props, "filename")?;
        if let Some(img) = self.images.get(&(path.clone(), raw)) {
            return Ok((path, img.clone()));
        }
        let r = if raw { crate::image::read_texture_raw(&path) } else { crate::image::read_texture(&path) };
        let loc = &props.get("filename").map(|p| p.loc.clone()).unwrap_or_else(|| props.loc.clone());
        let img = Arc::new(r.map_err(|e| loc.err(format!("cannot load image: {e}")))?);
        self.images.insert((path.clone(), raw), img.clone());
        Ok((path, img))
    }
}

impl VolumeContext for Builder<'_> {
    fn build_volume(&mut self, via: &Prop) -> SceneResult<Volume> {
        let i = self.target(via)?;
        if let Some(Built::Volume(v)) = self.built.get(&i) {
            return Ok(self.volumes[*v].clone());
        }
        let plugin = self.plugin_of(i, via, Tag::Volume, registry::VOLUMES)?;
        let v = self.run_plugin(i, via, |props, cx| plugin(props, cx))?;
        self.built.insert(i, Built::Volume(self.volumes.len()));
        self.volumes.push(v.clone());
        Ok(v)
    }
}

impl PhaseContext for Builder<'_> {
    fn build_phase(&mut self, via: &Prop) -> SceneResult<Phase> {
        let i = self.target(via)?;
        if let Some(Built::Phase(v)) = self.built.get(&i) {
            return Ok(self.phases[*v].clone());
        }
        let plugin = self.plugin_of(i, via, Tag::Phase, registry::PHASES)?;
        let v = self.run_plugin(i, via, |props, cx| plugin(props, cx))?;
        self.built.insert(i, Built::Phase(self.phases.len()));
        self.phases.push(v.clone());
        Ok(v)
    }
}

impl BsdfContext<Material> for Builder<'_> {
    fn material(&self, i: usize) -> crate::scene::properties::Built<Material> {
        self.bsdfs[i].material.clone()
    }
}

impl<'p> Builder<'p> {
    fn new(p: &'p Parser<'p>) -> Builder<'p> {
        Builder {
            p,
            objects: 0,
            shapes: vec![],
            bsdfs: vec![],
            bsdf_origins: vec![],
            emitters: vec![],
            emitter_origins: vec![],
            textures: vec![],
            all_textures: vec![],
            nested: vec![],
            pending_sensor: None,
            nested_sensors: Vec::new(),
            attached_sensors: vec![],
            sensor_shape: None,
            groups: vec![],
            instances: vec![],
            instanced_shapes: 0,
            media: vec![],
            sensor_medium: None,
            volumes: vec![],
            phases: vec![],
            built: HashMap::new(),
            in_progress: vec![],
            images: HashMap::new(),
            files: Default::default(),
        }
    }

    fn node(&self, i: usize) -> &'p Node {
        &self.p.nodes[i]
    }

    /// Check the node's plugin is one we build; the error names the plugin.
    fn check_plugin(&self, i: usize) -> SceneResult<()> {
        let n = self.node(i);
        let registered = match n.tag {
            Tag::Bsdf => Some(registry::names(registry::BSDFS)),
            Tag::Texture => Some(registry::names(registry::TEXTURES)),
            Tag::Spectrum => Some(registry::names(registry::SPECTRA)),
            Tag::Sensor => Some(registry::names(registry::SENSORS)),
            Tag::Emitter => Some(registry::names(registry::EMITTERS)),
            Tag::Shape => Some(registry::names(registry::SHAPES).into_iter().chain(["shapegroup", "instance"]).collect()),
            Tag::Film => Some(registry::names(registry::FILMS)),
            Tag::RFilter => Some(registry::names(registry::RFILTERS)),
            Tag::Sampler => Some(registry::names(registry::SAMPLERS)),
            Tag::Integrator => Some(registry::names(registry::INTEGRATORS)),
            Tag::Medium => Some(registry::names(registry::MEDIA)),
            Tag::Phase => Some(registry::names(registry::PHASES)),
            Tag::Volume => Some(registry::names(registry::VOLUMES)),
            _ => None,
        };
        let found = match &registered {
            Some(names) => Some((n.tag, names.as_slice())),
            None => SUPPORTED.iter().find(|(t, _)| *t == n.tag).copied(),
        };
        match found {
            None => Err(n.loc.err(format!("<{}> is not supported yet", n.tag.name()))),
            Some((_, list)) if !list.contains(&n.plugin.as_str()) => {
                Err(n.loc.err(format!("{} plugin {} is not supported (supported: {})", n.tag.name(), excerpt(&n.plugin), list.join(", "))))
            }
            _ => Ok(()),
        }
    }

    /// The node an object-valued property designates.
    fn target(&self, p: &Prop) -> SceneResult<usize> {
        match &p.value {
            Value::Object(i) => Ok(*i),
            Value::Ref(id) => self.p.ids.get(id).copied().ok_or_else(|| p.loc.err(format!("reference to undefined id {}", excerpt(id)))),
            _ => Err(p.loc.err(format!("{} must be an object, not {}", excerpt(&p.name), p.value.type_name()))),
        }
    }

    fn enter(&mut self, i: usize, via: &Prop) -> SceneResult<()> {
        if self.in_progress.contains(&i) {
            return Err(via.loc.err(format!("reference cycle through {}", self.node(i).loc.element)));
        }
        if self.in_progress.len() >= MAX_NESTING {
            return Err(via.loc.err(format!("objects nested (or referenced in a chain) deeper than {MAX_NESTING}")));
        }
        self.in_progress.push(i);
        Ok(())
    }

    // ---------------------------------------------------------------- scene

    fn build_scene(mut self) -> SceneResult<Scene> {
        let root = self.node(0);
        let props = props_of(root);
        let mut sensor_node: Option<usize> = None;
        let mut integrator_node: Option<usize> = None;
        for prop in props.objects() {
            self.objects += 1;
            self.p.interrupt.every(self.objects).map_err(|e| e.in_file(&*prop.loc.file).at_line(prop.loc.line))?;
            let i = self.target(prop)?;
            let n = self.node(i);
            match n.tag {
                Tag::Shape => {
                    if matches!(prop.value, Value::Ref(_)) {
                        return Err(prop.loc.err("a shape cannot be referenced from the scene (use shapegroup/instance)"));
                    }
                    self.check_plugin(i)?;
                    if n.plugin == "shapegroup" {
                        self.build_group(i, prop)?;
                    } else {
                        self.build_shape(i, prop)?;
                    }
                }
                Tag::Bsdf => {
                    self.build_bsdf(i, prop)?;
                }
                Tag::Texture | Tag::Spectrum => {
                    self.build_texture_node(i, prop)?;
                }
                Tag::Emitter => {
                    let e = self.build_emitter(i, prop)?;
                    if self.emitters[e].on_surface {
                        let kind = self.emitters[e].kind;
                        return Err(self.node(i).loc.err(format!("an {kind} emitter must be nested in (or referenced from) a <shape>")));
                    }
                }
                Tag::Sensor => {
                    if let Some(prev) = sensor_node {
                        let pl = &self.node(prev).loc;
                        return Err(n.loc.err(format!("more than one <sensor> (the first is at line {}); montelux renders one sensor", pl.line)));
                    }
                    sensor_node = Some(i);
                }
                Tag::Integrator => {
                    if let Some(prev) = integrator_node {
                        let pl = &self.node(prev).loc;
                        return Err(n.loc.err(format!("more than one <integrator> (the first is at line {})", pl.line)));
                    }
                    integrator_node = Some(i);
                }
                Tag::Medium => {
                    self.build_medium(i, prop)?;
                }
                Tag::Phase => {
                    self.build_phase(prop)?;
                }
                Tag::Volume => {
                    self.build_volume(prop)?;
                }
                Tag::Film | Tag::RFilter | Tag::Sampler | Tag::Scene => {
                    return Err(n.loc.err(format!("<{}> must be nested in a <sensor>/<film>, not in the scene", n.tag.name())))
                }
            }
        }
        props.finish()?;
        for &(i, shape) in &self.attached_sensors {
            if let Some(prev) = sensor_node {
                let pl = &self.node(prev).loc;
                return Err(self.node(i).loc.err(format!("more than one <sensor> (the first is at line {}); montelux renders one sensor", pl.line)));
            }
            sensor_node = Some(i);
            self.sensor_shape = Some(shape);
        }
        let sensor = match sensor_node {
            Some(i) => self.build_sensor(i)?,
            None => default_sensor(),
        };
        let integrator = match integrator_node {
            Some(i) => self.build_integrator(i)?,
            None => Integrator::default(),
        };
        Ok(Scene {
            shapes: self.shapes,
            groups: self.groups,
            instances: self.instances,
            bsdfs: self.bsdfs,
            bsdf_origins: self.bsdf_origins,
            emitters: self.emitters,
            emitter_origins: self.emitter_origins,
            textures: self.textures,
            media: self.media,
            sensor_medium: self.sensor_medium,
            sensor,
            integrator,
            source: None,
            files: {
                let mut files = self.p.files.clone();
                for f in self.files.take() {
                    if !files.contains(&f) {
                        files.push(f);
                    }
                }
                files
            },
            origin: 0,
        })
    }

    // ---------------------------------------------------------------- shapes

    /// Build shape node `i` and add it (or, for an instance, its record) to the scene.
    fn build_shape(&mut self, i: usize, via: &Prop) -> SceneResult<()> {
        if self.node(i).plugin == "instance" {
            return self.build_instance(i);
        }
        let (shapes, area) = self.shape_parts(i, via, false)?;
        let node = self.node(i);
        for mut s in shapes {
            let index = self.shapes.len();
            if let Some(emitter) = &area {
                let _ = index;
                s.emitter = Some(self.emitters.len());
                self.emitters.push(emitter.clone());
                self.emitter_origins.push(node.loc.origin());
            }
            if s.id.is_none() {
                s.id = node.id.clone();
            }
            self.shapes.push(s);
            if let Some(sensor) = self.pending_sensor.take() {
                self.attached_sensors.push((sensor, index));
            }
        }
        Ok(())
    }

    fn build_group(&mut self, i: usize, via: &Prop) -> SceneResult<usize> {
        if let Some(Built::Group(g)) = self.built.get(&i) {
            return Ok(*g);
        }
        self.enter(i, via)?;
        let node = self.node(i);
        let props = props_of(node);
        let mut members = Vec::new();
        for prop in props.objects() {
            let c = self.target(prop)?;
            let cn = self.node(c);
            if cn.tag != Tag::Shape {
                return Err(prop.loc.err(format!("a shapegroup holds shapes, not <{}>", cn.tag.name())));
            }
            self.check_plugin(c)?;
            if cn.plugin == "shapegroup" || cn.plugin == "instance" {
                return Err(cn.loc.err("nested shapegroups and instances inside a shapegroup are not supported"));
            }
            let (shapes, area) = self.shape_parts(c, prop, true)?;
            if area.is_some() {
                return Err(cn.loc.err("shapes in a shapegroup cannot carry area emitters"));
            }
            members.extend(shapes.into_iter().map(|mut s| {
                s.id = s.id.or_else(|| cn.id.clone());
                s
            }));
        }
        props.finish()?;
        self.in_progress.pop();
        let g = self.groups.len();
        self.groups.push(SceneGroup { id: node.id.clone(), shapes: members });
        self.built.insert(i, Built::Group(g));
        Ok(g)
    }

    /// An `instance` of a shapegroup: (group, to_world), the group's shapes not copied.
    fn build_instance(&mut self, i: usize) -> SceneResult<()> {
        let node = self.node(i);
        let props = props_of(node);
        let to_world = props.transform("to_world")?.unwrap_or_default();
        let mut group = None;
        for prop in props.objects() {
            let c = self.target(prop)?;
            let cn = self.node(c);
            if cn.tag == Tag::Shape && cn.plugin == "shapegroup" {
                if group.is_some() {
                    return Err(prop.loc.err("an instance refers to exactly one shapegroup"));
                }
                group = Some(self.build_group(c, prop)?);
            } else {
                return Err(prop.loc.err(format!("an instance takes a reference to a shapegroup, not {}", cn.loc.element)));
            }
        }
        props.finish()?;
        let Some(group) = group else {
            return Err(node.loc.err("an instance needs a <ref id=\"…\"/> to a shapegroup"));
        };
        self.instanced_shapes += self.groups[group].shapes.len() as u64;
        if self.shapes.len() as u64 + self.instanced_shapes > MAX_INSTANCED_SHAPES {
            return Err(node.loc.err(format!("instances of shapegroups add up to more than {MAX_INSTANCED_SHAPES} shapes")));
        }
        self.instances.push(SceneInstance { group, to_world, id: node.id.clone(), shapes_before: self.shapes.len() });
        Ok(())
    }

    /// The shapes of node `i` (one, or an instance's copies) and its area emitter's radiance.
    fn shape_parts(&mut self, i: usize, via: &Prop, in_group: bool) -> SceneResult<(Vec<SceneShape>, Option<SceneEmitter>)> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let plugin = node.plugin.as_str();
        if plugin == "shapegroup" {
            return Err(node.loc.err("a shapegroup must be a direct child of the scene"));
        }
        let to_world = props.transform("to_world")?.unwrap_or_default();

        if plugin == "instance" {
            // (build_group refuses instances in groups; build_shape takes them at the top)
            return Err(node.loc.err("an instance must be a direct child of the scene"));
        }
        let _ = via;

        let flip_normals = props.bool("flip_normals", false)?;
        let shape_plugin = registry::find(registry::SHAPES, plugin).ok_or_else(|| node.loc.err("shape plugin not registered"))?;
        let shape = shape_plugin(&props, self, &to_world)?;

        let mut bsdf = None;
        let mut area = None;
        let (mut interior, mut exterior) = (None, None);
        for prop in props.objects() {
            let c = self.target(prop)?;
            let cn = self.node(c);
            match cn.tag {
                Tag::Bsdf => {
                    if bsdf.is_some() {
                        return Err(prop.loc.err("a shape takes one BSDF"));
                    }
                    bsdf = Some(self.build_bsdf(c, prop)?);
                }
                Tag::Emitter => {
                    let emitter = self.emitter_of(c)?;
                    if !emitter.on_surface {
                        return Err(cn.loc.err(format!("only an emitter of a surface can be attached to a shape, not {}", excerpt(&cn.plugin))));
                    }
                    if area.is_some() {
                        return Err(prop.loc.err("a shape takes one area emitter"));
                    }
                    if matches!(shape, Shape::LinearCurve(_) | Shape::BSplineCurve(_)) {
                        // Mitsuba's curves have no sample_position: they cannot emit
                        return Err(cn
                            .loc
                            .err(format!("<shape type={}> cannot carry an area emitter (Mitsuba 3 cannot sample points on curves)", excerpt(plugin))));
                    }
                    area = Some(emitter);
                }
                Tag::Medium => {
                    let side = match prop.name.as_str() {
                        "interior" => &mut interior,
                        "exterior" => &mut exterior,
                        other => {
                            return Err(prop.loc.err(format!("a shape's medium is named \"interior\" or \"exterior\", not {}", excerpt(other))));
                        }
                    };
                    if side.is_some() {
                        return Err(prop.loc.err(format!("a shape takes one {} medium", prop.name)));
                    }
                    *side = Some(self.build_medium(c, prop)?);
                }
                // a sensor attached to the shape (an irradiancemeter measures over it)
                Tag::Sensor if matches!(shape, Shape::LinearCurve(_) | Shape::BSplineCurve(_)) => {
                    return Err(cn.loc.err(format!("<shape type={}> cannot carry a sensor (Mitsuba 3 cannot sample points on curves)", excerpt(plugin))));
                }
                Tag::Sensor if !in_group && self.pending_sensor.is_none() => self.pending_sensor = Some(c),
                Tag::Sensor => return Err(prop.loc.err("a sensor can be attached to one shape outside shapegroups, one per shape")),
                _ => return Err(prop.loc.err(format!("a shape cannot contain {}", cn.loc.element))),
            }
        }
        if area.is_some() && matches!(shape, Shape::SdfGrid(_) | Shape::Ellipsoids(_)) {
            let why = if plugin == "ellipsoidsmesh" {
                "montelux does not sample ellipsoid shells by area"
            } else {
                "Mitsuba 3's has no surface area and samples no positions"
            };
            return Err(node.loc.err(format!("an area emitter on a {plugin} shape is not supported ({why})")));
        }
        props.finish()?;
        Ok((vec![SceneShape { shape, bsdf, emitter: None, id: node.id.clone(), flip_normals, interior, exterior }], area))
    }

    // ---------------------------------------------------------------- bsdfs

    fn build_bsdf(&mut self, i: usize, via: &Prop) -> SceneResult<usize> {
        if let Some(b) = self.built.get(&i) {
            return match b {
                Built::Bsdf(b) => Ok(*b),
                _ => Err(via.loc.err("not a bsdf")),
            };
        }
        let node = self.node(i);
        if node.tag != Tag::Bsdf {
            return Err(via.loc.err(format!("expected a bsdf, found {}", node.loc.element)));
        }
        self.check_plugin(i)?;
        let plugin = registry::find(registry::BSDFS, &node.plugin).ok_or_else(|| node.loc.err("bsdf plugin not registered"))?;
        self.enter(i, via)?;
        let props = props_of(node);
        self.nested.push(Vec::new());
        let built = plugin(&props, self);
        let nested = self.nested.pop().unwrap_or_default();
        let mut material = built?;
        props.finish()?;
        self.in_progress.pop();
        let height = nested.iter().map(|&j| self.bsdfs[j].height + 1).max().unwrap_or(0);
        if height > MAX_BSDF_HEIGHT {
            // (a shape using it is refused by the world; building it would copy its nested
            // materials once per path through them)
            material = Err(Unevaluable::of_plugin(format!("BSDFs nested more than {MAX_BSDF_HEIGHT} deep")));
        }
        if let Err(u) = &mut material {
            if u.at.is_none() {
                u.at = Some(node.loc.origin());
            }
        }
        let idx = self.bsdfs.len();
        self.bsdfs.push(SceneBsdf { kind: node.plugin.clone(), material, nested, height });
        self.bsdf_origins.push(node.loc.origin());
        self.built.insert(i, Built::Bsdf(idx));
        Ok(idx)
    }

    // ---------------------------------------------------------------- textures

    fn build_texture_node(&mut self, i: usize, via: &Prop) -> SceneResult<Object> {
        if let Some(Built::Texture(t)) = self.built.get(&i) {
            return Ok(Object::Texture(*t));
        }
        // textures reference textures (`checkerboard`'s `color0`…): a cycle would recurse forever
        self.enter(i, via)?;
        let r = self.build_texture_node_inner(i);
        self.in_progress.pop();
        r
    }

    fn build_texture_node_inner(&mut self, i: usize) -> SceneResult<Object> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let table = if node.tag == Tag::Spectrum { registry::SPECTRA } else { registry::TEXTURES };
        let plugin = registry::find(table, &node.plugin).ok_or_else(|| node.loc.err("texture plugin not registered"))?;
        let props = props_of(node);
        let built = plugin(&props, self)?;
        props.finish()?;
        Ok(match built {
            TexturePlugin::Constant(s) => Object::Spectrum(s),
            TexturePlugin::Texture(texture) => {
                let idx = self.textures.len();
                self.all_textures.push(texture.clone().unwrap_or(ConstantTexture::shared(Vec3::ZERO)));
                self.textures.push(SceneTexture { kind: node.plugin.clone(), texture });
                self.built.insert(i, Built::Texture(idx));
                Object::Texture(idx)
            }
        })
    }

    // ---------------------------------------------------------------- media

    /// Build medium node `i` (once; shapes and the sensor refer to it by index).
    fn build_medium(&mut self, i: usize, via: &Prop) -> SceneResult<usize> {
        if let Some(Built::Medium(m)) = self.built.get(&i) {
            return Ok(*m);
        }
        let plugin = self.plugin_of(i, via, Tag::Medium, registry::MEDIA)?;
        let mut medium = self.run_plugin(i, via, |props, cx| plugin(props, cx))?;
        let node = self.node(i);
        if let Err(u) = &mut medium {
            if u.at.is_none() {
                u.at = Some(node.loc.origin());
            }
        }
        let idx = self.media.len();
        self.media.push(SceneMedium { kind: node.plugin.clone(), medium, id: node.id.clone() });
        self.built.insert(i, Built::Medium(idx));
        Ok(idx)
    }

    /// The plugin of node `i` (designated by `via`), which must be a `tag` element whose
    /// plugin `table` lists.
    fn plugin_of<F: Copy>(&self, i: usize, via: &Prop, tag: Tag, table: &[(&str, F)]) -> SceneResult<F> {
        let node = self.node(i);
        if node.tag != tag {
            return Err(via.loc.err(format!("{} must be a <{}>, not {}", excerpt(&via.name), tag.name(), node.loc.element)));
        }
        self.check_plugin(i)?;
        registry::find(table, &node.plugin).ok_or_else(|| node.loc.err(format!("{} plugin not registered", tag.name())))
    }

    /// Run a plugin on node `i`'s properties (a reference cycle through it is an error), then
    /// require every property read.
    fn run_plugin<T>(&mut self, i: usize, via: &Prop, plugin: impl FnOnce(&Properties, &mut Self) -> SceneResult<T>) -> SceneResult<T> {
        self.enter(i, via)?;
        let props = props_of(self.node(i));
        let built = plugin(&props, self)?;
        props.finish()?;
        self.in_progress.pop();
        Ok(built)
    }

    // ---------------------------------------------------------------- emitters

    fn build_emitter(&mut self, i: usize, via: &Prop) -> SceneResult<usize> {
        if let Some(Built::Emitter(e)) = self.built.get(&i) {
            return Ok(*e);
        }
        let e = self.emitter_of(i)?;
        let _ = via;
        let idx = self.emitters.len();
        self.emitters.push(e);
        self.emitter_origins.push(self.node(i).loc.origin());
        self.built.insert(i, Built::Emitter(idx));
        Ok(idx)
    }

    /// Emitter node `i` built by its plugin (not yet added to the scene).
    fn emitter_of(&mut self, i: usize) -> SceneResult<SceneEmitter> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let (kind, (plugin, on_surface)) =
            registry::EMITTERS.iter().find(|(n, _)| *n == node.plugin).copied().ok_or_else(|| node.loc.err("emitter plugin not registered"))?;
        // an emitter's medium (Mitsuba's endpoints take one): read and built, not needed — a
        // light sample's transmittance is tracked from the shading point's medium
        for p in props.all() {
            if matches!(p.value, Value::Object(_) | Value::Ref(_)) && self.describe(p)?.0 == Tag::Medium {
                let p = props.get(&p.name).unwrap_or(p);
                let c = self.target(p)?;
                self.build_medium(c, p)?;
            }
        }
        let emitter = plugin(&props, self)?;
        props.finish()?;
        Ok(SceneEmitter { kind, emitter, on_surface })
    }

    // ---------------------------------------------------------------- sensor

    fn build_sensor(&mut self, i: usize) -> SceneResult<Sensor> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let (mut film, mut sampler, mut nested) = (None, None, Vec::new());
        for prop in props.objects() {
            let c = self.target(prop)?;
            match self.node(c).tag {
                Tag::Film if film.is_none() => film = Some(self.build_film(c)?),
                Tag::Sampler if sampler.is_none() => sampler = Some(self.build_sampler(c)?),
                // `batch` holds sensors (its plugin takes them, scene/sensors/batch.rs)
                Tag::Sensor if node.plugin == "batch" => nested.push(self.build_sensor(c)?),
                Tag::Medium if self.sensor_medium.is_none() => self.sensor_medium = Some(self.build_medium(c, prop)?),
                Tag::Medium => return Err(prop.loc.err("a sensor takes one medium")),
                _ => return Err(prop.loc.err(format!("a sensor takes one <film> and one <sampler>, not {}", self.node(c).loc.element))),
            }
        }
        let film = film.unwrap_or_default();
        let sampler = sampler.unwrap_or_default();
        let plugin = registry::find(registry::SENSORS, &node.plugin).ok_or_else(|| node.loc.err("sensor plugin not registered"))?;
        self.nested_sensors = nested;
        let camera = plugin(&props, self, &film)?;
        self.nested_sensors.clear();
        props.finish()?;
        Ok(Sensor { camera, film, sampler })
    }

    fn build_film(&mut self, i: usize) -> SceneResult<Film> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let mut rfilter = None;
        for prop in props.objects() {
            let c = self.target(prop)?;
            if self.node(c).tag != Tag::RFilter || rfilter.is_some() {
                return Err(prop.loc.err(format!("a film takes one <rfilter>, not {}", self.node(c).loc.element)));
            }
            rfilter = Some(self.build_rfilter(c)?);
        }
        let plugin = registry::find(registry::FILMS, &node.plugin).ok_or_else(|| node.loc.err("film plugin not registered"))?;
        let film = plugin(&props, self, rfilter)?;
        props.finish()?;
        Ok(film)
    }

    fn build_rfilter(&mut self, i: usize) -> SceneResult<RFilter> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let plugin = registry::find(registry::RFILTERS, &node.plugin).ok_or_else(|| node.loc.err("rfilter plugin not registered"))?;
        let f = plugin(&props)?;
        props.finish()?;
        Ok(f)
    }

    fn build_sampler(&mut self, i: usize) -> SceneResult<Sampler> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let plugin = registry::find(registry::SAMPLERS, &node.plugin).ok_or_else(|| node.loc.err("sampler plugin not registered"))?;
        let sampler = plugin(&props)?;
        props.finish()?;
        Ok(sampler)
    }

    // ---------------------------------------------------------------- integrator

    fn build_integrator(&mut self, i: usize) -> SceneResult<Integrator> {
        self.check_plugin(i)?;
        let node = self.node(i);
        let props = props_of(node);
        let plugin = registry::find(registry::INTEGRATORS, &node.plugin).ok_or_else(|| node.loc.err("integrator plugin not registered"))?;
        let it = plugin(&props, self)?;
        props.finish()?;
        Ok(it)
    }
}

impl IntegratorContext for Builder<'_> {
    fn integrator(&mut self, via: &Prop) -> SceneResult<Integrator> {
        let c = self.target(via)?;
        if self.node(c).tag != Tag::Integrator {
            return Err(via.loc.err(format!("an integrator nests <integrator> elements, not {}", self.node(c).loc.element)));
        }
        self.enter(c, via)?;
        let it = self.build_integrator(c);
        self.in_progress.pop();
        it
    }
}

fn default_sensor() -> Sensor {
    let film = Film::default();
    Sensor { camera: perspective::default_camera(&film), film, sampler: Sampler::default() }
}

#[cfg(test)]
#[path = "mitsuba_xml_tests.rs"]
mod tests;
