//! Round trips, the transfer curves, atomic writes and malformed files.

use std::path::{Path, PathBuf};

use super::*;

/// A fresh directory for one test, removed by `Drop`.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("montelux-image-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
    fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
    /// Names in the directory (to catch leftover temporaries).
    fn listing(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Deterministic test values spread over many magnitudes (a small LCG).
fn values(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (s >> 40) as f32 / (1u64 << 24) as f32;
            let e = ((s >> 20) & 0xf) as i32 - 8;
            u * (e as f32).exp2()
        })
        .collect()
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn opts() -> WriteOptions {
    WriteOptions::default()
}

#[test]
fn exr_round_trip_is_bit_exact() {
    let dir = TempDir::new("exr-exact");
    let (w, h) = (37, 23);
    let mut data = values(w * h * 3, 1);
    data[0] = f32::INFINITY;
    data[1] = -0.0;
    data[2] = f32::NAN;
    data[3] = -5.5e-40; // subnormal
    data[4] = f32::MAX;
    let img = Image::rgb(w, h, data).unwrap();
    let p = dir.path("a.exr");
    write_image(&p, &img, &opts()).unwrap();
    let back = read_image(&p).unwrap();
    assert_eq!((back.width, back.height), (w, h));
    assert_eq!(back.channels, strings(&["R", "G", "B"]));
    assert_eq!(bits(&back.data), bits(&img.data));
    assert_eq!(dir.listing(), vec!["a.exr"]);
}

#[test]
fn exr_extra_channels_come_back_in_canonical_order() {
    let dir = TempDir::new("exr-extra");
    let (w, h) = (8, 5);
    let names = ["variance.B", "N", "R", "Var.R", "A", "variance.R", "G", "B", "variance.G"];
    let img = Image::from_data(w, h, strings(&names), values(w * h * names.len(), 2)).unwrap();
    let p = dir.path("extra.EXR");
    write_image(&p, &img, &opts()).unwrap();
    let back = read_image(&p).unwrap();
    let order = ["R", "G", "B", "A", "N", "Var.R", "variance.R", "variance.G", "variance.B"];
    assert_eq!(back.channels, strings(&order));
    let same = back.select(&names).unwrap();
    assert_eq!(bits(&same.data), bits(&img.data));
    // pixel / get / channel_index agree with the layout
    let vr = back.channel_index("variance.R").unwrap();
    assert_eq!(back.get(3, 4, vr), back.pixel(3, 4)[vr]);
    assert_eq!(back.get(3, 4, vr), img.get(3, 4, img.channel_index("variance.R").unwrap()));
}

#[test]
fn exr_half_and_uint_channels_are_widened() {
    use ::exr::prelude::{f16, AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, WritableImage};
    let dir = TempDir::new("exr-half");
    let p = dir.path("h.exr");
    let (w, h) = (4, 3);
    let y: Vec<f16> = (0..w * h).map(|i| f16::from_f32(i as f32 * 0.25)).collect();
    let id: Vec<u32> = (0..w * h).map(|i| 1000 + i as u32).collect();
    let channels = vec![AnyChannel::new("Y", FlatSamples::F16(y)), AnyChannel::new("id", FlatSamples::U32(id))];
    let layer = Layer::new((w, h), LayerAttributes::default(), Encoding::FAST_LOSSLESS, AnyChannels::sort(channels.into()));
    ::exr::prelude::Image::from_layer(layer).write().to_file(&p).unwrap();
    let img = read_image(&p).unwrap();
    assert_eq!(img.channels, strings(&["Y", "id"]));
    for i in 0..w * h {
        assert_eq!(img.data[2 * i], i as f32 * 0.25);
        assert_eq!(img.data[2 * i + 1], 1000.0 + i as f32);
    }
    // a texture of it: Y expanded to RGB, `id` dropped
    let t = read_texture(&p).unwrap();
    assert_eq!(t.channels, strings(&["R", "G", "B"]));
    assert_eq!(t.pixel(1, 2), &[img.get(1, 2, 0); 3]);
}

