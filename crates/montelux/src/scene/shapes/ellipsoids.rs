//! `ellipsoids`: anisotropic ellipsoids read from a PLY point table (Mitsuba 3's
//! `EllipsoidsData`), intersected analytically (geometry/ellipsoid.rs: back faces culled, so
//! a ray starting inside an ellipsoid passes through it, as in Mitsuba). `ellipsoidsmesh.rs`
//! reads the same data.
//!
//! The PLY's first element must hold, in order, `x y z nx ny nz`, any extra properties,
//! then `scale_0 scale_1 scale_2 rot_0 rot_1 rot_2 rot_3` (Mitsuba's check). Per record:
//! centre c = to_world · (x, y, z); scales s = max(exp(scale_k), 10⁻⁶) · `scale_factor` ·
//! σ̄ (σ̄ the mean of the diagonal of S in the polar decomposition to_world's linear part =
//! Q·S, Mitsuba's `transform_decompose`); rotation q = Q · (rot_1, rot_2, rot_3; rot_0)
//! (x, y, z; w), normalised; the ellipsoid is c + R(q)·diag(s·e)·u, |u| ≤ 1, with e the
//! extent. With `extent_adaptive_clamping` and a 3D-Gaussian file (property 6 is `f_dc_0`,
//! the 8th from the end `opacity`): e = `extent` · √(2 ln(α/0.01))/3, α = sigmoid(opacity)
//! clipped to [10⁻⁸, 1 − 10⁻⁸] (α < 0.01 gives no ellipsoid, as Mitsuba's NaN extent);
//! otherwise e = `extent`. Other files have no opacities: adaptive clamping is then off, as
//! Mitsuba turns it off (with a warning).
//!
//! The extra per-ellipsoid attributes (opacities, spherical-harmonics coefficients and
//! other named columns) serve Mitsuba's volumetric-primitive integrators, which are not
//! part of Mitsuba 3 itself; no RGB surface plugin reads them (its `mesh_attribute` texture
//! takes only `vertex_*` / `face_*` names), so they are read past and unused.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the PLY file |
//! | `scale_factor` | float | 1 | multiplies every scale |
//! | `extent` | float | 3 | multiplies every scale (the support of a Gaussian, in σ) |
//! | `extent_adaptive_clamping` | boolean | false | opacity-dependent extent (above) |
//! | `data`, `centers`, `scales`, `quaternions`, other tensors | tensor | — | Mitsuba's Python-only inputs: refused (no tensors in XML) |
//!
//! No area emitter: Mitsuba's `ellipsoids` has no surface area and samples no positions
//! (the reader refuses one).

use std::sync::Arc;

use glam::{DMat3, DQuat, Vec3};

use crate::geometry::ellipsoid::{Ellipsoid, Ellipsoids, ShellKind};
use crate::geometry::{Shape, Transform};
use crate::input::excerpt;
use crate::scene::error::SceneResult;
use crate::scene::meshes::ply::read_ply_table;
use crate::scene::properties::{BuildContext, Properties};

/// Mitsuba's `transform_decompose` of a linear map A = Q·S (polar): Q (a rotation) by 25
/// steps of Q ← ½(Q + Q⁻ᵀ), and the mean of S's diagonal (S = Qᵀ A).
fn polar(a: DMat3) -> (DMat3, f64) {
    let mut q = a;
    for _ in 0..25 {
        q = 0.5 * (q + q.inverse().transpose());
    }
    let s = q.transpose() * a;
    (q, (s.x_axis.x + s.y_axis.y + s.z_axis.z) / 3.0)
}

