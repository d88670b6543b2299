//! Spectra and the parameters that take them.
//!
//! A reflectance or emission is a [`Spectrum`]: an RGB triple (linear sRGB), a constant over
//! all wavelengths, a piecewise-linear function of wavelength λ (nm) given at samples
//! (λᵢ, vᵢ) — v(λ) = vᵢ + (λ − λᵢ)(vᵢ₊₁ − vᵢ)/(λᵢ₊₁ − λᵢ), 0 outside — or Planck's black body
//! B(λ, T) = 2hc²/λ⁵ · 1/(exp(hc/(λ k T)) − 1). A parameter is either such a value or a
//! texture (an index into `Scene::textures`) evaluated at the surface point.

/// A spectral quantity as written in the scene file.
#[derive(Clone, Debug, PartialEq)]
pub enum Spectrum {
    /// Linear sRGB (from `<rgb>`).
    Rgb([f32; 3]),
    /// The same value at every wavelength (from `<float>`, or `<spectrum value="0.5">`).
    Uniform(f32),
    /// Piecewise-linear in wavelength (nm), wavelengths strictly increasing, ≥ 2 entries.
    Sampled { wavelengths: Vec<f32>, values: Vec<f32> },
    /// A black-body emitter of `temperature` kelvin (`<spectrum type="blackbody">`).
    Blackbody { temperature: f32 },
}

impl Spectrum {
    /// A piecewise-linear spectrum: ≥ 2 samples, wavelengths strictly increasing.
    pub fn sampled(wavelengths: Vec<f32>, values: Vec<f32>) -> Result<Spectrum, String> {
        if wavelengths.len() < 2 {
            return Err("a sampled spectrum needs at least two wavelength:value pairs".into());
        }
        if wavelengths.len() != values.len() {
            return Err(format!("{} wavelengths but {} values", wavelengths.len(), values.len()));
        }
        if wavelengths.windows(2).any(|w| w[1] <= w[0]) {
            return Err("wavelengths must be strictly increasing".into());
        }
        Ok(Spectrum::Sampled { wavelengths, values })
    }

    /// A single value standing for the whole spectrum (mean of RGB, mean of samples; for a
    /// black body 1), for summaries and for scalar parameters given as spectra.
    pub fn average(&self) -> f32 {
        match self {
            Spectrum::Rgb(c) => (c[0] + c[1] + c[2]) / 3.0,
            Spectrum::Uniform(v) => *v,
            Spectrum::Sampled { values, .. } => values.iter().sum::<f32>() / values.len().max(1) as f32,
            Spectrum::Blackbody { .. } => 1.0,
        }
    }
}

/// A spectral parameter: a value, or a texture evaluated at the shading point.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumParam {
    Value(Spectrum),
    /// Index into `Scene::textures`.
    Texture(usize),
}

impl SpectrumParam {
    pub fn uniform(v: f32) -> Self {
        SpectrumParam::Value(Spectrum::Uniform(v))
    }
    pub fn rgb(c: [f32; 3]) -> Self {
        SpectrumParam::Value(Spectrum::Rgb(c))
    }
}

/// A scalar parameter: a value, or a texture (its first channel) at the shading point.
#[derive(Clone, Debug, PartialEq)]
pub enum FloatParam {
    Value(f32),
    /// Index into `Scene::textures`.
    Texture(usize),
}