#[test]
fn exr_cornell_reference_reads() {
    let Some(dir) = montelux_testdata::shared("cornell-box") else { return };
    // refs.json: mean_rgb of ref_path_d8.exr
    let mean_rgb = [0.2401634007692337f64, 0.14113040268421173, 0.05998324975371361];
    let img = read_image(&dir.join("ref_path_d8.exr")).unwrap();
    eprintln!("ref_path_d8.exr: {}×{} channels {:?}", img.width, img.height, img.channels);
    assert_eq!((img.width, img.height), (256, 256));
    let rgb = img.select(&["R", "G", "B"]).unwrap();
    for (c, want) in mean_rgb.iter().enumerate() {
        let m: f64 = rgb.data.iter().skip(c).step_by(3).map(|&v| f64::from(v)).sum::<f64>() / (256.0 * 256.0);
        assert!(m.is_finite() && (m - want).abs() < 1e-4 * want, "channel {c}: mean {m}, refs.json {want}");
    }
    let var = read_image(&dir.join("ref_path_d8_var.exr")).unwrap();
    eprintln!("ref_path_d8_var.exr: {}×{} channels {:?}", var.width, var.height, var.channels);
    assert_eq!((var.width, var.height), (256, 256));
    assert!(var.data.iter().all(|v| v.is_finite()));
    let tex = read_texture(&dir.join("ref_path_d8.exr")).unwrap();
    assert!(tex.channels.len() == 3 || tex.channels.len() == 4);
}

#[test]
fn pfm_colour_and_grey_both_endiannesses_exact() {
    let dir = TempDir::new("pfm");
    let (w, h) = (9, 4);
    let rgb = Image::rgb(w, h, values(w * h * 3, 3)).unwrap();
    let y = Image::luminance(w, h, values(w * h, 4)).unwrap();
    for img in [&rgb, &y] {
        for little in [true, false] {
            let p = dir.path("x.pfm");
            let bytes = pfm::encode_endian(&p, img, little).unwrap();
            let magic = if img.channels.len() == 3 { b"PF" } else { b"Pf" };
            assert_eq!(&bytes[..2], magic);
            let back = pfm::decode(&p, &bytes).unwrap();
            assert_eq!(back.channels, img.channels);
            assert_eq!(bits(&back.data), bits(&img.data), "little={little}");
        }
        let p = dir.path("y.pfm");
        write_image(&p, img, &opts()).unwrap();
        assert_eq!(bits(&read_image(&p).unwrap().data), bits(&img.data));
    }
    // channel order is taken by name: B G R writes the same file as R G B
    let bgr = rgb.select(&["B", "G", "R"]).unwrap();
    assert_eq!(pfm::encode(Path::new("a.pfm"), &bgr).unwrap(), pfm::encode(Path::new("a.pfm"), &rgb).unwrap());
}

#[test]
fn pfm_rows_run_bottom_to_top() {
    // 1×2 grey, big-endian: the first stored row is the bottom one.
    let mut f = b"Pf\n1 2\n1.0\n".to_vec();
    f.extend_from_slice(&1.5f32.to_be_bytes());
    f.extend_from_slice(&(-2.0f32).to_be_bytes());
    let img = pfm::decode(Path::new("t.pfm"), &f).unwrap();
    assert_eq!(img.data, vec![-2.0, 1.5]);
    assert_eq!(img.get(0, 1, 0), 1.5);
}