/// The ellipsoids of the `filename` PLY under `to_world` (parameters in the header); `what`
/// names the plugin in errors.
pub(crate) fn load(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform, what: &str) -> SceneResult<Vec<Ellipsoid>> {
    for name in ["data", "centers", "scales", "quaternions"] {
        if let Some(p) = props.get(name) {
            return Err(p
                .loc
                .err(format!("{what}: {name:?} is a tensor that Mitsuba takes only from Python; give the ellipsoids in a PLY file with \"filename\"")));
        }
    }
    let scale_factor = props.float("scale_factor", 1.0)? as f64;
    let extent = props.float("extent", 3.0)? as f64;
    let adaptive = props.bool("extent_adaptive_clamping", false)?;
    for (name, v) in [("scale_factor", scale_factor), ("extent", extent)] {
        if !v.is_finite() {
            let loc = props.get(name).map_or(props.loc, |p| &p.loc);
            return Err(loc.err(format!("{what}: {name} must be finite, got {v}")));
        }
    }
    if !props.has("filename") {
        return Err(props.err(format!("{what}: missing required parameter \"filename\" (a PLY file of ellipsoids)")));
    }
    let (path, name) = cx.resolve_file(props, "filename")?;
    let file_loc = props.get("filename").map(|p| p.loc.clone()).unwrap_or_else(|| props.loc.clone());
    let fail = |msg: String| file_loc.err(format!("{what} filename {} ({}): {msg}", excerpt(&name), path.display()));
    let table = read_ply_table(&path, cx.interrupt()).map_err(|e| if e.is_interrupted() { e } else { fail(e.to_string()) })?;

    let names = &table.names;
    let n = names.len();
    let head = ["x", "y", "z", "nx", "ny", "nz"];
    let tail = ["scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"];
    let ok = n >= head.len() + tail.len() && names[..6].iter().zip(head).all(|(a, b)| a == b) && names[n - 7..].iter().zip(tail).all(|(a, b)| a == b);
    if !ok {
        return Err(fail(format!(
            "invalid structure: the first element ({}) must hold x y z nx ny nz, extra properties, then scale_0 scale_1 scale_2 rot_0 rot_1 rot_2 rot_3 (it holds {})",
            excerpt(&table.element),
            names.iter().map(|s| excerpt(s).to_string()).collect::<Vec<_>>().join(" ")
        )));
    }
    let is_3dg = names[6] == "f_dc_0" && names[n - 8] == "opacity";
    let adaptive = adaptive && is_3dg;

    let m = to_world.matrix.as_dmat4();
    let lin = DMat3::from_mat4(m);
    if !(lin.determinant() > 0.0) {
        let loc = props.all().iter().find(|p| p.name == "to_world").map_or(props.loc, |p| &p.loc);
        return Err(loc.err(format!("{what}: to_world must be invertible and keep handedness (a rotation of the ellipsoids cannot mirror them)")));
    }
    let (q_world, s_world) = polar(lin);
    let q_world = DQuat::from_mat3(&q_world).normalize();

    let mut out = Vec::with_capacity(table.rows);
    for row in table.values.chunks_exact(n) {
        let f = |k: usize| row[k] as f64;
        let center = to_world.point(Vec3::new(row[0], row[1], row[2]));
        let scale = [n - 7, n - 6, n - 5].map(|k| f(k).exp().max(1e-6) * scale_factor * s_world);
        let q = (q_world * DQuat::from_xyzw(f(n - 3), f(n - 2), f(n - 1), f(n - 4))).normalize();
        let e = if adaptive {
            let alpha = (1.0 / (1.0 + (-f(n - 8)).exp())).clamp(1e-8, 1.0 - 1e-8);
            (2.0 * (alpha / 0.01).ln()).sqrt() * extent / 3.0
        } else {
            extent
        };
        let mat = DMat3::from_quat(q) * DMat3::from_diagonal(glam::DVec3::from_array(scale) * e);
        out.push(Ellipsoid { center, m: mat.as_mat3() });
    }
    Ok(out)
}

/// Build the shape, naming the file in errors.
pub(crate) fn build(props: &Properties, items: Vec<Ellipsoid>, kind: ShellKind, what: &str) -> SceneResult<Shape> {
    if items.is_empty() {
        return Err(props.err(format!("{what}: the file holds no ellipsoid")));
    }
    let e = Ellipsoids::new(items, kind).map_err(|m| props.err(format!("{what}: {m}")))?;
    Ok(Shape::Ellipsoids(Arc::new(e)))
}

