//! Tests of the majorant grid: on random grids (both filters, every wrap mode, one and three
//! channels, a rotated and scaled `to_world`) and random rays, the walk's segments are in
//! order, contiguous and cover [t₀, t₁) exactly, and no value of the volume (times the scale)
//! at any sampled point of a segment exceeds its majorant; the walk stops when asked; the
//! bounds are local (one dense voxel leaves far cells at 0); a constant volume is one segment.

use std::sync::Arc;

use glam::{Affine3A, Quat, Vec3};

use super::MajorantGrid;
use crate::mc::Pcg32;
use crate::scene::volumes::gridvolume::{Filter, GridVolume, Wrap};
use crate::scene::volumes::Volume;

/// The segments of a walk.
fn segments(m: &MajorantGrid, o: Vec3, d: Vec3, t0: f32, t1: f32) -> Vec<(f32, f32, f32)> {
    let mut out = Vec::new();
    m.walk(o, d, t0, t1, |a, b, s| {
        out.push((a, b, s));
        true
    });
    out
}

fn check_cover(segs: &[(f32, f32, f32)], t0: f32, t1: f32, what: &str) {
    assert!(!segs.is_empty(), "{what}: no segment");
    assert_eq!(segs[0].0, t0, "{what}: starts at t0");
    assert_eq!(segs[segs.len() - 1].1, t1, "{what}: ends at t1");
    for w in segs.windows(2) {
        assert_eq!(w[0].1, w[1].0, "{what}: contiguous");
    }
    for s in segs {
        assert!(s.0 < s.1, "{what}: empty or reversed segment {s:?}");
        assert!(s.2 >= 0.0 && s.2.is_finite(), "{what}: majorant {}", s.2);
    }
}

fn random_to_world(rng: &mut Pcg32) -> Affine3A {
    let axis = Vec3::new(rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32() - 0.5).normalize();
    let scale = Vec3::new(0.5 + 3.0 * rng.next_f32(), 0.5 + 3.0 * rng.next_f32(), 0.5 + 3.0 * rng.next_f32());
    let t = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 4.0 - Vec3::splat(2.0);
    Affine3A::from_scale_rotation_translation(scale, Quat::from_axis_angle(axis, 6.0 * rng.next_f32()), t)
}

/// A random grid: smooth-ish blobs plus noise, some cells empty (zero), so the bounds vary.
fn random_volume(rng: &mut Pcg32, filter: Filter, wrap: Wrap, channels: usize) -> (Volume, Affine3A) {
    let res = [1 + rng.next_below(40) as usize, 1 + rng.next_below(40) as usize, 1 + rng.next_below(40) as usize];
    let centre = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
    let mut data = Vec::with_capacity(res[0] * res[1] * res[2] * channels);
    for z in 0..res[2] {
        for y in 0..res[1] {
            for x in 0..res[0] {
                let p = Vec3::new((x as f32 + 0.5) / res[0] as f32, (y as f32 + 0.5) / res[1] as f32, (z as f32 + 0.5) / res[2] as f32);
                let blob = (10.0 * (0.3 - (p - centre).length())).max(0.0);
                for _ in 0..channels {
                    let noise = if rng.next_f32() < 0.1 { 5.0 * rng.next_f32() } else { 0.0 };
                    data.push(blob + noise);
                }
            }
        }
    }
    let to_world = random_to_world(rng);
    let g = GridVolume::new(res, channels, data, filter, wrap, to_world.inverse()).unwrap();
    (Volume::Grid(Arc::new(g)), to_world)
}

/// A random ray around the volume's box: (o, d, t0, t1); d of random length.
fn random_ray(rng: &mut Pcg32, to_world: &Affine3A) -> (Vec3, Vec3, f32, f32) {
    let mut u = || Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
    let a = to_world.transform_point3(u() * 2.0 - Vec3::splat(0.5));
    let b = to_world.transform_point3(u() * 2.0 - Vec3::splat(0.5));
    let len = 0.1 + 3.0 * u().x;
    let d = (b - a).normalize_or(Vec3::X) * len;
    let (t0, t1) = (-2.0 * u().x, 0.5 + 6.0 * u().y);
    (a, d, t0, t1)
}