#[test]
fn png_round_trip_within_quantisation() {
    let dir = TempDir::new("png");
    let (w, h) = (16, 16);
    let data: Vec<f32> = (0..w * h * 4).map(|i| ((i * 37) % 1024) as f32 / 1023.0).collect();
    let rgba = Image::from_data(w, h, strings(&["R", "G", "B", "A"]), data).unwrap();
    for bits in [8u8, 16] {
        let q = if bits == 8 { 255.0 } else { 65535.0 };
        let p = dir.path(&format!("c{bits}.png"));
        write_image(&p, &rgba, &WriteOptions { exposure: 0.0, png_bit_depth: bits }).unwrap();
        let back = read_image(&p).unwrap();
        assert_eq!(back.channels, rgba.channels);
        for (i, (&a, &b)) in rgba.data.iter().zip(&back.data).enumerate() {
            let err = if i % 4 == 3 { (a - b).abs() } else { (srgb_encode(a) - srgb_encode(b)).abs() };
            assert!(err <= 0.5 / q + 1e-6, "{bits} bits, sample {i}: {a} → {b}");
        }
    }
    // grey, exposure: 0.25 at +2 stops is white; alpha is not exposed
    let y = Image::luminance(2, 1, vec![0.25, 0.0625]).unwrap();
    let p = dir.path("y.png");
    write_image(&p, &y, &WriteOptions { exposure: 2.0, png_bit_depth: 8 }).unwrap();
    let back = read_image(&p).unwrap();
    assert_eq!(back.channels, strings(&["Y"]));
    assert_eq!(back.data[0], 1.0);
    assert!((srgb_encode(back.data[1]) - srgb_encode(0.25)).abs() <= 0.5 / 255.0);
    // textures expand grey
    let t = read_texture(&p).unwrap();
    assert_eq!(t.channels, strings(&["R", "G", "B"]));
    assert_eq!(t.pixel(1, 0), &[back.data[1]; 3]);
    // raw: the stored code, no transfer
    let raw = read_texture_raw(&p).unwrap();
    assert!((raw.get(1, 0, 0) - (srgb_encode(0.25) * 255.0).round() / 255.0).abs() < 1e-6);
    // out of range and infinities clamp; a PNG takes R G B by name and ignores the rest
    let wide = Image::from_data(
        3,
        1,
        strings(&["N", "B", "G", "R"]),
        vec![
            9.0,
            f32::INFINITY,
            -1.0,
            2.0, //
            9.0,
            f32::NEG_INFINITY,
            0.0,
            -3.0, //
            9.0,
            0.5,
            0.5,
            0.5,
        ],
    )
    .unwrap();
    let p = dir.path("clamp.png");
    write_image(&p, &wide, &opts()).unwrap();
    let back = read_image(&p).unwrap();
    assert_eq!(back.channels, strings(&["R", "G", "B"]));
    assert_eq!(back.pixel(0, 0), &[1.0, 0.0, 1.0]);
    assert_eq!(back.pixel(1, 0), &[0.0, 0.0, 0.0]);
}

#[test]
fn png_refuses_nan_bad_depth_and_missing_colour() {
    let dir = TempDir::new("png-bad");
    let p = dir.path("n.png");
    let nan = Image::rgb(2, 2, vec![0.5, 0.5, 0.5, 0.5, f32::NAN, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]).unwrap();
    let e = write_image(&p, &nan, &opts()).unwrap_err();
    assert!(matches!(e, ImageError::Unsupported { .. }) && e.to_string().contains("(1, 0)"), "{e}");
    let ok = Image::rgb(1, 1, vec![0.5; 3]).unwrap();
    assert!(write_image(&p, &ok, &WriteOptions { exposure: 0.0, png_bit_depth: 12 }).is_err());
    assert!(write_image(&p, &ok, &WriteOptions { exposure: f32::NAN, png_bit_depth: 8 }).is_err());
    let z = Image::from_data(1, 1, strings(&["Z"]), vec![0.5]).unwrap();
    assert!(write_image(&p, &z, &opts()).unwrap_err().to_string().contains("\"Z\""));
    assert!(dir.listing().is_empty());
}

