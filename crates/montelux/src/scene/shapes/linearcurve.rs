//! `linearcurve`: round linear curves (hair, fibres) read from a text file, as Mitsuba 3's
//! plugin (geometry/linearcurve.rs: swept spheres along each segment, round joints and ends,
//! back faces culled).
//!
//! The file (Mitsuba's format): one control point a line, `x y z r` (position, then radius),
//! whitespace-separated; a blank line (or one of only spaces, tabs, CRs) ends a curve, the
//! next point starts another. Each curve needs at least two points. Lines are split at `\n`
//! and may hold at most 1024 characters; a line that is not four finite numbers is an error
//! naming the file and the line (Mitsuba ignores anything after the fourth number; here a
//! fifth field is refused, so that a mistyped file is not read silently wrong), and so is a
//! negative radius. Positions are moved by `to_world`; the radii are not (Mitsuba: "the
//! control points' radii are invariant to this transformation").
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the curve file |
//!
//! A curve cannot carry an area emitter or a sensor (Mitsuba has no point sampling on curves).

use std::path::Path;

use glam::{Vec3, Vec4};

use crate::geometry::{LinearCurve, Shape, Transform};
use crate::input::bounded::MAX_MESH_BYTES;
use crate::input::{excerpt, read_bounded};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::properties::{BuildContext, Properties};

/// Control points (x, y, z, r) and each curve's (first point, point count).
pub type Curves = (Vec<Vec4>, Vec<(u32, u32)>);

/// Mitsuba's line buffer: longer lines are an error.
const MAX_LINE: usize = 1024;

/// Control points (x, y, z, r) as written and each curve's (first point, count), from the
/// text of a curve file; `min_points` per curve, `what` names the shape in messages.
pub fn parse_curves(text: &str, min_points: usize, what: &str) -> SceneResult<Curves> {
    let mut points: Vec<Vec4> = Vec::new();
    let mut curves: Vec<(u32, u32)> = Vec::new();
    let mut start: Option<(usize, usize)> = None; // (first point, its line)
    let finish = |start: &mut Option<(usize, usize)>, points: &Vec<Vec4>, curves: &mut Vec<(u32, u32)>| -> SceneResult<()> {
        if let Some((first, line)) = start.take() {
            let count = points.len() - first;
            if count < min_points {
                return Err(
                    SceneError::new(format!("{what} curves need at least {min_points} control points; the curve starting here has {count}")).at_line(line)
                );
            }
            let (Ok(first), Ok(count)) = (u32::try_from(first), u32::try_from(count)) else {
                return Err(SceneError::new("too many control points").at_line(line));
            };
            curves.push((first, count));
        }
        Ok(())
    };
    for (i, raw) in text.split('\n').enumerate() {
        let line = i + 1;
        if raw.len() > MAX_LINE {
            return Err(SceneError::new(format!("line of {} characters (at most {MAX_LINE})", raw.len())).at_line(line));
        }
        let body = raw.trim_matches(|c| c == ' ' || c == '\t' || c == '\r');
        if body.is_empty() {
            finish(&mut start, &points, &mut curves)?;
            continue;
        }
        let mut v = [0f32; 4];
        let mut fields = body.split_ascii_whitespace();
        for (k, slot) in v.iter_mut().enumerate() {
            let Some(tok) = fields.next() else {
                return Err(SceneError::new(format!("expected \"x y z radius\", got {} ({k} numbers)", excerpt(body))).at_line(line));
            };
            *slot = tok.parse::<f32>().map_err(|_| SceneError::new(format!("not a number: {} in {}", excerpt(tok), excerpt(body))).at_line(line))?;
            if !slot.is_finite() {
                let which = if k < 3 { "position" } else { "radius" };
                return Err(SceneError::new(format!("control point has a non-finite {which}: {}", excerpt(body))).at_line(line));
            }
        }
        if let Some(extra) = fields.next() {
            return Err(SceneError::new(format!("unexpected {} after \"x y z radius\" in {}", excerpt(extra), excerpt(body))).at_line(line));
        }
        if v[3] < 0.0 {
            return Err(SceneError::new(format!("negative radius {} in {}", v[3], excerpt(body))).at_line(line));
        }
        if start.is_none() {
            start = Some((points.len(), line));
        }
        points.push(Vec4::from(v));
    }
    finish(&mut start, &points, &mut curves)?;
    if points.is_empty() {
        return Err(SceneError::new(format!("empty {what} file: no control points were read")));
    }
    Ok((points, curves))
}

