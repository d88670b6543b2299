//! `bsplinecurve`: Mitsuba 3's cubic B-spline curves (geometry/bsplinecurve.rs: the circle of
//! radius r(u) swept along a uniform cubic B-spline c(u) normal to its tangent, as Embree's
//! round B-spline curves; open tubes without end caps, back faces culled).
//!
//! The file is the one `linearcurve` reads (`x y z radius` a line, a blank line between
//! curves; same reader and the same errors, naming the file and the line), with at least four
//! control points a curve: n points make n − 3 segments. Positions are moved by `to_world`;
//! the radii are not (Mitsuba: "the control points' radii are invariant to this
//! transformation").
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | the curve file |
//! | `silhouette_sampling_weight` | float | 1 | read and unused: it weighs the shape in Mitsuba's projective-sampling (differentiable) integrators, never in a forward render |
//!
//! A curve cannot carry an area emitter or a sensor (Mitsuba has no point sampling on curves).

use crate::geometry::{BSplineCurve, Shape, Transform};
use crate::scene::error::{SceneError, SceneResult};
use crate::scene::properties::{BuildContext, Properties};

use super::linearcurve::read_curves;

/// The `bsplinecurve` plugin (parameters in the header).
pub fn from_properties(props: &Properties, cx: &mut dyn BuildContext, to_world: &Transform) -> SceneResult<Shape> {
    let (path, _) = cx.resolve_file(props, "filename")?;
    let _ = props.float("silhouette_sampling_weight", 1.0)?;
    let (points, curves) = read_curves(&path, to_world, 4, "B-spline")?;
    BSplineCurve::new(points, &curves).map(Shape::BSplineCurve).map_err(|m| SceneError::new(m).in_file(&path))
}

#[cfg(test)]
mod tests {
    use crate::scene::load::mitsuba_xml::load_string;

    fn scene(dir: &std::path::Path, body: &str) -> Result<crate::scene::Scene, String> {
        let xml = format!("<scene version=\"3.0.0\">\n{body}\n</scene>");
        load_string(&xml, dir, &[]).map_err(|e| e.to_string())
    }

    #[test]
    fn bsplinecurve_in_a_scene_and_its_errors() {
        let dir = tempfile::tempdir().unwrap();
        // Mitsuba's documentation example: 4 and 6 points, 1 + 3 segments
        std::fs::write(
            dir.path().join("c.txt"),
            "-1.0 0.1 0.1 0.5\n-0.3 1.2 1.0 0.5\n 0.3 0.3 1.1 0.5\n 1.0 1.4 1.2 0.5\n\n-1.0 5.0 2.2 1\n-2.3 4.0 2.3 2\n 3.3 3.0 2.2 3\n 4.0 2.0 2.3 4\n 4.0 1.0 2.2 5\n 4.0 0.0 2.3 6\n",
        )
        .unwrap();
        let s = scene(
            dir.path(),
            r#"<shape type="bsplinecurve"><string name="filename" value="c.txt"/>
                 <transform name="to_world"><scale value="2"/><translate x="1" y="0" z="0"/></transform>
                 <float name="silhouette_sampling_weight" value="0.5"/></shape>"#,
        )
        .unwrap();
        let crate::geometry::Shape::BSplineCurve(c) = &s.shapes[0].shape else { panic!("not a B-spline curve") };
        assert_eq!(c.segment_count(), 4);
        // positions moved by to_world (scale then translate), radii not
        assert_eq!(c.points()[9], glam::Vec4::new(9.0, 0.0, 4.6, 6.0));
        assert_eq!(s.shapes[0].kind(), "bsplinecurve");
        assert!(s.summary().to_string().contains("1 bsplinecurve"), "{}", s.summary());
        let curve = |body: &str| scene(dir.path(), &format!(r#"<shape type="bsplinecurve"><string name="filename" value="c.txt"/>{body}</shape>"#));
        let bad = [
            (r#"<emitter type="area"><rgb name="radiance" value="1"/></emitter>"#, "cannot carry an area emitter"),
            (r#"<sensor type="irradiancemeter"/>"#, "cannot carry a sensor"),
            (r#"<float name="radius" value="1"/>"#, "unknown parameter"),
            (r#"<string name="silhouette_sampling_weight" value="1"/>"#, "must be a <float>"),
        ];
        for (body, want) in bad {
            let e = curve(body).unwrap_err();
            assert!(e.contains(want), "{body}: {e}");
        }
        // a curve of three points: Mitsuba refuses it too; the reader names the file and line
        std::fs::write(dir.path().join("short.txt"), "0 0 0 0.1\n1 0 0 0.1\n2 0 0 0.1\n3 0 0 0.1\n\n0 1 0 0.1\n1 1 0 0.1\n2 1 0 0.1\n").unwrap();
        let e = scene(dir.path(), r#"<shape type="bsplinecurve"><string name="filename" value="short.txt"/></shape>"#).unwrap_err();
        assert!(e.contains("short.txt:6:") && e.contains("at least 4"), "{e}");
        std::fs::write(dir.path().join("bad.txt"), "0 0 0 0.1\n1 0 0 0.1\n2 0 x 0.1\n3 0 0 0.1\n").unwrap();
        let e = scene(dir.path(), r#"<shape type="bsplinecurve"><string name="filename" value="bad.txt"/></shape>"#).unwrap_err();
        assert!(e.contains("bad.txt:3:") && e.contains("not a number"), "{e}");
        let e = scene(dir.path(), r#"<shape type="bsplinecurve"><string name="filename" value="nope.txt"/></shape>"#).unwrap_err();
        assert!(e.contains("nope.txt"), "{e}");
    }
}