#[test]
fn srgb_curves_are_inverse_with_known_values() {
    assert_eq!(srgb_encode(0.0), 0.0);
    assert_eq!(srgb_encode(1.0), 1.0);
    assert_eq!(srgb_decode(0.0), 0.0);
    assert_eq!(srgb_decode(1.0), 1.0);
    // the break point: 12.92 · 0.0031308 = 0.04045
    assert!((srgb_encode(0.003_130_8) - 0.040_45).abs() < 1e-6);
    assert!((srgb_decode(0.040_45) - 0.003_130_8).abs() < 1e-8);
    // 18% grey encodes to 0.4613561; code 128/255 decodes to 0.2158605
    assert!((srgb_encode(0.18) - 0.461_356_1).abs() < 1e-6);
    assert!((srgb_decode(128.0 / 255.0) - 0.215_860_5).abs() < 1e-6);
    assert!((srgb_decode(0.5) - 0.214_041_14).abs() < 1e-6);
    // the two branches meet (continuity) and the curves are mutual inverses
    let below = srgb_encode(0.003_130_8 - 1e-7);
    let above = srgb_encode(0.003_130_8 + 1e-7);
    assert!((above - below).abs() < 1e-5);
    for i in 0..=10_000 {
        let v = i as f32 / 10_000.0;
        assert!((srgb_encode(srgb_decode(v)) - v).abs() < 2e-7, "v = {v}");
        assert!((srgb_decode(srgb_encode(v)) - v).abs() <= 2e-7 * v.max(1e-3), "v = {v}");
    }
    assert!(srgb_encode(f32::NAN).is_nan());
    // 8-bit codes: decoding then re-quantising is the identity
    let table = tonemap::srgb_decode_table_u8();
    for (q, &l) in table.iter().enumerate() {
        assert_eq!(tonemap::quantize_colour(l, 255.0), q as u16);
    }
}

#[test]
fn atomic_write_replaces_or_leaves_the_target() {
    let dir = TempDir::new("atomic");
    let target = dir.path("out.pfm");
    std::fs::write(&target, b"precious").unwrap();
    // a failing write (5 channels in a PFM) leaves the old file intact and no temporary
    let five = Image::new(2, 2, strings(&["R", "G", "B", "A", "Z"])).unwrap();
    let e = write_image(&target, &five, &opts()).unwrap_err();
    assert!(e.to_string().contains("out.pfm"), "{e}");
    assert_eq!(std::fs::read(&target).unwrap(), b"precious");
    // a failure in the middle of writing (the EXR encoder, here rejecting a channel name)
    let bad_name = Image::new(2, 2, strings(&["R", "G", "B", "é→"])).unwrap();
    let exr_target = dir.path("out.exr");
    std::fs::write(&exr_target, b"old exr").unwrap();
    assert!(write_image(&exr_target, &bad_name, &opts()).is_err());
    assert_eq!(std::fs::read(&exr_target).unwrap(), b"old exr");
    assert_eq!(dir.listing(), vec!["out.exr", "out.pfm"]);
    // a failure inside the writer's closure removes the temporary
    let e = atomic::write_with(&target, |w| {
        use std::io::Write;
        w.write_all(b"half").unwrap();
        Err(ImageError::unsupported(&target, "interrupted"))
    })
    .unwrap_err();
    assert!(e.to_string().contains("interrupted"));
    assert_eq!(std::fs::read(&target).unwrap(), b"precious");
    assert_eq!(dir.listing(), vec!["out.exr", "out.pfm"]);
    // a successful write replaces it
    let img = Image::rgb(1, 1, vec![1.0, 2.0, 3.0]).unwrap();
    write_image(&target, &img, &opts()).unwrap();
    assert_eq!(read_image(&target).unwrap().data, vec![1.0, 2.0, 3.0]);
    assert_eq!(dir.listing(), vec!["out.exr", "out.pfm"]);
    // a directory that does not exist: an I/O error naming the file, nothing created
    let nowhere = dir.path("no/such/dir/img.exr");
    let e = write_image(&nowhere, &img, &opts()).unwrap_err();
    assert!(matches!(e, ImageError::Io { .. }) && e.to_string().contains("img.exr"), "{e}");
    assert!(!e.to_string().contains(".tmp-"), "the temporary's name is not the user's business: {e}");
    assert!(!dir.path("no").exists());
    // the target is a directory
    std::fs::create_dir(dir.path("d.exr")).unwrap();
    assert!(write_image(&dir.path("d.exr"), &img, &opts()).is_err());
    assert!(dir.path("d.exr").is_dir());
}

