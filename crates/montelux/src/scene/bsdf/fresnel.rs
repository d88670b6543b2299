//! Fresnel reflectance of a smooth dielectric interface, and the mirror / Snell directions
//! (Mitsuba 3's `fresnel.h` conventions, local frame with z = normal).
//!
//! η = n_inside / n_outside (the normal points outside). For cos θi ≥ 0 light travels
//! outside → inside, so η_it = η, η_ti = 1/η; for cos θi < 0 the roles swap. Snell:
//! cos²θt = 1 − (1 − cos²θi)·η_ti²; below 0 is total internal reflection (F = 1). With
//! c_i = |cos θi|, c_t = |cos θt|, the unpolarised reflectance is the mean of the s and p
//! intensities:
//!   r_s = (c_i − η_it c_t)/(c_i + η_it c_t),  r_p = (c_t − η_it c_i)/(c_t + η_it c_i),
//!   F = ½ (r_s² + r_p²),
//! with F = 0 for an index-matched interface (η = 1) and F = 1 at grazing incidence. The
//! returned cos θt carries the sign of the transmitted side (−sign cos θi).
//!
//! Directions: mirror about the normal R(wi) = (−x, −y, z); about a microfacet m,
//! 2(wi·m)m − wi. Refraction T(wi) = (−η_ti x, −η_ti y, cos θt); about m,
//! m(η_ti (wi·m) + cos θt) − η_ti wi (with cos θt from `fresnel_dielectric(wi·m, η)`).
//!
//! Diffuse Fresnel reflectance F_dr(η) = ∫ F(cos θ) 2 cos θ dcos θ: Mitsuba's fits, Egan &
//! Hilgeman (1973) for η < 1 and d'Eon & Irving (2011) for η ≥ 1.

use glam::Vec3;

/// Unpolarised Fresnel reflectance at a dielectric interface of relative index `eta`
/// (inside over outside). Returns (F, cos θt signed as the transmitted direction's z, η_it,
/// η_ti) where η_it is the relative index along the direction of travel and η_ti = 1/η_it
/// the scale of the refracted direction's tangential components.
#[inline]
pub fn fresnel_dielectric(cos_theta_i: f32, eta: f32) -> (f32, f32, f32, f32) {
    let outside = cos_theta_i >= 0.0;
    let rcp_eta = 1.0 / eta;
    let (eta_it, eta_ti) = if outside { (eta, rcp_eta) } else { (rcp_eta, eta) };

    // Snell's law: squared cosine of the transmitted angle (negative under TIR).
    let cos_theta_t_sqr = 1.0 - (1.0 - cos_theta_i * cos_theta_i) * (eta_ti * eta_ti);
    let ci = cos_theta_i.abs();
    let ct = cos_theta_t_sqr.max(0.0).sqrt();

    let index_matched = eta == 1.0;
    let f = if index_matched {
        0.0
    } else if ci == 0.0 {
        1.0
    } else {
        let a_s = (ci - eta_it * ct) / (ci + eta_it * ct);
        let a_p = (ct - eta_it * ci) / (ct + eta_it * ci);
        0.5 * (a_s * a_s + a_p * a_p)
    };

    // The transmitted ray leaves on the other side: −sign(cos θi), where −0 counts as negative.
    let cos_theta_t = if cos_theta_i.is_sign_negative() { ct } else { -ct };
    (f, cos_theta_t, eta_it, eta_ti)
}

/// Mirror reflection about the local normal (z).
#[inline]
pub fn reflect(wi: Vec3) -> Vec3 {
    Vec3::new(-wi.x, -wi.y, wi.z)
}

/// Mirror reflection about the unit normal `m`.
#[inline]
pub fn reflect_about(wi: Vec3, m: Vec3) -> Vec3 {
    m * (2.0 * wi.dot(m)) - wi
}

/// Refraction through the local normal, with `cos_theta_t` and `eta_ti` from
/// [`fresnel_dielectric`] of `wi.z`.
#[inline]
pub fn refract(wi: Vec3, cos_theta_t: f32, eta_ti: f32) -> Vec3 {
    Vec3::new(-eta_ti * wi.x, -eta_ti * wi.y, cos_theta_t)
}

