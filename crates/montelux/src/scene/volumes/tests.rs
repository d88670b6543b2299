//! Tests of the volumes: the `.vol` reader, Dr.Jit's lookup and wrap semantics, the maps and
//! boxes, and the parameters of `constvolume`, `gridvolume` and `volume_param`.

use std::path::Path;

use glam::{Affine3A, Mat4, Quat, Vec3};

use super::gridvolume::{parse_vol, write_vol, Filter, GridVolume, Wrap};
use super::reader_tests::TestCx;
use super::*;
use crate::geometry::Transform;
use crate::mc::Pcg32;
use crate::scene::color::{spectrum_to_rgb, SpectrumRole};
use crate::scene::load_options::Interrupt;
use crate::scene::properties::{Object, Tag, Value};
use crate::scene::spectrum::Spectrum;

/// Dr.Jit's `tex_wrap` transcribed literally (texture_impl.h): the reference for `Wrap::index`.
fn drjit_wrap(mode: Wrap, pos: i64, res: i64) -> i64 {
    match mode {
        Wrap::Clamp => pos.clamp(0, res - 1),
        _ => {
            let shifted = if pos < 0 { pos + 1 } else { pos };
            let div = shifted / res; // truncating, as Dr.Jit's divisor
            let mut m = pos - div * res;
            if m < 0 {
                m += res;
            }
            if mode == Wrap::Mirror && !(((div & 1) == 0) ^ (pos < 0)) {
                m = res - 1 - m;
            }
            m
        }
    }
}

#[test]
fn scene_volume_wrap_matches_drjit() {
    for mode in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
        for n in 1..7usize {
            for i in -40..40i64 {
                assert_eq!(mode.index(i, n) as i64, drjit_wrap(mode, i, n as i64), "{mode:?} i={i} n={n}");
            }
        }
    }
}

/// Dr.Jit's `tex_eval` in f64, as written there: pos = u·r − ½ (linear) or u·r (nearest),
/// the sum over the 2³ corners of their weight products.
fn reference_lookup(g: &GridVolume, data: &[f32], u: Vec3) -> Vec3 {
    let (r, c) = (g.res(), g.channels());
    let texel = |x: usize, y: usize, z: usize| {
        let i = ((z * r[1] + y) * r[0] + x) * c;
        if c == 1 {
            [data[i] as f64; 3]
        } else {
            [data[i] as f64, data[i + 1] as f64, data[i + 2] as f64]
        }
    };
    let u = [u.x as f64, u.y as f64, u.z as f64];
    match g.filter() {
        Filter::Nearest => {
            let idx: Vec<usize> = (0..3).map(|k| g.wrap().index((u[k] * r[k] as f64).floor() as i64, r[k])).collect();
            let t = texel(idx[0], idx[1], idx[2]);
            Vec3::new(t[0] as f32, t[1] as f32, t[2] as f32)
        }
        Filter::Trilinear => {
            let pos: Vec<f64> = (0..3).map(|k| u[k] * r[k] as f64 - 0.5).collect();
            let base: Vec<i64> = pos.iter().map(|p| p.floor() as i64).collect();
            let mut out = [0.0f64; 3];
            for corner in 0..8 {
                let mut w = 1.0;
                let mut idx = [0usize; 3];
                for k in 0..3 {
                    let bit = (corner >> k) & 1;
                    let f = pos[k] - base[k] as f64;
                    w *= if bit == 1 { f } else { 1.0 - f };
                    idx[k] = g.wrap().index(base[k] + bit as i64, r[k]);
                }
                let t = texel(idx[0], idx[1], idx[2]);
                for ch in 0..3 {
                    out[ch] += w * t[ch];
                }
            }
            Vec3::new(out[0] as f32, out[1] as f32, out[2] as f32)
        }
    }
}

fn random_grid(rng: &mut Pcg32, res: [usize; 3], channels: usize) -> Vec<f32> {
    (0..res[0] * res[1] * res[2] * channels).map(|_| rng.next_f32() * 4.0).collect()
}