#[test]
fn atomic_writes_from_many_threads_do_not_collide() {
    use rayon::prelude::*;
    let dir = TempDir::new("atomic-threads");
    let target = dir.path("same.pfm");
    (0..16).into_par_iter().for_each(|i| {
        let img = Image::luminance(1, 1, vec![i as f32]).unwrap();
        write_image(&target, &img, &opts()).unwrap();
    });
    let v = read_image(&target).unwrap().data[0];
    assert!((0.0..16.0).contains(&v) && v.fract() == 0.0);
    assert_eq!(dir.listing(), vec!["same.pfm"]);
}

/// A written file gets the permissions any new file gets (the umask's), not a temporary's
/// private 0600.
#[cfg(unix)]
#[test]
fn atomic_writes_give_the_permissions_of_a_new_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = TempDir::new("mode");
    let plain = dir.path("plain");
    std::fs::write(&plain, b"x").unwrap();
    let target = dir.path("img.pfm");
    write_image(&target, &Image::rgb(1, 1, vec![0.5; 3]).unwrap(), &opts()).unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&target), mode(&plain));
}

fn expect_format_error(path: &Path) {
    match read_image(path) {
        Err(e @ ImageError::Format { .. }) => {
            assert!(e.to_string().contains(&*path.file_name().unwrap().to_string_lossy()), "{e}")
        }
        Ok(img) => panic!("{}: expected a format error, got a {}×{} image", path.display(), img.width, img.height),
        Err(e) => panic!("{}: expected a format error, got {e:?}", path.display()),
    }
}

#[test]
fn truncated_and_garbage_files_are_errors() {
    let dir = TempDir::new("bad");
    let img = Image::rgb(64, 32, values(64 * 32 * 3, 5)).unwrap();
    for ext in ["exr", "png", "pfm"] {
        let good = dir.path(&format!("good.{ext}"));
        write_image(&good, &img, &opts()).unwrap();
        let bytes = std::fs::read(&good).unwrap();
        // (a PNG missing only part of its final IEND chunk still holds every pixel, and the
        // decoder rightly accepts it; so PNGs are cut inside the pixel data)
        let last = if ext == "png" { bytes.len() * 9 / 10 } else { bytes.len() - 1 };
        for cut in [0, 1, 3, 8, bytes.len() / 3, bytes.len() / 2, last] {
            let p = dir.path(&format!("cut{cut}.{ext}"));
            std::fs::write(&p, &bytes[..cut]).unwrap();
            expect_format_error(&p);
        }
        let p = dir.path(&format!("garbage.{ext}"));
        std::fs::write(&p, b"this is not an image at all, not even a little bit").unwrap();
        expect_format_error(&p);
        // a damaged middle: an error or an image, never a panic
        let mut flipped = bytes.clone();
        for i in (flipped.len() / 4..flipped.len()).step_by(97) {
            flipped[i] ^= 0x5a;
        }
        let p = dir.path(&format!("flipped.{ext}"));
        std::fs::write(&p, &flipped).unwrap();
        let _ = read_image(&p);
    }
}

#[test]
fn bad_pfm_headers_are_errors() {
    let dir = TempDir::new("pfm-bad");
    let cases: &[&[u8]] = &[
        b"PF\n0 0\n-1.0\n",
        b"Pf\n0 5\n-1.0\n",
        b"PF\n-3 2\n-1.0\n",
        b"PF\n3 x\n-1.0\n",
        b"PF\n1 1\n0.0\n\0\0\0\0\0\0\0\0\0\0\0\0",
        b"PF\n1 1\nnan\n\0\0\0\0\0\0\0\0\0\0\0\0",
        b"PF\n99999999999 99999999999\n-1.0\n",
        b"PF\n1 1\n-1.0",
        b"P6\n1 1\n255\n\0\0\0",
    ];
    for (i, bytes) in cases.iter().enumerate() {
        let p = dir.path(&format!("h{i}.pfm"));
        std::fs::write(&p, bytes).unwrap();
        expect_format_error(&p);
    }
}

