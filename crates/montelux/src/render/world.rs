//! The world: a `Scene` compiled for rendering. Geometry in the acceleration structure;
//! per shape its front material, its back material (Some only under `twosided`) and its
//! area light; colours converted to linear sRGB as Mitsuba 3's RGB variants do
//! (scene::color); lights chosen by their power, mixed with the uniform choice
//! (light::LightSelection; Mitsuba 3 chooses uniformly by default), the environment
//! (constant or envmap) met by escaped rays.
//!
//! Anything the renderer does not evaluate yet is refused here with a clear
//! "not supported yet" naming the plugin and the shape or emitter using it, never skipped.

use glam::{Vec2, Vec3};

use super::camera::CameraModel;
use super::error::RenderError;
use super::filter::PixelFilter;
use super::light::{Emission, LightContext, LightSelection};
use crate::geometry::frame::Frame;
use crate::geometry::{Accel, Hit, Ray, Shape};
use crate::scene::bsdf::diffuse::Diffuse;
use crate::scene::bsdf::normalmap;
use crate::scene::media::Medium;
use crate::scene::texture::{Color, ConstantTexture, RenderTexture, SurfaceContext};
use crate::scene::{Bsdf, Emitter, Material, MaterialContext, Scene, SceneShape};

/// What is attached to one shape.
#[derive(Clone, Copy, Debug)]
pub struct ShapeInfo {
    pub front: u32,
    /// The material seen from behind (twosided); None: one-sided, black from behind.
    pub back: Option<u32>,
    pub light: Option<u32>,
    /// flip_normals: the shape's normals (and emitting side) are reversed.
    pub flip: bool,
    /// The media behind (interior) and in front of (exterior) the shape's geometric
    /// normal, indices into `World::media`; a shape with either is a medium boundary.
    pub interior: Option<u32>,
    pub exterior: Option<u32>,
}

impl ShapeInfo {
    /// Whether crossing the shape changes the medium.
    #[inline]
    pub fn is_medium_boundary(&self) -> bool {
        self.interior.is_some() || self.exterior.is_some()
    }

    /// The medium a ray leaving the surface along d enters (n: geometric normal, flipped
    /// for flip_normals): the exterior in front of it, the interior behind.
    #[inline]
    pub fn medium_towards(&self, n: Vec3, d: Vec3) -> Option<u32> {
        if n.dot(d) > 0.0 {
            self.exterior
        } else {
            self.interior
        }
    }
}

/// A camera ray's or a path's surface point, ready to shade.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub hit: Hit,
    /// Shading frame on the side the ray came from when the material is two-sided, else on
    /// the shape's front side.
    pub frame: Frame,
    /// Direction towards the previous vertex, in `frame`.
    pub wi: Vec3,
    pub material: u32,
    pub light: Option<u32>,
    /// `frame` is the front frame mirrored (n → −n): the back material of a twosided shape.
    pub mirrored: bool,
}

#[derive(Clone, Debug)]
pub struct World {
    pub accel: Accel,
    /// Per flattened shape id (`Hit.shape`: the scene's shapes, then each instance's).
    pub shapes: Vec<ShapeInfo>,
    /// Per flattened shape id, Mitsuba's 1-based shape index (an instanced shape reports
    /// its instance's).
    pub shape_index: Vec<u32>,
    pub materials: Vec<Material>,
    /// Per material: whether it has a non-Dirac component (`Material::is_smooth`).
    pub smooth: Vec<bool>,
    /// Per material: whether light can pass straight through it (`Bsdf::may_pass`: null,
    /// mask); the volumetric path tracers' shadow rays go on through such surfaces.
    pub passable: Vec<bool>,
    /// Some shape has a passable material.
    pub has_passable: bool,
    pub lights: Vec<Emitter>,
    /// Which light a light sample uses (pmf ∝ power, mixed with uniform).
    pub light_selection: LightSelection,
    /// The environment light (constant or envmap), if any: radiance of escaped rays.
    pub environment: Option<u32>,
    pub textures: Vec<RenderTexture>,
    /// Participating media (volpath and volpathmis; path and direct ignore them).
    pub media: Vec<Medium>,
    /// The medium camera rays start in (the sensor's).
    pub camera_medium: Option<u32>,
    pub camera: CameraModel,
    pub filter: PixelFilter,
    /// The rendered window (the film's crop) in pixels of the full film.
    pub crop: (u32, u32, u32, u32),
    /// Samples per pixel asked for by the scene file.
    pub scene_spp: u32,
    pub scene_seed: u32,
    /// The scene's `<sampler>` type, as the camera samples it draws.
    pub scene_sampler: super::sampler::SamplerType,
    pub scene_integrator: crate::scene::Integrator,
}