#[test]
fn scene_volume_lookup_matches_drjit_texture() {
    let mut rng = Pcg32::new(7, 1);
    for (res, channels) in [([5, 3, 4], 1), ([2, 7, 3], 3), ([1, 1, 6], 1), ([4, 4, 4], 3)] {
        let data = random_grid(&mut rng, res, channels);
        for filter in [Filter::Trilinear, Filter::Nearest] {
            for wrap in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
                let g = GridVolume::new(res, channels, data.clone(), filter, wrap, Affine3A::IDENTITY).unwrap();
                for _ in 0..2000 {
                    let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 3.0 - Vec3::splat(1.0);
                    let (got, want) = (g.lookup(u), reference_lookup(&g, &data, u));
                    assert!((got - want).abs().max_element() <= 1e-5 * (1.0 + want.abs().max_element()), "{filter:?} {wrap:?} {res:?} u={u}: {got} vs {want}");
                }
            }
        }
    }
}

#[test]
fn scene_volume_voxel_centres_hold_the_stored_values() {
    let (res, channels) = ([3, 4, 2], 3);
    let data: Vec<f32> = (0..24 * 3).map(|i| i as f32).collect();
    for filter in [Filter::Trilinear, Filter::Nearest] {
        let g = GridVolume::new(res, channels, data.clone(), filter, Wrap::Clamp, Affine3A::IDENTITY).unwrap();
        for z in 0..2 {
            for y in 0..4 {
                for x in 0..3 {
                    let u = Vec3::new((x as f32 + 0.5) / 3.0, (y as f32 + 0.5) / 4.0, (z as f32 + 0.5) / 2.0);
                    let i = (((z * 4 + y) * 3 + x) * 3) as f32;
                    assert!((g.lookup(u) - Vec3::new(i, i + 1.0, i + 2.0)).abs().max_element() < 1e-4, "{filter:?} ({x},{y},{z})");
                }
            }
        }
        assert_eq!(g.max(), 71.0);
        let lum = 0.212671 * 9.0 + 0.715160 * 10.0 + 0.072169 * 11.0; // voxel (0, 1, 0)
        assert!((g.eval_1(Vec3::new(0.5 / 3.0, 1.5 / 4.0, 0.25)) - lum).abs() < 1e-4);
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::write(dir.join(name), bytes).unwrap();
}

/// A `gridvolume` element reading `file` with extra properties.
fn grid_node(cx: &mut TestCx, file: &str, extra: Vec<(&str, Value)>) -> usize {
    let mut props = vec![cx.prop("filename", Value::Str(file.into()))];
    for (n, v) in extra {
        props.push(cx.prop(n, v));
    }
    cx.node(Tag::Volume, "gridvolume", props)
}

#[test]
fn scene_volume_gridvolume_reads_a_vol_file() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<f32> = (0..2 * 3 * 4).map(|i| i as f32 * 0.5).collect();
    let bbox = [Vec3::new(-1.0, 0.0, 2.0), Vec3::new(1.0, 3.0, 6.0)];
    write(dir.path(), "a.vol", &write_vol([2, 3, 4], 1, bbox, &data));
    let mut cx = TestCx::new(dir.path().to_path_buf());

    // unit cube, identity: the bbox is the unit cube, values splat to RGB
    let n = grid_node(&mut cx, "a.vol", vec![("filter_type", Value::Str("nearest".into()))]);
    let v = cx.volume(n).unwrap();
    assert_eq!(cx.files.borrow().len(), 1, "the file is registered (fingerprint)");
    assert_eq!(v.bbox(), crate::geometry::Bounds3::new(Vec3::ZERO, Vec3::ONE));
    assert_eq!(v.max(), 11.5);
    assert!(!v.is_constant());
    // voxel (1, 2, 3) = index (3·3 + 2)·2 + 1 = 23
    assert_eq!(v.eval(Vec3::new(0.75, 5.0 / 6.0, 7.0 / 8.0)), Vec3::splat(11.5));
    assert_eq!(v.eval_1(Vec3::new(0.75, 5.0 / 6.0, 7.0 / 8.0)), 11.5);

    // use_grid_bbox, then to_world (a translation): the file's box, moved
    let t = Transform::translate(Vec3::new(10.0, 0.0, 0.0));
    let n = grid_node(
        &mut cx,
        "a.vol",
        vec![
            ("use_grid_bbox", Value::Bool(true)),
            ("to_world", Value::Transform(t)),
            ("max_value", Value::Float(100.0)),
            ("raw", Value::Bool(true)),
            ("accel", Value::Bool(false)),
        ],
    );
    let v = cx.volume(n).unwrap();
    let b = v.bbox();
    assert!((b.min - Vec3::new(9.0, 0.0, 2.0)).abs().max_element() < 1e-5 && (b.max - Vec3::new(11.0, 3.0, 6.0)).abs().max_element() < 1e-5, "{b:?}");
    assert_eq!(v.max(), 100.0);
    let local = v.to_local().transform_point3(Vec3::new(11.0, 3.0, 6.0));
    assert!((local - Vec3::ONE).abs().max_element() < 1e-5, "{local}");
    // the centre of voxel (0, 0, 0) in world space: x = 9 + 0.5·(2/2), y = 0.5, z = 2.5
    assert!((v.eval(Vec3::new(9.5, 0.5, 2.5)) - Vec3::ZERO).abs().max_element() < 1e-5);
}