#[test]
fn sizes_extensions_and_missing_files() {
    assert!(matches!(Image::new(0, 0, strings(&["R"])), Err(ImageError::Invalid(_))));
    assert!(Image::new(4, 0, strings(&["R"])).is_err());
    assert!(Image::new(MAX_DIMENSION + 1, 1, strings(&["R"])).is_err());
    assert!(Image::new(MAX_DIMENSION, MAX_DIMENSION, strings(&["R"])).is_err());
    assert!(Image::new(1, 1, vec![]).is_err());
    assert!(Image::new(1, 1, strings(&["R", "R"])).is_err());
    assert!(Image::new(1, 1, strings(&[""])).is_err());
    assert!(Image::rgb(2, 2, vec![0.0; 11]).is_err());
    let img = Image::rgb(1, 1, vec![0.0; 3]).unwrap();
    assert!(img.select(&["R", "Q"]).unwrap_err().to_string().contains("\"Q\""));
    assert!(img.select(&[]).is_err());

    let dir = TempDir::new("ext");
    for name in ["a.txt", "noext", "a.tiff"] {
        let p = dir.path(name);
        assert!(matches!(write_image(&p, &img, &opts()), Err(ImageError::Extension { .. })));
        std::fs::write(&p, b"x").unwrap();
        assert!(matches!(read_image(&p), Err(ImageError::Extension { .. })));
    }
    // JPEG and BMP are read-only here
    assert!(matches!(write_image(&dir.path("a.jpg"), &img, &opts()), Err(ImageError::Extension { .. })));
    let missing = dir.path("missing.exr");
    match read_image(&missing) {
        Err(e @ ImageError::Io { .. }) => assert!(e.to_string().contains("missing.exr")),
        other => panic!("{other:?}"),
    }
    // a hand-built image with inconsistent fields is refused, not indexed out of bounds
    let broken = Image { width: 4, height: 4, channels: strings(&["R", "G", "B"]), data: vec![0.0; 5] };
    assert!(matches!(write_image(&dir.path("b.exr"), &broken, &opts()), Err(ImageError::Invalid(_))));
}

#[test]
fn jpeg_and_bmp_decode_through_the_image_crate() {
    let dir = TempDir::new("jpeg");
    let rgb = ::image::RgbImage::from_fn(8, 4, |x, y| ::image::Rgb([(x * 30) as u8, (y * 60) as u8, 128]));
    let p = dir.path("a.bmp");
    rgb.save(&p).unwrap();
    let img = read_image(&p).unwrap();
    assert_eq!((img.width, img.height, img.channels.len()), (8, 4, 3));
    assert_eq!(img.pixel(2, 1), &[srgb_decode(60.0 / 255.0), srgb_decode(60.0 / 255.0), srgb_decode(128.0 / 255.0)]);
    let p = dir.path("a.jpg");
    rgb.save(&p).unwrap();
    let img = read_image(&p).unwrap();
    assert_eq!((img.width, img.height), (8, 4));
    assert!((srgb_encode(img.get(0, 0, 2)) - 128.0 / 255.0).abs() < 0.05);
}

