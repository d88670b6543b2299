//! `blendphase` (skeleton).

use super::Phase;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<Phase> {
    Ok(Phase::Isotropic)
}