#[test]
fn scene_volume_bbox_is_the_world_box_of_the_unit_cube() {
    let m = Mat4::from_scale_rotation_translation(Vec3::new(2.0, 0.5, 3.0), Quat::from_rotation_z(0.7) * Quat::from_rotation_x(0.3), Vec3::new(1.0, -2.0, 0.5));
    let to_world = Affine3A::from_mat4(m);
    let v = Volume::Const { value: Vec3::ONE, to_local: to_world.inverse() };
    let b = v.bbox();
    let mut rng = Pcg32::new(3, 3);
    for _ in 0..1000 {
        let p = to_world.transform_point3(Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()));
        assert!(b.contains(p, 1e-5), "{p} outside {b:?}");
    }
    // tight: each face is touched by a corner
    let corners: Vec<Vec3> = (0..8).map(|i| to_world.transform_point3(Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))).collect();
    for a in 0..3 {
        assert!(corners.iter().any(|c| (c[a] - b.min[a]).abs() < 1e-5) && corners.iter().any(|c| (c[a] - b.max[a]).abs() < 1e-5));
    }
}

#[test]
fn scene_volume_vol_files_that_are_refused() {
    let ok = write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &[1.0; 8]);
    let refused = |bytes: &[u8], want: &str| {
        let e = parse_vol(bytes, Interrupt::NEVER).unwrap_err();
        assert!(e.message.contains(want), "{} (want {want:?})", e.message);
    };
    refused(&ok[..ok.len() - 1], "truncated .vol file");
    refused(&[ok.clone(), vec![0]].concat(), "longer than its header says");
    refused(&ok[..20], "truncated .vol header");
    refused(b"PLY", "not a .vol file");
    let mut b = ok.clone();
    b[3] = 2;
    refused(&b, "version 2");
    let mut b = ok.clone();
    b[4] = 2;
    refused(&b, "encoding 2");
    refused(&write_vol([2, 2, 2], 6, [Vec3::ZERO, Vec3::ONE], &[1.0; 48]), "sggx");
    refused(&write_vol([2, 2, 2], 2, [Vec3::ZERO, Vec3::ONE], &[1.0; 16]), "2 channels");
    refused(&write_vol([0, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &[]), "each must be ≥ 1");
    refused(&write_vol([-3i32 as usize, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &[]), "each must be ≥ 1");
    // a huge declared size with a small file: refused without allocating
    refused(&write_vol([1 << 30, 1 << 30, 1 << 30], 3, [Vec3::ZERO, Vec3::ONE], &[1.0; 4]), "absurd .vol size");
    refused(&write_vol([1 << 20, 1 << 20, 1], 3, [Vec3::ZERO, Vec3::ONE], &[1.0; 4]), "truncated .vol file");
    let mut d = [1.0f32; 8];
    d[5] = f32::NAN;
    refused(&write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &d), "voxel (x 1, y 0, z 1), channel 0");
    d[5] = f32::INFINITY;
    refused(&write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &d), "values must be finite");
    // negative values load
    d[5] = -2.0;
    assert!(parse_vol(&write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &d), Interrupt::NEVER).is_ok());
}