/// Read a curve file (a regular file of at most `MAX_MESH_BYTES`), positions moved by `to_world`.
pub fn read_curves(path: &Path, to_world: &Transform, min_points: usize, what: &str) -> SceneResult<Curves> {
    let bytes = read_bounded(path, MAX_MESH_BYTES).map_err(|e| SceneError::io(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        SceneError::new("the file is not UTF-8 text").at_line(line).in_file(path)
    })?;
    let (mut points, curves) = parse_curves(text, min_points, what).map_err(|e| e.in_file(path))?;
    for p in &mut points {
        let q: Vec3 = to_world.point(p.truncate());
        if !q.is_finite() {
            return Err(SceneError::new(format!("control point {} is not finite under to_world", p.truncate())).in_file(path));
        }
        *p = q.extend(p.w);
    }
    Ok((points, curves))
}

/// The `linearcurve` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let (points, curves) = read_curves(&path, to_world, 2, "linear")?;
    LinearCurve::new(points, &curves).map(Shape::LinearCurve).map_err(|m| SceneError::new(m).in_file(&path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linearcurve_file_format_and_errors() {
        let (p, c) = parse_curves("-1 0.1 0.1 0.5\n 1 1.4 1.2 0.5\n\n-1 5 2.2 1\n-2.3 4 2.3 2\n\t\r\n4 1 2.2 5\n4 0 2.3 6\n", 2, "linear").unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(c, vec![(0, 2), (2, 2), (4, 2)]);
        assert_eq!(p[3], Vec4::new(-2.3, 4.0, 2.3, 2.0));
        // several blank lines are one separator; CRLF files read
        let (_, c) = parse_curves("0 0 0 1\r\n1 0 0 1\r\n\r\n\r\n2 0 0 1\r\n3 0 0 1\r\n4 0 0 1", 2, "linear").unwrap();
        assert_eq!(c, vec![(0, 2), (2, 3)]);
        let err = |text: &str| parse_curves(text, 2, "linear").unwrap_err().to_string();
        assert!(err("0 0 0 1\n1 0 0 1\n\n5 5 5 1\n").contains("line 4"), "{}", err("0 0 0 1\n1 0 0 1\n\n5 5 5 1\n"));
        assert!(err("0 0 0 1\n1 0 0 1\n\n5 5 5 1\n").contains("at least 2"));
        let e = err("0 0 0 1\n1 0 x 1\n");
        assert!(e.contains("line 2") && e.contains("not a number"), "{e}");
        let e = err("0 0 0 1\n1 0 0\n");
        assert!(e.contains("line 2") && e.contains("3 numbers"), "{e}");
        let e = err("0 0 0 1\n1 0 0 1 7\n");
        assert!(e.contains("line 2") && e.contains("unexpected"), "{e}");
        let e = err("0 0 0 1\n1 0 0 -1\n");
        assert!(e.contains("line 2") && e.contains("negative radius"), "{e}");
        let e = err("0 0 0 1\n1 0 inf 1\n");
        assert!(e.contains("line 2") && e.contains("non-finite position"), "{e}");
        let e = err("0 0 0 1\n1 0 0 nan\n");
        assert!(e.contains("non-finite radius"), "{e}");
        assert!(err("\n \n").contains("empty"));
        let long = format!("0 0 0 1\n{}\n", "1".repeat(2000));
        assert!(err(&long).contains("line 2") && err(&long).contains("2000 characters"));
    }

    #[test]
    fn linearcurve_file_errors_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("hairs.txt");
        std::fs::write(&f, "0 0 0 0.1\n1 0 0 0.1\n\n0 1 0 0.1\n").unwrap();
        let e = read_curves(&f, &Transform::default(), 2, "linear").unwrap_err().to_string();
        assert!(e.contains("hairs.txt:4:"), "{e}");
        std::fs::write(&f, "0 0 0 0.1\n1 0 0 0.1\n").unwrap();
        let (p, _) = read_curves(&f, &Transform::translate(Vec3::new(0.0, 0.0, 2.0)), 2, "linear").unwrap();
        assert_eq!(p[1], Vec4::new(1.0, 0.0, 2.0, 0.1));
        let e = read_curves(&dir.path().join("missing.txt"), &Transform::default(), 2, "linear").unwrap_err().to_string();
        assert!(e.contains("missing.txt"), "{e}");
    }
}