#[test]
fn an_image_pair_is_written_together_or_not_at_all() {
    let dir = TempDir::new("pair");
    let (exr, png) = (dir.path("a.exr"), dir.path("a.png"));
    std::fs::write(&exr, b"old exr").unwrap();
    std::fs::write(&png, b"old png").unwrap();
    let good = Image::rgb(2, 2, vec![0.5; 12]).unwrap();
    let nan = Image::rgb(2, 2, vec![f32::NAN; 12]).unwrap();
    let o = WriteOptions::default();
    // the PNG encoder refuses NaN: the EXR, though ready first, is not renamed either
    assert!(write_images(&[(&exr, &good, &o), (&png, &nan, &o)]).is_err());
    assert_eq!(std::fs::read(&exr).unwrap(), b"old exr");
    assert_eq!(std::fs::read(&png).unwrap(), b"old png");
    assert_eq!(dir.listing(), vec!["a.exr", "a.png"], "no temporaries left");
    write_images(&[(&exr, &good, &o), (&png, &good, &o)]).unwrap();
    assert_eq!(read_image(&exr).unwrap().data, good.data);
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn outputs_are_checked_before_work_and_stale_temporaries_go() {
    let dir = TempDir::new("check");
    std::fs::create_dir(dir.path("d.png")).unwrap();
    let e = check_output(&dir.path("d.png")).unwrap_err().to_string();
    assert!(e.contains("d.png") && e.contains("directory"), "{e}");
    assert!(check_output(&dir.path("missing/x.exr")).is_err());
    assert!(check_output(&dir.path("x.jpg")).is_err());
    check_output(&dir.path("fine.exr")).unwrap();
    assert_eq!(dir.listing(), vec!["d.png"], "the check leaves nothing behind");
    // a leftover of a process killed mid-write (a pid that cannot run) is removed by the next write
    std::fs::write(dir.path(".b.png.tmp-4294967294-0"), b"half").unwrap();
    write_image(&dir.path("b.png"), &Image::rgb(1, 1, vec![0.2; 3]).unwrap(), &WriteOptions::default()).unwrap();
    #[cfg(target_os = "linux")]
    assert_eq!(dir.listing(), vec!["b.png", "d.png"]);
}

/// A fuzzed EXR of 476 bytes whose data window claimed 16 777 411 × 257 pixels made the
/// decoder allocate 268 TB and abort (fuzz/smoke.sh, target exr): the headers are checked
/// first.
#[test]
fn exr_headers_declaring_huge_layers_are_refused_before_allocating() {
    let dir = TempDir::new("exr-huge");
    let p = dir.path("small.exr");
    write_image(&p, &Image::rgb(4, 3, values(36, 7)).unwrap(), &opts()).unwrap();
    let good = std::fs::read(&p).unwrap();
    // dataWindow: box2i xmin ymin xmax ymax after its name, type and size
    let key = b"dataWindow\0box2i\0\x10\0\0\0";
    let at = good.windows(key.len()).position(|w| w == key).unwrap() + key.len();
    for (xmax, ymax, want) in [(16_777_410i32, 256i32, "pixels a side"), (200_000, 200_000, "samples"), (9_999, 9_999, "per byte")] {
        let mut bad = good.clone();
        bad[at + 8..at + 12].copy_from_slice(&xmax.to_le_bytes());
        bad[at + 12..at + 16].copy_from_slice(&ymax.to_le_bytes());
        let e = decode_image(Path::new("bad.exr"), bad).unwrap_err().to_string();
        assert!(e.contains("bad.exr") && e.contains(want), "{xmax}×{ymax}: {e}");
    }
    assert_eq!(decode_image(Path::new("ok.exr"), good).unwrap().width, 4);
}

/// A 528-byte JPEG whose header claims a size whose f32 image would take gigabytes (found
/// by the `ldr` fuzz target as an out-of-memory): refused with an error naming the file,
/// before any such allocation.
#[test]
fn an_image_header_claiming_a_huge_size_is_an_error_not_an_allocation() {
    let bytes = include_bytes!("testdata_huge_jpeg.bin")[1..].to_vec();
    match decode_image(Path::new("huge.jpg"), bytes) {
        Ok(img) => assert!(img.data.len() * 4 <= 1 << 30, "{}×{}", img.width, img.height),
        Err(e) => assert!(e.to_string().contains("huge.jpg"), "{e}"),
    }
}