#[test]
fn scene_volume_gridvolume_errors_name_the_file_and_parameter() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "short.vol", &write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ONE], &[1.0; 7]));
    write(dir.path(), "ok.vol", &write_vol([2, 2, 2], 1, [Vec3::ZERO, Vec3::ZERO], &[1.0; 8]));
    let mut cx = TestCx::new(dir.path().to_path_buf());
    let err = |cx: &mut TestCx, n: usize| cx.volume(n).unwrap_err().to_string();

    let n = grid_node(&mut cx, "short.vol", vec![]);
    let e = err(&mut cx, n);
    assert!(e.starts_with("test.xml:") && e.contains("filename \"short.vol\"") && e.contains("truncated"), "{e}");
    let n = grid_node(&mut cx, "missing.vol", vec![]);
    assert!(err(&mut cx, n).contains("not found"));
    let n = cx.node(Tag::Volume, "gridvolume", vec![]);
    assert!(err(&mut cx, n).contains("missing required parameter \"filename\""));
    let n = grid_node(&mut cx, "ok.vol", vec![("filter_type", Value::Str("cubic".into()))]);
    let e = err(&mut cx, n);
    assert!(e.contains("unknown filter_type \"cubic\" (expected trilinear, nearest)"), "{e}");
    let n = grid_node(&mut cx, "ok.vol", vec![("wrap_mode", Value::Str("border".into()))]);
    assert!(err(&mut cx, n).contains("unknown wrap_mode \"border\" (expected clamp, repeat, mirror)"));
    // the file's box is degenerate: refused only when used
    let n = grid_node(&mut cx, "ok.vol", vec![]);
    assert!(cx.volume(n).is_ok());
    let n = grid_node(&mut cx, "ok.vol", vec![("use_grid_bbox", Value::Bool(true))]);
    let e = err(&mut cx, n);
    assert!(e.contains("use_grid_bbox") && e.contains("ok.vol"), "{e}");
    let n = grid_node(&mut cx, "ok.vol", vec![("colour", Value::Float(1.0))]);
    assert!(err(&mut cx, n).contains("unknown parameter \"colour\""));
    let singular = Transform { matrix: Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0)), inverse: Mat4::IDENTITY };
    let n = grid_node(&mut cx, "ok.vol", vec![("to_world", Value::Transform(singular))]);
    assert!(err(&mut cx, n).contains("to_world must be an invertible affine transform"));
}

#[test]
fn scene_volume_constvolume_values() {
    let mut cx = TestCx::new(std::env::temp_dir());
    let flat5 = Spectrum::Sampled { wavelengths: vec![400.0, 700.0], values: vec![5.0, 5.0] };
    let unbounded = Vec3::from(spectrum_to_rgb(&flat5, SpectrumRole::Unbounded).unwrap());
    assert!(unbounded.min_element() > 2.0, "{unbounded}");

    let cases: Vec<(Option<Value>, Vec3)> = vec![
        (None, Vec3::ONE),
        (Some(Value::Float(2.5)), Vec3::splat(2.5)),
        (Some(Value::Integer(3)), Vec3::splat(3.0)),
        (Some(Value::Rgb([0.5, 2.0, 7.0])), Vec3::new(0.5, 2.0, 7.0)),
        (Some(Value::Spectrum(Spectrum::Uniform(4.0))), Vec3::splat(4.0)),
        (Some(Value::Spectrum(flat5.clone())), unbounded),
    ];
    for (value, want) in cases {
        let props = value.map(|v| vec![cx.prop("value", v)]).unwrap_or_default();
        let n = cx.node(Tag::Volume, "constvolume", props);
        let v = cx.volume(n).unwrap();
        assert!(v.is_constant());
        assert_eq!(v.eval(Vec3::new(5.0, -3.0, 1.0)), want);
        assert_eq!(v.max(), want.max_element());
        assert!((v.eval_1(Vec3::ZERO) - (want.x + want.y + want.z) / 3.0).abs() < 1e-6, "eval_1 is the channel mean (Mitsuba's texture mean)");
    }
    // a <spectrum type="srgb"> plugin
    let s = cx.object(Tag::Spectrum, "srgb", Object::Spectrum(Spectrum::Rgb([0.1, 0.2, 3.0])));
    let p = cx.prop("value", Value::Object(s));
    let n = cx.node(Tag::Volume, "constvolume", vec![p]);
    assert_eq!(cx.volume(n).unwrap().eval(Vec3::ZERO), Vec3::new(0.1, 0.2, 3.0));
    // to_world sets the box
    let t = Transform::scale(Vec3::new(2.0, 3.0, 4.0)).unwrap();
    let p = cx.prop("to_world", Value::Transform(t));
    let n = cx.node(Tag::Volume, "constvolume", vec![p]);
    let b = cx.volume(n).unwrap().bbox();
    assert!((b.max - Vec3::new(2.0, 3.0, 4.0)).abs().max_element() < 1e-6 && b.min.abs().max_element() < 1e-6);
    // a texture is refused, naming the parameter
    let t = cx.object(Tag::Texture, "bitmap", Object::Texture(0));
    let p = cx.prop("value", Value::Object(t));
    let n = cx.node(Tag::Volume, "constvolume", vec![p]);
    let e = cx.volume(n).unwrap_err().to_string();
    assert!(e.contains("\"value\" of a constvolume") && e.contains("not a texture"), "{e}");
    let p = cx.prop("value", Value::Bool(true));
    let n = cx.node(Tag::Volume, "constvolume", vec![p]);
    assert!(cx.volume(n).unwrap_err().to_string().contains("\"value\" of <volume type=\"constvolume\"> must be"));
    // black bodies cannot be rendered in RGB mode
    let p = cx.prop("value", Value::Spectrum(Spectrum::Blackbody { temperature: 3000.0 }));
    let n = cx.node(Tag::Volume, "constvolume", vec![p]);
    assert!(cx.volume(n).unwrap_err().to_string().contains("black-body"));
}