/// The `ellipsoids` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let items = load(props, cx, to_world, "ellipsoids")?;
    build(props, items, ShellKind::Analytic, "ellipsoids")
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::geometry::{Ray, Shape};
    use crate::scene::load_string;

    fn load(dir: &Path, body: &str) -> Result<crate::scene::Scene, String> {
        load_string(&format!("<scene version=\"3.0.0\">\n{body}\n</scene>"), dir, &[]).map_err(|e| e.to_string())
    }

    /// A binary PLY of `rows` with the given property names (all float).
    fn ply(names: &[&str], rows: &[Vec<f32>]) -> Vec<u8> {
        let mut out = format!("ply\nformat binary_little_endian 1.0\nelement vertex {}\n", rows.len());
        for n in names {
            out += &format!("property float {n}\n");
        }
        out += "end_header\n";
        let mut out = out.into_bytes();
        for r in rows {
            for v in r {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    const NAMES: [&str; 17] =
        ["x", "y", "z", "nx", "ny", "nz", "f_dc_0", "f_dc_1", "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2", "rot_0", "rot_1", "rot_2", "rot_3"];

    #[test]
    fn ellipsoids_plugin_reads_the_ply_as_mitsuba() {
        let dir = tempfile::tempdir().unwrap();
        // two ellipsoids: log-scales ln 0.5, w-first quaternion of a 90° turn about z; the
        // second's opacity sigmoid(−6) < 0.01 (dropped by adaptive clamping)
        let (ln, h) = (0.5f32.ln(), std::f32::consts::FRAC_1_SQRT_2);
        let rows = vec![
            vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3, 2.0, ln, 2.0 * ln, ln, h, 0.0, 0.0, h],
            vec![-3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3, -6.0, ln, ln, ln, 1.0, 0.0, 0.0, 0.0],
        ];
        std::fs::write(dir.path().join("e.ply"), ply(&NAMES, &rows)).unwrap();
        let s = load(
            dir.path(),
            r#"<shape type="ellipsoids"><string name="filename" value="e.ply"/><float name="extent" value="2"/><float name="scale_factor" value="1.5"/>
               <transform name="to_world"><scale value="2"/></transform></shape>"#,
        )
        .unwrap();
        let Shape::Ellipsoids(e) = &s.shapes[0].shape else { panic!() };
        assert_eq!(e.count(), 2);
        // centre (2, 0, 0); scales (0.5, 0.25, 0.5) · 1.5 · 2 (to_world) · 2 (extent) = (3, 1.5, 3),
        // rotated 90° about z: the x half-axis becomes y
        let accel = crate::geometry::Accel::build(vec![s.shapes[0].shape.clone()]);
        let hit = accel.intersect(&Ray::new(glam::Vec3::new(2.0, 10.0, 0.0), -glam::Vec3::Y)).unwrap();
        assert!((hit.t - 7.0).abs() < 1e-4, "{}", hit.t);
        let hit = accel.intersect(&Ray::new(glam::Vec3::new(12.0, 0.0, 0.0), -glam::Vec3::X)).unwrap();
        assert!((hit.t - 8.5).abs() < 1e-4, "{}", hit.t);
        // adaptive clamping: the first's extent is 2·√(2 ln(σ(2)/0.01))/3, the second is gone
        let s = load(
            dir.path(),
            r#"<shape type="ellipsoidsmesh"><string name="filename" value="e.ply"/><float name="extent" value="2"/><boolean name="extent_adaptive_clamping" value="true"/></shape>"#,
        )
        .unwrap();
        let accel = crate::geometry::Accel::build(vec![s.shapes[0].shape.clone()]);
        assert!(accel.intersect(&Ray::new(glam::Vec3::new(-3.0, 10.0, 0.0), -glam::Vec3::Y)).is_none());
        let ext = 2.0 * (2.0 * ((1.0 / (1.0 + (-2.0f64).exp())) / 0.01).ln()).sqrt() / 3.0;
        let Shape::Ellipsoids(e) = &s.shapes[0].shape else { panic!() };
        let half_y = (e.items()[0].m * glam::Vec3::X).length() as f64; // the x scale, 0.5·ext
        assert!((half_y - 0.5 * ext).abs() < 1e-5, "{half_y} vs {}", 0.5 * ext);
    }

    #[test]
    fn ellipsoids_plugin_refuses_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let mut row = vec![0.0f32; 17];
        row[13] = 1.0; // rot_0 = w: the identity rotation (an all-zero quaternion is no rotation at all)
        std::fs::write(dir.path().join("ok.ply"), ply(&NAMES, std::slice::from_ref(&row))).unwrap();
        let mut names = NAMES;
        names[13] = "rot_w";
        std::fs::write(dir.path().join("bad.ply"), ply(&names, std::slice::from_ref(&row))).unwrap();
        let mut short = ply(&NAMES, &[row.clone(), row.clone()]);
        short.truncate(short.len() - 40);
        std::fs::write(dir.path().join("short.ply"), short).unwrap();
        for (body, want) in [
            (r#"<shape type="ellipsoids"><string name="filename" value="bad.ply"/></shape>"#, "invalid structure"),
            (r#"<shape type="ellipsoids"><string name="filename" value="short.ply"/></shape>"#, "short.ply"),
            (r#"<shape type="ellipsoids"><string name="filename" value="nope.ply"/></shape>"#, "nope.ply"),
            (r#"<shape type="ellipsoids"/>"#, "\"filename\""),
            (r#"<shape type="ellipsoids"><string name="filename" value="ok.ply"/><float name="centers" value="1"/></shape>"#, "\"centers\""),
            (r#"<shape type="ellipsoids"><string name="filename" value="ok.ply"/><emitter type="area"/></shape>"#, "area emitter"),
            (r#"<shape type="ellipsoidsmesh"><string name="filename" value="ok.ply"/><string name="shell" value="uv_sphere"/></shape>"#, "uv_sphere"),
            (r#"<shape type="ellipsoidsmesh"><string name="filename" value="ok.ply"/><string name="shell" value="cone"/></shape>"#, "cone"),
            (
                r#"<shape type="ellipsoids"><string name="filename" value="ok.ply"/><transform name="to_world"><scale x="-1"/></transform></shape>"#,
                "handedness",
            ),
        ] {
            let e = load(dir.path(), body).unwrap_err();
            assert!(e.contains(want) && e.contains(":2"), "{body}: {e}");
        }
    }
}
