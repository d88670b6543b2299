//! `constvolume` (skeleton).

use super::Volume;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<Volume> {
    Ok(Volume::constant(glam::Vec3::ONE))
}
