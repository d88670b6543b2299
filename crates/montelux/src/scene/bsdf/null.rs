//! `null`: an invisible interface. Light passes straight through: a Dirac lobe wo = −wi of
//! weight 1, nothing reflected (eval and pdf 0); e.g. to bound media. Its dispatch is in
//! scene/material.rs (`Material::Null`).
//!
//! No parameters.

use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// The `null` plugin: reads nothing.
pub fn from_properties(_props: &Properties, _cx: &mut dyn BuildContext) -> SceneResult<()> {
    Ok(())
}