#[test]
fn scene_majorant_bounds_every_value_on_random_grids() {
    let mut rng = Pcg32::new(2024, 5);
    let mut segments_checked = 0usize;
    for filter in [Filter::Trilinear, Filter::Nearest] {
        for wrap in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
            for channels in [1, 3] {
                for _ in 0..6 {
                    let (vol, to_world) = random_volume(&mut rng, filter, wrap, channels);
                    let scale = 0.5 + 2.5 * rng.next_f32();
                    let m = MajorantGrid::build(&vol, scale);
                    for _ in 0..150 {
                        let (o, d, t0, t1) = random_ray(&mut rng, &to_world);
                        let t1 = if rng.next_f32() < 0.1 { f32::INFINITY } else { t1 };
                        let segs = segments(&m, o, d, t0, t1);
                        let what = format!("{filter:?} {wrap:?} {channels}ch o={o} d={d} [{t0}, {t1})");
                        check_cover(&segs, t0, t1, &what);
                        for &(a, b, maj) in &segs {
                            assert!(maj <= m.max(), "{what}: a segment above max()");
                            let b = b.min(a + 20.0);
                            for k in 0..40 {
                                let t = if k == 0 {
                                    a
                                } else if k == 1 {
                                    b.next_down().max(a)
                                } else {
                                    a + (b - a) * rng.next_f32()
                                };
                                let v = vol.eval(o + t * d) * scale;
                                assert!(v.max_element() <= maj, "{what}: value {} > majorant {maj} at t = {t} in [{a}, {b})", v.max_element());
                            }
                            segments_checked += 1;
                        }
                    }
                }
            }
        }
    }
    eprintln!("majorant: {segments_checked} segments checked");
}

#[test]
fn scene_majorant_axis_parallel_rays_and_cell_faces() {
    let mut rng = Pcg32::new(77, 1);
    let res = [16, 16, 16];
    let data: Vec<f32> = (0..16 * 16 * 16).map(|_| if rng.next_f32() < 0.2 { 1.0 + rng.next_f32() } else { 0.0 }).collect();
    for filter in [Filter::Trilinear, Filter::Nearest] {
        let vol = Volume::Grid(Arc::new(GridVolume::new(res, 1, data.clone(), filter, Wrap::Clamp, Affine3A::IDENTITY).unwrap()));
        let m = MajorantGrid::build(&vol, 1.0);
        assert_eq!(m.res(), Some([2, 2, 2]));
        // on cell faces (x = 0.5) and voxel faces, along each axis, both ways
        for o in [Vec3::new(0.5, 0.25, 0.75), Vec3::new(0.5, 0.5, 0.5), Vec3::new(1.0 / 16.0, 0.0, 1.0), Vec3::new(0.3, 0.6, 0.9)] {
            for d in [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.0, -2.0, 2.0)] {
                let (t0, t1) = (-3.0, 3.0);
                let segs = segments(&m, o, d, t0, t1);
                check_cover(&segs, t0, t1, &format!("{filter:?} o={o} d={d}"));
                for &(a, b, maj) in &segs {
                    for k in 0..=200 {
                        let t = a + (b - a) * k as f32 / 200.0;
                        if t < b {
                            assert!(vol.eval(o + t * d).x <= maj, "{filter:?} o={o} d={d} t={t}");
                        }
                    }
                }
            }
        }
        // a ray that stays inside one point (d = 0) and one that misses
        let segs = segments(&m, Vec3::splat(0.3), Vec3::ZERO, 0.0, f32::INFINITY);
        assert_eq!(segs.len(), 1);
        assert!(segs[0].2 >= vol.eval(Vec3::splat(0.3)).x);
        let segs = segments(&m, Vec3::new(5.0, 5.0, 5.0), Vec3::X, 0.0, 10.0);
        assert_eq!(segs, vec![(0.0, 10.0, m.max())]);
    }
}

#[test]
fn scene_majorant_walk_stops_and_empty_intervals() {
    let mut rng = Pcg32::new(9, 9);
    let (vol, _) = random_volume(&mut rng, Filter::Trilinear, Wrap::Clamp, 1);
    let data = vec![1.0f32; 32 * 32 * 32];
    let vol2 = Volume::Grid(Arc::new(GridVolume::new([32, 32, 32], 1, data, Filter::Trilinear, Wrap::Clamp, Affine3A::IDENTITY).unwrap()));
    for v in [vol, vol2] {
        let m = MajorantGrid::build(&v, 1.0);
        let (o, d) = (Vec3::new(-0.5, 0.1, 0.2), Vec3::new(1.0, 0.3, 0.35));
        let all = segments(&m, o, d, 0.0, 3.0);
        for stop_after in 1..all.len() {
            let mut n = 0;
            m.walk(o, d, 0.0, 3.0, |_, _, _| {
                n += 1;
                n < stop_after
            });
            assert_eq!(n, stop_after, "no call after f returned false");
        }
        for (t0, t1) in [(1.0, 1.0), (2.0, 1.0), (f32::NAN, 1.0), (0.0, f32::NAN)] {
            assert!(segments(&m, o, d, t0, t1).is_empty(), "[{t0}, {t1}) is empty");
        }
    }
}

