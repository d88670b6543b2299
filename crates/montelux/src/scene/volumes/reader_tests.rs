//! A stand-in for the scene reader in the volume and phase tests: elements as (tag, plugin,
//! properties), nested by index, built through the registry's `VOLUMES` and `PHASES` tables
//! as the reader does (the plugin, then `finish()`); files found in one folder.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;

use crate::geometry::Shape;
use crate::image::Image;
use crate::scene::error::SceneResult;
use crate::scene::load_options::Interrupt;
use crate::scene::phase::{Phase, PhaseContext};
use crate::scene::properties::{BuildContext, Loc, Object, Prop, Properties, Tag, Value};
use crate::scene::registry::{PHASES, VOLUMES};
use crate::scene::texture::RenderTexture;
use crate::scene::volumes::{Volume, VolumeContext};

#[derive(Clone)]
pub(crate) struct Node {
    pub tag: Tag,
    pub plugin: String,
    pub props: Vec<Prop>,
    pub loc: Loc,
    /// What `build` returns for a texture or spectrum node.
    pub object: Option<Object>,
}

pub(crate) struct TestCx {
    pub nodes: Vec<Node>,
    pub search: Vec<PathBuf>,
    pub files: RefCell<Vec<PathBuf>>,
    line: usize,
}

impl TestCx {
    pub fn new(dir: PathBuf) -> TestCx {
        TestCx { nodes: Vec::new(), search: vec![dir], files: RefCell::new(Vec::new()), line: 1 }
    }

    fn loc(&mut self, element: String) -> Loc {
        self.line += 1;
        Loc { file: Rc::new(PathBuf::from("test.xml")), line: self.line, element }
    }

    /// A property `name` = `value` (on its own line).
    pub fn prop(&mut self, name: &str, value: Value) -> Prop {
        let loc = self.loc(format!("<property name=\"{name}\">"));
        Prop { name: name.into(), value, loc }
    }

    /// An element; its index (for `Value::Object`).
    pub fn node(&mut self, tag: Tag, plugin: &str, props: Vec<Prop>) -> usize {
        let loc = self.loc(format!("<{} type=\"{plugin}\">", tag.name()));
        self.nodes.push(Node { tag, plugin: plugin.into(), props, loc, object: None });
        self.nodes.len() - 1
    }

    /// A texture or spectrum element that builds to `object`.
    pub fn object(&mut self, tag: Tag, plugin: &str, object: Object) -> usize {
        let i = self.node(tag, plugin, Vec::new());
        self.nodes[i].object = Some(object);
        i
    }

    fn with_props<T>(&mut self, i: usize, build: impl FnOnce(&Properties, &mut TestCx) -> SceneResult<T>) -> SceneResult<T> {
        let node = self.nodes[i].clone();
        let search = self.search.clone();
        let props = Properties::new(node.tag, &node.plugin, &node.loc, &node.props, &search, false);
        let out = build(&props, self)?;
        props.finish()?;
        Ok(out)
    }

    /// Build element i as a volume.
    pub fn volume(&mut self, i: usize) -> SceneResult<Volume> {
        let plugin = self.nodes[i].plugin.clone();
        let loc = self.nodes[i].loc.clone();
        let f = VOLUMES.iter().find(|(n, _)| *n == plugin).map(|e| e.1).ok_or_else(|| loc.err("unknown volume plugin"))?;
        self.with_props(i, |p, cx| f(p, cx))
    }

    /// Build element i as a phase function (tabphase too, which the lead registers).
    pub fn phase(&mut self, i: usize) -> SceneResult<Phase> {
        let plugin = self.nodes[i].plugin.clone();
        let loc = self.nodes[i].loc.clone();
        let f = PHASES
            .iter()
            .find(|(n, _)| *n == plugin)
            .map(|e| e.1)
            .or((plugin == "tabphase").then_some(crate::scene::phase::tabphase::from_properties as crate::scene::registry::PhasePluginFn))
            .ok_or_else(|| loc.err("unknown phase plugin"))?;
        self.with_props(i, |p, cx| f(p, cx))
    }

    fn target(via: &Prop) -> usize {
        match via.value {
            Value::Object(i) => i,
            _ => panic!("test context: only nested objects"),
        }
    }
}

impl BuildContext for TestCx {
    fn describe(&self, via: &Prop) -> SceneResult<(Tag, String, String)> {
        let n = &self.nodes[Self::target(via)];
        Ok((n.tag, n.plugin.clone(), n.loc.element.clone()))
    }
    fn build(&mut self, via: &Prop) -> SceneResult<Object> {
        let n = &self.nodes[Self::target(via)];
        n.object.clone().ok_or_else(|| via.loc.err("test context: not a texture or spectrum"))
    }
    fn texture(&self, _i: usize) -> Option<&RenderTexture> {
        None
    }
    fn textures(&self) -> &[RenderTexture] {
        &[]
    }
    fn attached_shape(&self) -> Option<(usize, &Shape, bool)> {
        None
    }
    fn interrupt(&self) -> Interrupt<'_> {
        Interrupt::NEVER
    }
    fn resolve_file(&self, props: &Properties, name: &str) -> SceneResult<(PathBuf, String)> {
        let Some((f, loc)) = props.opt_string(name)? else {
            return Err(props.err(format!("missing required parameter \"{name}\"")));
        };
        let p = self.search[0].join(&f);
        if !p.exists() {
            return Err(loc.err(format!("file \"{f}\" not found")));
        }
        self.files.borrow_mut().push(p.clone());
        Ok((p, f))
    }
    fn load_image(&mut self, props: &Properties, _raw: bool) -> SceneResult<(PathBuf, Arc<Image>)> {
        Err(props.err("test context: no images"))
    }
}

impl VolumeContext for TestCx {
    fn build_volume(&mut self, via: &Prop) -> SceneResult<Volume> {
        let i = Self::target(via);
        if self.nodes[i].tag != Tag::Volume {
            return Err(via.loc.err("not a volume"));
        }
        self.volume(i)
    }
}

impl PhaseContext for TestCx {
    fn build_phase(&mut self, via: &Prop) -> SceneResult<Phase> {
        let i = Self::target(via);
        if self.nodes[i].tag != Tag::Phase {
            return Err(via.loc.err("not a phase"));
        }
        self.phase(i)
    }
}