#[cfg(test)]
mod scene_tests {
    use crate::scene::load::mitsuba_xml::load_string;
    use crate::scene::Material;

    fn scene(dir: &std::path::Path, body: &str) -> Result<crate::scene::Scene, String> {
        let xml = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
        load_string(&xml, dir, &[]).map_err(|e| e.to_string())
    }

    #[test]
    fn linearcurve_and_hair_in_a_scene() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("c.txt"), "0 0 0 0.1\n1 0 0 0.1\n2 1 0 0.2\n\n0 2 0 0.1\n0 3 0 0.1\n").unwrap();
        let s = scene(
            dir.path(),
            r#"<shape type="linearcurve"><string name="filename" value="c.txt"/>
                 <transform name="to_world"><scale value="2"/></transform>
                 <bsdf type="hair"><float name="eumelanin" value="0.4"/><float name="longitudinal_roughness" value="0.2"/>
                   <float name="azimuthal_roughness" value="0.4"/><float name="scale_tilt" value="3"/><float name="int_ior" value="1.5"/></bsdf></shape>
               <shape type="linearcurve"><string name="filename" value="c.txt"/>
                 <bsdf type="hair"><rgb name="sigma_a" value="0.2, 0.3, 0.4"/><float name="scale" value="2"/></bsdf></shape>"#,
        )
        .unwrap();
        let crate::geometry::Shape::LinearCurve(c) = &s.shapes[0].shape else { panic!("not a curve") };
        assert_eq!(c.segment_count(), 3);
        // positions scaled by to_world, radii not
        assert_eq!(c.points()[2], glam::Vec4::new(4.0, 2.0, 0.0, 0.2));
        assert!(matches!(s.bsdfs[0].material, Ok(Material::Hair(_))));
        let curve = |body: &str| scene(dir.path(), &format!(r#"<shape type="linearcurve"><string name="filename" value="c.txt"/>{body}</shape>"#));
        let bad = [
            (r#"<bsdf type="hair"><float name="eumelanin" value="0.4"/><rgb name="sigma_a" value="0.2, 0.3, 0.4"/></bsdf>"#, "not both"),
            (r#"<bsdf type="hair"><float name="eta" value="1.5"/></bsdf>"#, "unknown parameter"),
            (r#"<bsdf type="hair"><boolean name="use_pigmentation" value="true"/></bsdf>"#, "unknown parameter"),
            (r#"<bsdf type="hair"><float name="longitudinal_roughnes" value="0.5"/></bsdf>"#, "unknown parameter"),
            (r#"<bsdf type="hair"><float name="azimuthal_roughness" value="1.5"/></bsdf>"#, "[0, 1]"),
            (r#"<bsdf type="hair"><float name="int_ior" value="1.0"/><float name="ext_ior" value="1.0"/></bsdf>"#, "must differ"),
            (r#"<bsdf type="hair"><string name="scale_tilt" value="2"/></bsdf>"#, "must be a <float>"),
            (r#"<emitter type="area"><rgb name="radiance" value="1"/></emitter>"#, "cannot carry an area emitter"),
            (r#"<sensor type="irradiancemeter"/>"#, "cannot carry a sensor"),
            (r#"<float name="radius" value="1"/>"#, "unknown parameter"),
        ];
        for (body, want) in bad {
            let e = curve(body).unwrap_err();
            assert!(e.contains(want) && e.contains(":1:") || e.contains(want) && e.contains(":2:"), "{body}: {e}");
        }
        let e = scene(dir.path(), r#"<shape type="linearcurve"><string name="filename" value="nope.txt"/></shape>"#).unwrap_err();
        assert!(e.contains("nope.txt"), "{e}");
        // three points are too few for a B-spline curve (its own tests in scene/shapes/bsplinecurve.rs)
        let e = scene(dir.path(), r#"<shape type="bsplinecurve"><string name="filename" value="c.txt"/></shape>"#).unwrap_err();
        assert!(e.contains("at least 4") && e.contains("c.txt"), "{e}");
    }
}
