//! Scenes: what a scene file describes (shapes, materials, emitters, textures, the sensor
//! and film, the sampler and integrator settings), loaded into one `Scene`.

pub mod bsdf;
pub mod builtin;
pub mod color;
pub mod description;
pub mod emitters;
pub mod error;
pub mod films;
pub mod fingerprint;
pub mod integrators;
pub mod load;
pub mod load_options;
pub mod media;
pub mod mesh_attribute;
pub mod meshes;
pub mod open;
pub mod phase;
pub mod properties;
pub mod registry;
pub mod rfilters;
pub mod samplers;
pub mod sensor;
pub mod sensors;
pub mod settings;
pub mod shapes;
pub mod spectra;
pub mod spectrum;
pub mod studio;
pub mod texture;
pub mod textures;
pub mod volumes;

pub use bsdf::types::{Bsdf, BsdfSample, MaterialContext};
pub use description::{Scene, SceneBsdf, SceneGroup, SceneInstance, SceneMedium, SceneShape, SceneSummary, SceneTexture};
pub use error::{SceneError, SceneResult};
pub use integrators::Integrator;
pub use load::mitsuba_xml::load_string;
pub use load_options::{Interrupt, LoadOptions};
pub use open::{load_file, load_file_with};
pub use properties::Origin;
pub use registry::{Emitter, Material};
pub use sensor::{Camera, Film, RFilter, Sensor};
pub use settings::{Sampler, SamplerKind};
pub use spectrum::{FloatParam, Spectrum, SpectrumParam};