/// The material of scene BSDF `i` for the shape `user`, or the error naming the shape and
/// the BSDF at fault ("… (used by shape "x"; defined at file:line)").
fn scene_material(scene: &Scene, i: usize, user: &str) -> Result<Material, RenderError> {
    const MAX_DEPTH: usize = 16;
    if scene.bsdfs[i].height > MAX_DEPTH {
        // the first BSDF (depth first, in the order they were taken) past the limit
        fn deep(scene: &Scene, i: usize, depth: usize) -> Option<usize> {
            if depth > MAX_DEPTH {
                return Some(i);
            }
            scene.bsdfs[i].nested.iter().find_map(|&j| deep(scene, j, depth + 1))
        }
        let at = deep(scene, i, 0).and_then(|j| scene.bsdf_origins.get(j));
        let who = match at {
            Some(o) => format!("{user}; defined at {o}"),
            None => user.to_string(),
        };
        return Err(RenderError::Unsupported(format!("BSDFs nested more than {MAX_DEPTH} deep (used by {who})")));
    }
    scene.bsdfs[i].material.clone().map_err(|u| RenderError::Unsupported(u.message(user)))
}

impl World {
    pub fn new(scene: &Scene) -> Result<World, RenderError> {
        // textures (None: a kind we cannot evaluate; an error only if something uses it)
        let scene_textures: Vec<Option<RenderTexture>> = scene.textures.iter().map(|t| t.texture.clone()).collect();

        // materials, by scene bsdf index (built by their plugins when the scene loaded)
        // Mitsuba 3's defaults for a shape without a BSDF: diffuse 0.5, or black diffuse when
        // the shape is an area emitter (its shape.cpp)
        const DEFAULT_MATERIAL: u32 = 0;
        const DEFAULT_EMITTER_MATERIAL: u32 = 1;
        let mut materials: Vec<Material> = vec![
            Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::splat(0.5)) }),
            Material::Diffuse(Diffuse { reflectance: Color::Constant(Vec3::ZERO) }),
        ];
        let mut leaf_index: Vec<Option<u32>> = vec![None; scene.bsdfs.len()];
        let mut leaf = |i: usize, materials: &mut Vec<Material>, who: &str| -> Result<u32, RenderError> {
            if let Some(m) = leaf_index[i] {
                return Ok(m);
            }
            materials.push(scene_material(scene, i, who)?);
            let k = (materials.len() - 1) as u32;
            leaf_index[i] = Some(k);
            Ok(k)
        };

        let mut shapes = Vec::with_capacity(scene.shapes.len());
        let mut lights = Vec::new();
        let mut geometry: Vec<Shape> = Vec::with_capacity(scene.shapes.len());
        let mut materials_of = |s: &SceneShape, who: &str, materials: &mut Vec<Material>| -> Result<(u32, Option<u32>), RenderError> {
            Ok(match s.bsdf {
                None if s.emitter.is_some() => (DEFAULT_EMITTER_MATERIAL, None),
                None => (DEFAULT_MATERIAL, None),
                // a twosided at the top: a front and a back material (see `ShapeInfo`)
                Some(b) => match (&scene.bsdfs[b].material, scene.bsdfs[b].nested.as_slice()) {
                    (Ok(Material::TwoSided(_)), &[front]) => (leaf(front, materials, who)?, Some(leaf(front, materials, who)?)),
                    (Ok(Material::TwoSided(_)), &[front, back]) => (leaf(front, materials, who)?, Some(leaf(back, materials, who)?)),
                    _ => (leaf(b, materials, who)?, None),
                },
            })
        };
        for (k, s) in scene.shapes.iter().enumerate() {
            let who = match &s.id {
                Some(id) => format!("shape \"{id}\""),
                None => format!("shape {k} ({})", s.kind()),
            };
            let (front, back) = materials_of(s, &who, &mut materials)?;
            let light = match s.emitter {
                None => None,
                Some(e) => {
                    let emitter = &scene.emitters[e];
                    let mut light = emitter.emitter.clone().map_err(|u| RenderError::Unsupported(format!("{} (the emitter of {who})", u.message(&who))))?;
                    light.on_shape(k as u32, &s.shape, s.flip_normals);
                    lights.push(light);
                    Some((lights.len() - 1) as u32)
                }
            };
            let medium = |m: Option<usize>| m.map(|i| i as u32);
            shapes.push(ShapeInfo { front, back, light, flip: s.flip_normals, interior: medium(s.interior), exterior: medium(s.exterior) });
            geometry.push(s.shape.clone());
        }

        // Shape groups (those instanced), built once each; per instance its group's shapes
        // with their own materials (as in Mitsuba), ids flattened after the scene's shapes.
        let mut group_index: Vec<Option<u32>> = vec![None; scene.groups.len()];
        let mut group_geometry: Vec<Vec<Shape>> = Vec::new();
        let mut group_info: Vec<Vec<ShapeInfo>> = Vec::new();
        let mut instances = Vec::with_capacity(scene.instances.len());
        for inst in &scene.instances {
            let g = match group_index.get(inst.group).copied() {
                Some(Some(g)) => g,
                Some(None) => {
                    let group = &scene.groups[inst.group];
                    let mut info = Vec::with_capacity(group.shapes.len());
                    for (k, s) in group.shapes.iter().enumerate() {
                        let who = match (&s.id, &group.id) {
                            (Some(id), _) => format!("shape \"{id}\""),
                            (None, Some(g)) => format!("shape {k} ({}) of shapegroup \"{g}\"", s.kind()),
                            (None, None) => format!("shape {k} ({}) of a shapegroup", s.kind()),
                        };
                        if s.emitter.is_some() {
                            return Err(RenderError::Unsupported(format!("an area emitter on {who} inside a shapegroup")));
                        }
                        let (front, back) = materials_of(s, &who, &mut materials)?;
                        let medium = |m: Option<usize>| m.map(|i| i as u32);
                        info.push(ShapeInfo { front, back, light: None, flip: s.flip_normals, interior: medium(s.interior), exterior: medium(s.exterior) });
                    }
                    group_geometry.push(group.shapes.iter().map(|s| s.shape.clone()).collect());
                    group_info.push(info);
                    let g = (group_info.len() - 1) as u32;
                    group_index[inst.group] = Some(g);
                    g
                }
                None => return Err(RenderError::Unsupported(format!("an instance of shapegroup {} of {}", inst.group, scene.groups.len()))),
            };
            instances.push((g, inst.to_world));
        }
        // Mitsuba's shape index (1-based, the `aov` integrator's shape_index): shapes and
        // instances in the order they were declared; an instance's shapes report its index.
        let mut shape_index: Vec<u32> = Vec::with_capacity(shapes.len());
        let mut before = scene.instances.iter().map(|i| i.shapes_before).peekable();
        let mut taken = 0u32;
        for k in 0..shapes.len() {
            while before.next_if(|&b| b <= k).is_some() {
                taken += 1;
            }
            shape_index.push(k as u32 + taken + 1);
        }
        for (j, inst) in scene.instances.iter().enumerate() {
            let (g, _) = instances[j];
            shape_index.extend(std::iter::repeat_n((inst.shapes_before + j + 1) as u32, group_info[g as usize].len()));
            shapes.extend_from_slice(&group_info[g as usize]);
        }

        let mut environment = None;
        for (k, e) in scene.emitters.iter().enumerate().filter(|(_, e)| !e.on_surface) {
            let light = e.emitter.clone().map_err(|u| RenderError::Unsupported(u.message(&format!("emitter {k} ({})", e.kind))))?;
            if light.is_environment() {
                if environment.is_some() {
                    return Err(RenderError::Unsupported("more than one environment emitter".into()));
                }
                environment = Some(lights.len() as u32);
            }
            lights.push(light);
        }

        let mut media = Vec::with_capacity(scene.media.len());
        for (k, m) in scene.media.iter().enumerate() {
            let who = match &m.id {
                Some(id) => format!("medium \"{id}\""),
                None => format!("medium {k} ({})", m.kind),
            };
            media.push(m.medium.clone().map_err(|u| RenderError::Unsupported(u.message(&who)))?);
        }

        let textures: Vec<RenderTexture> = scene_textures.into_iter().map(|t| t.unwrap_or(ConstantTexture::shared(Vec3::ZERO))).collect();
        let accel = Accel::build_instanced(geometry, group_geometry, instances);
        let light_selection = LightSelection::by_power(&lights, &LightContext { shapes: accel.shapes(), textures: &textures }, &accel.bounds());
        let film = &scene.sensor.film;
        let crop = (film.crop_offset_x, film.crop_offset_y, film.crop_width.max(1), film.crop_height.max(1));
        let smooth = materials.iter().map(Material::is_smooth).collect();
        let passable: Vec<bool> = materials.iter().map(Material::may_pass).collect();
        let has_passable = shapes.iter().any(|s| [Some(s.front), s.back].into_iter().flatten().any(|m| passable[m as usize]));
        Ok(World {
            accel,
            shapes,
            shape_index,
            materials,
            smooth,
            passable,
            has_passable,
            lights,
            light_selection,
            environment,
            textures,
            media,
            camera_medium: scene.sensor_medium.map(|i| i as u32),
            camera: CameraModel::new(&scene.sensor.camera, film),
            filter: PixelFilter::new(film.rfilter, crop.2, crop.3),
            crop,
            scene_spp: scene.sensor.sampler.sample_count,
            scene_seed: scene.sensor.sampler.seed,
            scene_sampler: super::sampler::SamplerType::from_scene(scene.sensor.sampler.kind),
            scene_integrator: scene.integrator.clone(),
        })
    }

    #[inline]
    pub fn geometry(&self) -> &[Shape] {
        self.accel.shapes()
    }

    /// What the lights read of the world (shapes, textures).
    #[inline]
    pub fn light_context(&self) -> LightContext<'_> {
        LightContext { shapes: self.accel.shapes(), textures: &self.textures }
    }

    /// Probability of choosing light `i` for a light sample.
    #[inline]
    pub fn light_pmf(&self, i: u32) -> f32 {
        self.light_selection.pmf(i as usize)
    }

    /// A light for a light sample from one uniform: (index, its pmf); None without lights.
    #[inline]
    pub fn sample_light(&self, u: f32) -> Option<(usize, f32)> {
        self.light_selection.sample(u)
    }

    /// Density (solid angle at x, selection pmf included) with which a light sample from x
    /// produces the direction towards the surface point of `it` on area light `light`.
    #[inline]
    pub fn light_pdf(&self, light: u32, x: Vec3, it: &Interaction) -> f32 {
        self.light_pmf(light) * self.lights[light as usize].pdf(&self.light_context(), x, it.hit.p, it.hit.n_geo)
    }

    /// Radiance of the environment arriving along −d (rays of direction d that escape).
    #[inline]
    pub fn environment_radiance(&self, d: Vec3) -> Vec3 {
        match self.environment {
            Some(e) => self.lights[e as usize].eval_direction(d.normalize_or_zero()),
            None => Vec3::ZERO,
        }
    }

    /// Density (solid angle, selection pmf included) with which a light sample produces
    /// the escaped direction d from the environment; 0 without one.
    #[inline]
    pub fn environment_pdf(&self, d: Vec3) -> f32 {
        match self.environment {
            Some(e) => self.light_pmf(e) * self.lights[e as usize].pdf_direction(d.normalize_or_zero()),
            None => 0.0,
        }
    }

    /// The nearest surface along the ray, prepared for shading.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Interaction> {
        Some(self.interaction(self.accel.intersect(ray)?, ray.d))
    }

    /// The surface of `hit`, met along the direction d, prepared for shading: normals
    /// flipped for flip_normals, the shading frame, and a twosided shape's back material
    /// where d meets its back.
    #[inline]
    pub fn interaction(&self, mut hit: Hit, d: Vec3) -> Interaction {
        let info = self.shapes[hit.shape as usize];
        if info.flip {
            hit.n_geo = -hit.n_geo;
            hit.n_shading = -hit.n_shading;
        }
        let d = d.normalize();
        let mut frame = normalmap::shading_frame(hit.n_shading, hit.dp_du);
        let mut wi = frame.to_local(-d);
        let mut material = info.front;
        let mut mirrored = false;
        if wi.z < 0.0 {
            if let Some(back) = info.back {
                // twosided: the back material sees the front frame mirrored (wi.z, wo.z flipped)
                frame = Frame { s: frame.s, t: frame.t, n: -frame.n };
                wi.z = -wi.z;
                material = back;
                mirrored = true;
            }
        }
        Interaction { hit, frame, wi, material, light: info.light, mirrored }
    }

    /// The nearest surface along the ray that is not an area emitter, and the ray that
    /// found it (from behind the last emitter passed): what a camera ray sees of a scene
    /// whose emitters are hidden (Mitsuba's `skip_area_emitters`).
    pub fn intersect_past_emitters(&self, ray: &Ray) -> (Option<Interaction>, Ray) {
        let mut ray = *ray;
        let mut found = self.intersect(&ray);
        for _ in 0..1024 {
            match &found {
                Some(it) if it.light.is_some() => {
                    ray = it.hit.spawn_ray(ray.d);
                    found = self.intersect(&ray);
                }
                _ => break,
            }
        }
        (found, ray)
    }

    /// Whether shape `shape`, met by a ray along d at a point of (unflipped) geometric normal
    /// n, shows a passable material on that side (as `intersect` chooses the side).
    #[inline]
    pub fn may_pass_seen_from(&self, shape: u32, n: Vec3, d: Vec3) -> bool {
        let info = self.shapes[shape as usize];
        let n = if info.flip { -n } else { n };
        let material = match info.back {
            Some(back) if n.dot(d) > 0.0 => back,
            _ => info.front,
        };
        self.passable[material as usize]
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.accel.occluded(ray)
    }

    /// Radiance emitted by the surface of `it` towards the previous vertex (area lights).
    #[inline]
    pub fn emitted(&self, it: &Interaction) -> Vec3 {
        match it.light.map(|i| &self.lights[i as usize]) {
            // normals are already flipped for flip_normals shapes
            Some(light) => light.emitted(&self.light_context(), it.hit.uv, it.hit.n_shading, it.frame.to_world(it.wi)),
            None => Vec3::ZERO,
        }
    }

    #[inline]
    pub fn surface_context(&self, it: &Interaction) -> SurfaceContext<'_> {
        let mesh = match self.accel.shape(it.hit.shape) {
            Some(Shape::Mesh(m)) => Some(m.mesh()),
            _ => None,
        };
        SurfaceContext { uv: it.hit.uv, textures: &self.textures, mesh, prim: it.hit.prim, bary: it.hit.bary }
    }

    /// What the material dispatch needs at the interaction (the unperturbed front frame for
    /// bump maps, the surface derivatives).
    #[inline]
    pub fn material_context(&self, it: &Interaction) -> MaterialContext<'_> {
        let front = if it.mirrored { Frame { s: it.frame.s, t: it.frame.t, n: -it.frame.n } } else { it.frame };
        MaterialContext { surface: self.surface_context(it), front, n_geo: it.hit.n_geo, dp_du: it.hit.dp_du, dp_dv: it.hit.dp_dv }
    }

    /// Width and height of the rendered window.
    pub fn size(&self) -> (u32, u32) {
        (self.crop.2, self.crop.3)
    }

    /// Full-film position (pixels) of a position (x, y) in the rendered window.
    #[inline]
    pub fn film_position(&self, x: f32, y: f32) -> Vec2 {
        Vec2::new(self.crop.0 as f32 + x, self.crop.1 as f32 + y)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use glam::Vec3;

    use super::*;
    use crate::render::{render, Method, RenderOptions};
    use crate::scene::load_string;

    /// A group (cube mesh, disk, sphere: three BSDFs) placed by `instances` (each a list of
    /// transform operations), as shapegroup + instances or flattened into plain shapes whose
    /// to_world is the shape's operations followed by the instance's.
    fn scene_xml(instances: &[&str], flattened: bool) -> String {
        let members = [
            (
                r#"<shape type="cube">"#,
                r#"<scale value="0.3"/><translate value="-0.5, 0.3, 0"/>"#,
                r#"<bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.35, 0.1"/></bsdf>"#,
            ),
            (
                r#"<shape type="disk">"#,
                r#"<scale value="0.3"/><rotate y="1" angle="30"/><translate value="0, 0.5, -0.6"/>"#,
                r#"<bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.1, 0.5, 0.2"/></bsdf>"#,
            ),
            (
                r#"<shape type="sphere">"#,
                r#"<scale value="0.35"/><translate value="0.4, 0.35, 0"/>"#,
                r#"<bsdf type="conductor"><string name="material" value="Au"/></bsdf>"#,
            ),
        ];
        let mut s = String::from(
            r#"<scene version="3.0.0"><integrator type="path"><integer name="max_depth" value="3"/></integrator>
            <sensor type="perspective"><float name="fov" value="45"/><transform name="to_world"><lookat origin="0, 3.2, 6" target="0, 0.5, 0" up="0, 1, 0"/></transform>
            <film type="hdrfilm"><integer name="width" value="24"/><integer name="height" value="24"/><rfilter type="box"/></film></sensor>
            <emitter type="constant"><rgb name="radiance" value="0.4"/></emitter>
            <shape type="rectangle"><transform name="to_world"><scale value="5, 5, 1"/><rotate x="1" angle="-90"/></transform></shape>"#,
        );
        if flattened {
            for inst in instances {
                for (open, ops, bsdf) in members {
                    s += &format!(r#"{open}<transform name="to_world">{ops}{inst}</transform>{bsdf}</shape>"#);
                }
            }
        } else {
            s += r#"<shape type="shapegroup" id="g">"#;
            for (open, ops, bsdf) in members {
                s += &format!(r#"{open}<transform name="to_world">{ops}</transform>{bsdf}</shape>"#);
            }
            s += "</shape>";
            for inst in instances {
                s += &format!(r#"<shape type="instance"><ref id="g"/><transform name="to_world">{inst}</transform></shape>"#);
            }
        }
        s + "</scene>"
    }

    const PLACES: [&str; 4] = [
        r#"<translate value="-1.6, 0, 0.6"/>"#,
        r#"<scale value="1.3"/><rotate y="1" angle="50"/><translate value="1.4, 0, 0.5"/>"#,
        r#"<scale value="0.8"/><rotate y="1" angle="-35"/><rotate x="1" angle="12"/><translate value="0, 0.05, -1.2"/>"#,
        r#"<rotate z="1" angle="20"/><translate value="0.1, 0.15, 1.5"/>"#,
    ];

    fn world_of(xml: &str) -> (Scene, World) {
        let scene = load_string(xml, Path::new("."), &[]).unwrap_or_else(|e| panic!("{e}"));
        let w = World::new(&scene).unwrap_or_else(|e| panic!("{e}"));
        (scene, w)
    }

    #[test]
    fn render_world_instances_hit_and_shade_as_the_flattened_scene() {
        let (si, wi) = world_of(&scene_xml(&PLACES, false));
        let (_, wf) = world_of(&scene_xml(&PLACES, true));
        assert_eq!((si.shapes.len(), si.instances.len(), wi.shapes.len()), (1, 4, wf.shapes.len()));
        assert_eq!(wi.accel.stats().groups, 1);
        // Mitsuba's shape index: the floor 1, the instances 2…5 (all of an instance's shapes)
        assert_eq!(wi.shape_index, [1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5, 5, 5]);
        // every camera-like ray: the same shape, material and distance
        let o = Vec3::new(0.0, 3.2, 6.0);
        let mut hits = 0;
        for i in 0..200 {
            for j in 0..200 {
                let target = Vec3::new(-3.0 + 6.0 * i as f32 / 199.0, -0.2 + 2.0 * j as f32 / 199.0, -2.0 + 4.0 * ((i * 7 + j * 3) % 200) as f32 / 199.0);
                let ray = Ray::new(o, target - o);
                match (wi.intersect(&ray), wf.intersect(&ray)) {
                    (None, None) => {}
                    (Some(a), Some(b)) => {
                        assert_eq!((a.hit.shape, a.light), (b.hit.shape, b.light), "ray to {target}");
                        // (the flattened copies each have their own BSDF: compared by value)
                        assert_eq!(wi.materials[a.material as usize], wf.materials[b.material as usize], "ray to {target}");
                        assert!((a.hit.t - b.hit.t).abs() <= 1e-5 * b.hit.t, "ray to {target}: t {} vs {}", a.hit.t, b.hit.t);
                        assert!((a.frame.n - b.frame.n).length() < 1e-3, "ray to {target}");
                        hits += 1;
                    }
                    (a, b) => panic!("ray to {target}: {:?} vs {:?}", a.map(|h| h.hit.shape), b.map(|h| h.hit.shape)),
                }
            }
        }
        assert!(hits > 20_000, "{hits}");
        // path-traced images agree within their error bars (same seed)
        let run = |w: &World, s: &Scene| {
            let o = RenderOptions::new(Method::from_scene(&s.integrator).unwrap(), 64);
            let out = render(w, &o, &mut |_| true).unwrap();
            (out.film.mean_rgb(), out.film.stderr_rgb())
        };
        let (sf, _) = world_of(&scene_xml(&PLACES, true));
        let (a, b) = (run(&wi, &si), run(&wf, &sf));
        let mut zmax = 0.0f32;
        for k in 0..a.0.len() {
            let s = (a.1[k] * a.1[k] + b.1[k] * b.1[k]).sqrt();
            let z = (a.0[k] - b.0[k]).abs() / s.max(1e-6);
            zmax = zmax.max(z);
        }
        assert!(zmax < 4.5, "max |z| {zmax}");
    }

    #[test]
    fn render_world_instance_refusals() {
        // an instance's shape with an unevaluable BSDF is named; an unreferenced group is not built
        let xml = r#"<scene version="3.0.0"><shape type="shapegroup" id="g"><shape type="sphere" id="odd"><bsdf type="roughplastic"><texture name="alpha" type="checkerboard"/></bsdf></shape></shape></scene>"#;
        match load_string(xml, Path::new("."), &[]) {
            Ok(scene) => {
                assert!(World::new(&scene).is_ok(), "an uninstanced group is not built");
                let with = xml.replace("</scene>", r#"<shape type="instance"><ref id="g"/></shape></scene>"#);
                let scene = load_string(&with, Path::new("."), &[]).unwrap();
                let e = World::new(&scene).unwrap_err().to_string();
                assert!(e.contains("odd"), "{e}");
            }
            Err(e) => assert!(e.to_string().contains("alpha"), "{e}"),
        }
    }
}