/// Refraction through the unit microfacet normal `m`, with `cos_theta_t` and `eta_ti` from
/// [`fresnel_dielectric`] of `wi·m`.
#[inline]
pub fn refract_about(wi: Vec3, m: Vec3, cos_theta_t: f32, eta_ti: f32) -> Vec3 {
    m * (wi.dot(m) * eta_ti + cos_theta_t) - wi * eta_ti
}

/// Diffuse (cosine-weighted hemispherical) Fresnel reflectance F_dr of relative index `eta`,
/// Mitsuba's piecewise fit.
#[inline]
pub fn fresnel_diffuse_reflectance(eta: f32) -> f32 {
    let inv_eta = 1.0 / eta;
    if eta < 1.0 {
        // Egan & Hilgeman (1973).
        0.0636 * inv_eta + (eta * (eta * -1.4399 + 0.7099) + 0.6681)
    } else {
        // d'Eon & Irving (2011): polynomial in 1/η (Horner).
        let c = [0.919317f32, -3.4793, 6.75335, -7.80989, 4.98554, -1.36881];
        c.iter().rev().fold(0.0, |acc, &k| acc * inv_eta + k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values from Mitsuba 3.9.1 (`mi.fresnel`, `mi.fresnel_diffuse_reflectance`, scalar_rgb).
    #[test]
    fn render_bsdf_fresnel_matches_mitsuba() {
        for &(cos_i, eta, f, ct, eit, eti) in MITSUBA_FRESNEL {
            let (rf, rct, reit, reti) = fresnel_dielectric(cos_i, eta);
            let close = |a: f32, b: f32| (a - b).abs() <= 2e-6 * (1.0 + b.abs());
            assert!(
                close(rf, f) && close(rct, ct) && rct.is_sign_negative() == ct.is_sign_negative() && close(reit, eit) && close(reti, eti),
                "fresnel({cos_i}, {eta}) = {:?}, Mitsuba {:?}",
                (rf, rct, reit, reti),
                (f, ct, eit, eti)
            );
        }
        for &(eta, fdr) in MITSUBA_FDR {
            let r = fresnel_diffuse_reflectance(eta);
            assert!((r - fdr).abs() <= 2e-6 * (1.0 + fdr.abs()), "F_dr({eta}) = {r}, Mitsuba {fdr}");
        }
    }

    #[test]
    fn render_bsdf_fresnel_refract_obeys_snell_and_energy() {
        for &eta in &[1.5f32, 1.0 / 1.33, 2.4] {
            for k in 0..=20 {
                let cos_i = -1.0 + k as f32 * 0.1;
                let sin_i = (1.0 - cos_i * cos_i).max(0.0).sqrt();
                let wi = Vec3::new(sin_i * 0.6, sin_i * 0.8, cos_i);
                let (f, ct, eta_it, eta_ti) = fresnel_dielectric(cos_i, eta);
                assert!((0.0..=1.0).contains(&f));
                assert!((eta_it * eta_ti - 1.0).abs() < 1e-6);
                if f < 1.0 {
                    let wt = refract(wi, ct, eta_ti);
                    assert!((wt.length() - 1.0).abs() < 1e-5, "{wt}");
                    // opposite side, Snell: n_i sin θi = n_t sin θt
                    assert!(wt.z * cos_i <= 0.0);
                    let sin_t = (wt.x * wt.x + wt.y * wt.y).sqrt();
                    assert!((sin_i - eta_it * sin_t).abs() < 1e-5);
                    // about the normal as a microfacet: the same direction
                    assert!((refract_about(wi, Vec3::Z, ct, eta_ti) - wt).length() < 1e-5);
                }
                assert!((reflect_about(wi, Vec3::Z) - reflect(wi)).length() < 1e-6);
            }
        }
        // Index matched: no reflection, straight through.
        let (f, ct, _, eti) = fresnel_dielectric(0.3, 1.0);
        assert_eq!(f, 0.0);
        assert!((refract(Vec3::new(0.0, (1.0f32 - 0.09).sqrt(), 0.3), ct, eti) - Vec3::new(0.0, -(0.91f32).sqrt(), -0.3)).length() < 1e-6);
        // Total internal reflection from inside glass beyond the critical angle.
        assert_eq!(fresnel_dielectric(-0.3, 1.5).0, 1.0);
    }

    const MITSUBA_FRESNEL: &[(f32, f32, f32, f32, f32, f32)] = &[
        (1.0, 1.5, 0.040000003, -1.0, 1.5, 0.6666667),
        (0.7, 1.5, 0.05091693, -0.8793937, 1.5, 0.6666667),
        (0.3, 1.5, 0.20775634, -0.77172244, 1.5, 0.6666667),
        (0.05, 1.5, 0.7521305, -0.74610096, 1.5, 0.6666667),
        (0.0, 1.5, 1.0, -0.74535596, 1.5, 0.6666667),
        (-0.0, 1.5, 1.0, 0.74535596, 1.5, 0.6666667),
        (-0.05, 1.5, 1.0, 0.0, 0.6666667, 1.5),
        (-0.3, 1.5, 1.0, 0.0, 0.6666667, 1.5),
        (-0.7, 1.5, 1.0, 0.0, 0.6666667, 1.5),
        (-1.0, 1.5, 0.039999988, 1.0, 0.6666667, 1.5),
        (1.0, 0.7518797, 0.020059312, -1.0, 0.7518797, 1.33),
        (0.7, 0.7518797, 0.15586355, -0.31282732, 0.7518797, 1.33),
        (0.3, 0.7518797, 1.0, -0.0, 0.7518797, 1.33),
        (0.05, 0.7518797, 1.0, -0.0, 0.7518797, 1.33),
        (0.0, 0.7518797, 1.0, -0.0, 0.7518797, 1.33),
        (-0.0, 0.7518797, 1.0, 0.0, 0.7518797, 1.33),
        (-0.05, 0.7518797, 0.73184186, 0.6603713, 1.33, 0.7518797),
        (-0.3, 0.7518797, 0.16744605, 0.69681853, 1.33, 0.7518797),
        (-0.7, 0.7518797, 0.028035523, 0.8436144, 1.33, 0.7518797),
        (-1.0, 0.7518797, 0.020059317, 1.0, 1.33, 0.7518797),
        (1.0, 2.4, 0.16955018, -1.0, 2.4, 0.41666666),
        (0.7, 2.4, 0.17938943, -0.9547033, 2.4, 0.41666666),
        (0.3, 2.4, 0.29624638, -0.91761315, 2.4, 0.41666666),
        (0.05, 2.4, 0.75022197, -0.90929806, 2.4, 0.41666666),
        (0.0, 2.4, 1.0, -0.90905935, 2.4, 0.41666666),
        (-0.0, 2.4, 1.0, 0.90905935, 2.4, 0.41666666),
        (-0.05, 2.4, 1.0, 0.0, 0.41666666, 2.4),
        (-0.3, 2.4, 1.0, 0.0, 0.41666666, 2.4),
        (-0.7, 2.4, 1.0, 0.0, 0.41666666, 2.4),
        (-1.0, 2.4, 0.1695502, 1.0, 0.41666666, 2.4),
        (1.0, 1.0, 0.0, -1.0, 1.0, 1.0),
        (0.7, 1.0, 0.0, -0.7, 1.0, 1.0),
        (0.3, 1.0, 0.0, -0.30000004, 1.0, 1.0),
        (0.05, 1.0, 0.0, -0.049999975, 1.0, 1.0),
        (0.0, 1.0, 0.0, -0.0, 1.0, 1.0),
        (-0.0, 1.0, 0.0, 0.0, 1.0, 1.0),
        (-0.05, 1.0, 0.0, 0.049999975, 1.0, 1.0),
        (-0.3, 1.0, 0.0, 0.30000004, 1.0, 1.0),
        (-0.7, 1.0, 0.0, 0.7, 1.0, 1.0),
        (-1.0, 1.0, 0.0, 1.0, 1.0, 1.0),
    ];
    const MITSUBA_FDR: &[(f32, f32)] =
        &[(1.5, 0.09177428), (1.33, 0.06590775), (0.6666667, 0.59681106), (0.8, 0.39398396), (2.4, 0.21019158), (4.0, 0.36768484)];
}
