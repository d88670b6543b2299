//! Statistical agreement of a render with a reference of known per-sample variance, in CIE
//! XYZ (linear sRGB → XYZ by the Rec. 709 matrix), the two tests of the project's
//! validation scenes:
//!
//! 1. per pixel (Mitsuba 3's recipe): z = |img − ref| / √(max(var, 10⁻⁴)/spp + (10⁻³·ref)²),
//!    p = 2(1 − Φ(z)); pass when at least 99.75% of pixel-channels have p > α, with the
//!    Šidák level α = 1 − 0.99^(1/pixels);
//! 2. per 8×8 block: z_b = (img_b − ref_b) / √(var_b/(64·spp) + var_b/(64·spp_ref) +
//!    (10⁻³·ref_b)²) on block means; pass when max |z_b| < 5 and the image's mean Y is
//!    within 1% of the reference's.

use statrs::distribution::{ContinuousCDF, Normal};

/// Rows of the linear sRGB → XYZ matrix.
pub const SRGB_TO_XYZ: [[f64; 3]; 3] = [[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]];

/// Interleaved RGB (H × W × 3) → XYZ.
pub fn rgb_to_xyz(rgb: &[f32]) -> Vec<f64> {
    rgb.chunks_exact(3)
        .flat_map(|c| {
            let c = [c[0] as f64, c[1] as f64, c[2] as f64];
            SRGB_TO_XYZ.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2])
        })
        .collect()
}