#[test]
fn scene_majorant_is_local() {
    // a 64³ grid, empty but for one dense voxel: only the cells whose lookups can reach it
    // are above 0
    let n = 64;
    let mut data = vec![0.0f32; n * n * n];
    let (x, y, z) = (7, 30, 40);
    data[(z * n + y) * n + x] = 100.0;
    for filter in [Filter::Trilinear, Filter::Nearest] {
        for wrap in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
            let vol = Volume::Grid(Arc::new(GridVolume::new([n, n, n], 1, data.clone(), filter, wrap, Affine3A::IDENTITY).unwrap()));
            let m = MajorantGrid::build(&vol, 2.0);
            assert_eq!(m.res(), Some([8, 8, 8]));
            assert!((m.max() - 200.0).abs() < 0.01);
            // along x through the voxel's row: dense only near x = 7/64 (cells 0 and 1)
            let segs = segments(&m, Vec3::new(0.0, 30.5 / 64.0, 40.5 / 64.0), Vec3::X, 0.0, 1.0);
            assert_eq!(segs.len(), 8, "{filter:?} {wrap:?}");
            let dense: Vec<usize> = segs.iter().enumerate().filter(|(_, s)| s.2 > 0.0).map(|(i, _)| i).collect();
            assert!(!dense.is_empty() && dense.iter().all(|&i| i <= 1), "{filter:?} {wrap:?}: dense cells {dense:?}");
            for s in &segs[2..] {
                assert_eq!(s.2, 0.0);
            }
            // a ray far from it sees zero inside the cube, the global bound outside it
            let segs = segments(&m, Vec3::new(-1.0, 0.9, 0.1), Vec3::X, 0.0, 3.0);
            assert_eq!(segs.first().map(|s| s.2), Some(m.max()));
            assert_eq!(segs.last().map(|s| s.2), Some(m.max()));
            assert!(segs[1..segs.len() - 1].iter().all(|s| s.2 == 0.0), "{segs:?}");
        }
    }
}

#[test]
fn scene_majorant_constant_volume_is_one_segment() {
    let v = Volume::Const { value: Vec3::new(0.5, 3.0, 1.0), to_local: Affine3A::from_scale(Vec3::splat(0.5)) };
    let m = MajorantGrid::build(&v, 2.0);
    assert_eq!(m.max(), 6.0);
    assert_eq!(segments(&m, Vec3::ZERO, Vec3::X, 0.5, 9.0), vec![(0.5, 9.0, 6.0)]);
    assert_eq!(segments(&m, Vec3::ZERO, Vec3::X, 0.5, f32::INFINITY), vec![(0.5, f32::INFINITY, 6.0)]);
    assert!(m.res().is_none());
}

/// A fuzzer find (fuzz/fuzz_targets/vol.rs): a 1³ grid of a subnormal value (its trilinear
/// lookups round above it by an ulp, 2⁻¹⁴⁹: more than any relative headroom), a ray with a
/// subnormal direction component.
#[test]
fn scene_majorant_subnormal_grid_and_ray() {
    let bytes = [
        0x56u8, 0x4f, 0x4c, 0x03, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0x01, 0, 0, 0, 0xcd, 0xcc, 0xcc, 0x3d, 0xcd, 0xcc, 0xcc, 0x3d,
        0xcd, 0xce, 0xcc, 0x3d, 0x9a, 0x99, 0, 0, 0, 0, 0, 0, 0, 0, 0x4c, 0xbe, 0x03, 0x01, 0, 0,
    ];
    let vol = crate::scene::volumes::gridvolume::parse_vol(&bytes, crate::scene::Interrupt::NEVER).unwrap();
    let (o, d) = (vol.bbox[0], vol.bbox[1]);
    for filter in [Filter::Trilinear, Filter::Nearest] {
        for wrap in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
            let g = GridVolume::new(vol.res, vol.channels, vol.data.clone(), filter, wrap, Affine3A::IDENTITY).unwrap();
            let v = Volume::Grid(Arc::new(g));
            let m = MajorantGrid::build(&v, 1.0);
            for (a, b, maj) in segments(&m, o, d, 0.0, 4.0) {
                for s in [a, 0.5 * (a + b), b.next_down().max(a)] {
                    let x = v.eval(o + s * d);
                    assert!(x.max_element() <= maj, "{filter:?} {wrap:?}: {x} > {maj} at t = {s} in [{a}, {b})");
                }
            }
        }
    }
}
