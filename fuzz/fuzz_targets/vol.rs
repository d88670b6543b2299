//! `.vol` grid reader (`scene::volumes::gridvolume::parse_vol`) and what is built on it: any
//! bytes give a grid of consistent shape or an error, never a panic, hang or allocation
//! beyond what the bytes hold; a grid gives finite values under every filter and wrap mode,
//! and its majorant grid's walk covers [t₀, t₁) with bounds above the sampled values.
#![no_main]
use std::sync::Arc;

use glam::Affine3A;
use libfuzzer_sys::fuzz_target;
use montelux::scene::media::majorant::MajorantGrid;
use montelux::scene::volumes::gridvolume::{parse_vol, Filter, GridVolume, Wrap};
use montelux::scene::volumes::Volume;
use montelux::scene::Interrupt;

fuzz_target!(|data: &[u8]| {
    let Ok(vol) = parse_vol(data, Interrupt::NEVER) else { return };
    assert_eq!(vol.data.len(), vol.res.iter().product::<usize>() * vol.channels);
    assert!(vol.data.iter().all(|v| v.is_finite()));
    // the box's numbers as a ray, so the fuzzer steers it; the bounds are exact for
    // non-negative data of sane size seen from near the volume (majorant.rs)
    let (o, d) = (vol.bbox[0], vol.bbox[1]);
    let sane = vol.data.iter().all(|v| (0.0..=1e30).contains(v)) && o.abs().max_element() <= 4.0 && d.abs().max_element() <= 4.0;
    for filter in [Filter::Trilinear, Filter::Nearest] {
        for wrap in [Wrap::Clamp, Wrap::Repeat, Wrap::Mirror] {
            let g = GridVolume::new(vol.res, vol.channels, vol.data.clone(), filter, wrap, Affine3A::IDENTITY).expect("a parsed grid is valid");
            let v = Volume::Grid(Arc::new(g));
            let m = MajorantGrid::build(&v, 1.0);
            let _ = v.eval(o);
            if !sane {
                continue;
            }
            let mut t = 0.0f32;
            m.walk(o, d, 0.0, 4.0, |a, b, maj| {
                assert_eq!(a, t, "contiguous");
                assert!(a < b && maj >= 0.0);
                for s in [a, 0.5 * (a + b), b.next_down().max(a)] {
                    let x = v.eval(o + s * d);
                    assert!(x.is_finite() && x.max_element() <= maj, "{x} > {maj} at t = {s}");
                }
                t = b;
                true
            });
            assert_eq!(t, 4.0, "the walk covers [0, 4)");
        }
    }
});