#[derive(Clone, Debug, PartialEq)]
pub struct PixelTest {
    /// Fraction of pixel-channels with p > α.
    pub pass_fraction: f64,
    pub alpha: f64,
    pub passed: bool,
    /// Largest z over pixel-channels.
    pub max_z: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct BlockTest {
    pub max_abs_z: f64,
    /// (Y_img − Y_ref)/Y_ref over the whole image.
    pub luminance_difference: f64,
    pub passed: bool,
    /// Largest |z| and where (block x, block y, channel).
    pub worst_block: (usize, usize, usize),
}

fn check_sizes(img: &[f32], reference: &[f32], var: &[f32], width: usize, height: usize) -> Result<(), String> {
    let n = width * height * 3;
    if img.len() != n || reference.len() != n || var.len() != n {
        return Err(format!(
            "image sizes differ: render {} values, reference {}, variance {}, expected {n} ({width}×{height}×3)",
            img.len(),
            reference.len(),
            var.len()
        ));
    }
    Ok(())
}

/// Test 1. All slices RGB, H × W × 3; `spp` the render's samples per pixel.
pub fn per_pixel_test(img: &[f32], reference: &[f32], var: &[f32], width: usize, height: usize, spp: f64) -> Result<PixelTest, String> {
    check_sizes(img, reference, var, width, height)?;
    let (a, r, v) = (rgb_to_xyz(img), rgb_to_xyz(reference), rgb_to_xyz(var));
    let pixels = (width * height) as f64;
    let alpha = 1.0 - 0.99f64.powf(1.0 / pixels);
    let normal = Normal::new(0.0, 1.0).map_err(|e| e.to_string())?;
    let (mut ok, mut max_z) = (0usize, 0.0f64);
    for i in 0..a.len() {
        let var = v[i].max(1e-4) / spp + (1e-3 * r[i]).powi(2);
        let z = (a[i] - r[i]).abs() / var.sqrt();
        let p = 2.0 * (1.0 - normal.cdf(z));
        if p > alpha {
            ok += 1;
        }
        if z.is_nan() {
            max_z = f64::INFINITY;
        } else {
            max_z = max_z.max(z);
        }
    }
    let pass_fraction = ok as f64 / a.len() as f64;
    Ok(PixelTest { pass_fraction, alpha, passed: pass_fraction >= 0.9975, max_z })
}

/// Test 2. `spp_ref` the reference's samples per pixel.
pub fn block_test(img: &[f32], reference: &[f32], var: &[f32], width: usize, height: usize, spp: f64, spp_ref: f64) -> Result<BlockTest, String> {
    check_sizes(img, reference, var, width, height)?;
    let (a, r, v) = (rgb_to_xyz(img), rgb_to_xyz(reference), rgb_to_xyz(var));
    let (bw, bh) = (width / 8, height / 8);
    if bw == 0 || bh == 0 {
        return Err(format!("the block test needs at least 8×8 pixels, got {width}×{height}"));
    }
    let mut max_abs_z = 0.0f64;
    let mut worst = (0, 0, 0);
    for by in 0..bh {
        for bx in 0..bw {
            let mut sums = [[0.0f64; 3]; 3];
            for y in by * 8..by * 8 + 8 {
                for x in bx * 8..bx * 8 + 8 {
                    let i = (y * width + x) * 3;
                    for c in 0..3 {
                        sums[0][c] += a[i + c];
                        sums[1][c] += r[i + c];
                        sums[2][c] += v[i + c];
                    }
                }
            }
            for c in 0..3 {
                let (ib, rb, vb) = (sums[0][c] / 64.0, sums[1][c] / 64.0, (sums[2][c] / 64.0).max(0.0));
                let var = vb / (64.0 * spp) + vb / (64.0 * spp_ref) + (1e-3 * rb).powi(2);
                let z = if var > 0.0 {
                    (ib - rb).abs() / var.sqrt()
                } else if ib == rb {
                    0.0
                } else {
                    f64::INFINITY
                };
                let z = if z.is_nan() { f64::INFINITY } else { z };
                if z > max_abs_z {
                    max_abs_z = z;
                    worst = (bx, by, c);
                }
            }
        }
    }
    let y = |xyz: &[f64]| xyz.chunks_exact(3).map(|p| p[1]).sum::<f64>();
    let (ya, yr) = (y(&a), y(&r));
    let luminance_difference = if yr != 0.0 { (ya - yr) / yr } else { f64::INFINITY };
    Ok(BlockTest { max_abs_z, luminance_difference, passed: max_abs_z < 5.0 && luminance_difference.abs() < 0.01, worst_block: worst })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::rng::Pcg32;

    /// An unbiased "render" (reference + noise of the stated variance) passes both tests;
    /// a 2% bias fails the block test.
    #[test]
    fn image_ztest_accepts_noise_and_rejects_bias() {
        let (w, h) = (64, 64);
        let mut rng = Pcg32::new(5, 6);
        let reference: Vec<f32> = (0..w * h * 3).map(|i| 0.2 + 0.5 * ((i % 17) as f32 / 17.0)).collect();
        let var: Vec<f32> = reference.iter().map(|r| r * r * 0.5).collect();
        let spp = 1000.0;
        let gauss = |rng: &mut Pcg32| {
            let (u1, u2) = (rng.next_f64().max(1e-300), rng.next_f64());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        };
        // noise in XYZ of the stated XYZ variance, brought back to RGB by the inverse matrix
        let xyz_ref = rgb_to_xyz(&reference);
        let xyz_var = rgb_to_xyz(&var);
        let m = glam::DMat3::from_cols_array_2d(&SRGB_TO_XYZ).transpose();
        let inv = m.inverse();
        let img: Vec<f32> = (0..w * h)
            .flat_map(|p| {
                let mut xyz = glam::DVec3::ZERO;
                for c in 0..3 {
                    xyz[c] = xyz_ref[3 * p + c] + gauss(&mut rng) * (xyz_var[3 * p + c] / spp).sqrt();
                }
                let rgb = inv * xyz;
                [rgb.x as f32, rgb.y as f32, rgb.z as f32]
            })
            .collect();
        let t1 = per_pixel_test(&img, &reference, &var, w, h, spp).unwrap();
        assert!(t1.passed, "{t1:?}");
        let t2 = block_test(&img, &reference, &var, w, h, spp, 1e6).unwrap();
        assert!(t2.passed, "{t2:?}");
        let biased: Vec<f32> = img.iter().map(|v| v * 1.02).collect();
        let t3 = block_test(&biased, &reference, &var, w, h, spp, 1e6).unwrap();
        assert!(!t3.passed, "{t3:?}");
    }
}
