//! The sun's position from a date, a time and a place, for `sunsky` (sunsky.rs): the PSA
//! algorithm of Blanco-Muriel et al. ("Computing the solar vector", Solar Energy 70(5),
//! 2001) as Mitsuba 3 evaluates it, in f32 (its Julian date is rounded to f32, a quarter of
//! a day at this epoch, which moves the sun by ≈ 0.25°; the hour also enters the sidereal
//! time exactly; its c₀ + c₁n terms fused as Mitsuba's build evaluates them): zenith θ_s
//! (with the parallax correction) and azimuth φ_s − π, the local direction
//! (sin θ_s cos φ_s, sin θ_s sin φ_s, cos θ_s).

/// Date, time and place of the sun-position algorithm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SunTime {
    pub latitude: f32,
    pub longitude: f32,
    pub timezone: f32,
    pub year: i32,
    pub month: i32,
    pub day: i32,
    pub hour: f32,
    pub minute: f32,
    pub second: f32,
}

impl Default for SunTime {
    fn default() -> Self {
        SunTime { latitude: 35.6894, longitude: 139.6917, timezone: 9.0, year: 2010, month: 7, day: 10, hour: 15.0, minute: 0.0, second: 0.0 }
    }
}

impl SunTime {
    /// (zenith angle θ_s, azimuth φ_s) of the sun in the local frame (radians), by the PSA
    /// algorithm in f32 (see the header; its published constants, rounded to f32 as
    /// Mitsuba's f32 literals are).
    #[allow(clippy::excessive_precision)]
    pub fn sun_angles(&self) -> (f32, f32) {
        // time of day in UT hours and the days elapsed since JD 2451545.0 (f32, as Mitsuba)
        let dec_hours = self.hour - self.timezone + (self.minute + self.second / 60.0) / 60.0;
        // (in i64: the same integers as Mitsuba's i32 wherever those do not overflow)
        let (y, m, d) = (self.year as i64, self.month as i64, self.day as i64);
        let aux1 = (m - 14) / 12;
        let aux2 = (1461 * (y + 4800 + aux1)) / 4 + (367 * (m - 2 - 12 * aux1)) / 12 - (3 * ((y + 4900 + aux1) / 100)) / 4 + d - 32075;
        let julian = aux2 as f32 - 0.5 + dec_hours / 24.0;
        let n = julian - 2_451_545.0;
        // ecliptic coordinates (the linear terms fused, c₀ + c₁n in one rounding, as
        // Mitsuba's build evaluates them: it matters at 1e-5 rad)
        let omega = (-0.001_039_459_4f32).mul_add(n, 2.1429);
        let mean_longitude = 0.017_202_791_698f32.mul_add(n, 4.895_063);
        let anomaly = 0.017_201_969_9f32.mul_add(n, 6.240_06);
        let ecl_longitude =
            mean_longitude + 0.033_416_07f32 * anomaly.sin() + 0.000_348_94f32 * (2.0 * anomaly).sin() - 0.000_113_4f32 - 0.000_020_3f32 * omega.sin();
        let ecl_obliquity = 0.409_092_8f32 - 6.214e-9f32 * n + 0.000_039_6f32 * omega.cos();
        // celestial coordinates
        let sin_l = ecl_longitude.sin();
        let mut right_ascension = (ecl_obliquity.cos() * sin_l).atan2(ecl_longitude.cos());
        if right_ascension < 0.0 {
            right_ascension += std::f32::consts::TAU;
        }
        let declination = (ecl_obliquity.sin() * sin_l).asin();
        // local coordinates
        let gmst = 0.065_709_828_3f32.mul_add(n, 6.697_424_324_2) + dec_hours;
        let lmst = (gmst * 15.0 + self.longitude) * (std::f32::consts::PI / 180.0);
        let lat = self.latitude * (std::f32::consts::PI / 180.0);
        let (sin_lat, cos_lat) = (lat.sin(), lat.cos());
        let hour_angle = lmst - right_ascension;
        let cos_ha = hour_angle.cos();
        let mut zenith = (cos_lat * cos_ha * declination.cos() + declination.sin() * sin_lat).acos();
        let mut azimuth = (-hour_angle.sin()).atan2(declination.tan() * cos_lat - sin_lat * cos_ha);
        if azimuth < 0.0 {
            azimuth += std::f32::consts::TAU;
        }
        // parallax: Earth's mean radius over the astronomical unit (km)
        zenith += (6371.01f64 / 149_597_890.0) as f32 * zenith.sin();
        (zenith, azimuth - std::f32::consts::PI)
    }
}