#[test]
fn scene_volume_volume_param_forms() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "g.vol", &write_vol([1, 1, 1], 3, [Vec3::ZERO, Vec3::ONE], &[1.0, 2.0, 3.0]));
    let mut cx = TestCx::new(dir.path().to_path_buf());
    let flat5 = Spectrum::Sampled { wavelengths: vec![400.0, 700.0], values: vec![5.0, 5.0] };
    let clamped = Vec3::from(spectrum_to_rgb(&flat5, SpectrumRole::Reflectance).unwrap());
    assert!(clamped.max_element() <= 1.0);
    let grid = grid_node(&mut cx, "g.vol", vec![]);
    let cv = {
        let p = cx.prop("value", Value::Float(0.25));
        cx.node(Tag::Volume, "constvolume", vec![p])
    };
    let spec = cx.object(Tag::Spectrum, "uniform", Object::Spectrum(Spectrum::Uniform(6.0)));
    let cases: Vec<(Option<Value>, Vec3)> = vec![
        (None, Vec3::splat(0.75)),
        (Some(Value::Float(2.0)), Vec3::splat(2.0)),
        (Some(Value::Integer(4)), Vec3::splat(4.0)),
        (Some(Value::Rgb([0.2, 3.0, 0.4])), Vec3::new(0.2, 3.0, 0.4)),
        (Some(Value::Spectrum(Spectrum::Uniform(9.0))), Vec3::splat(9.0)),
        (Some(Value::Spectrum(flat5)), clamped),
        (Some(Value::Object(spec)), Vec3::splat(6.0)),
        (Some(Value::Object(cv)), Vec3::splat(0.25)),
        (Some(Value::Object(grid)), Vec3::new(1.0, 2.0, 3.0)),
    ];
    for (value, want) in cases {
        let props = value.clone().map(|v| vec![cx.prop("albedo", v)]).unwrap_or_default();
        let n = cx.node(Tag::Medium, "heterogeneous", props);
        let node = cx.nodes[n].clone();
        let search = cx.search.clone();
        let props = Properties::new(node.tag, &node.plugin, &node.loc, &node.props, &search, false);
        let v = volume_param(&props, &mut cx, "albedo", 0.75).unwrap();
        assert_eq!(v.eval(Vec3::splat(0.5)), want, "{value:?}");
        props.finish().unwrap();
    }
    let refused = |cx: &mut TestCx, value: Value, want: &str| {
        let p = cx.prop("sigma_t", value);
        let n = cx.node(Tag::Medium, "heterogeneous", vec![p]);
        let node = cx.nodes[n].clone();
        let search = cx.search.clone();
        let props = Properties::new(node.tag, &node.plugin, &node.loc, &node.props, &search, false);
        let e = volume_param(&props, cx, "sigma_t", 1.0).unwrap_err().to_string();
        assert!(e.contains(want), "{e} (want {want:?})");
    };
    let tex = cx.object(Tag::Texture, "checkerboard", Object::Texture(0));
    refused(&mut cx, Value::Object(tex), "\"sigma_t\" must be a volume, a number, <rgb> or <spectrum>, not a texture");
    let bsdf = cx.node(Tag::Bsdf, "diffuse", vec![]);
    refused(&mut cx, Value::Object(bsdf), "not <bsdf type=\"diffuse\">");
    refused(&mut cx, Value::Str("x".into()), "\"sigma_t\" of <medium type=\"heterogeneous\"> must be a <volume>, <float>, <rgb> or <spectrum>, not a string");
}
