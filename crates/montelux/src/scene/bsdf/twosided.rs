//! `twosided`: a one-sided BSDF made two-sided. The front BSDF on the side the normal points
//! to, the back one (the same if one is given) seen from behind with wi.z and wo.z mirrored.
//! At the top of a shape's BSDF the world resolves it into a front and a back material
//! (render/world.rs); nested in a wrapper it is evaluated here.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | (nested) | one or two bsdfs | — | the front (and back) BSDF |

use glam::{Vec2, Vec3};

use super::nested::{nested_bsdfs, BsdfContext};
use super::types::{Bsdf, BsdfSample, MaterialContext};
use crate::scene::error::SceneResult;
use crate::scene::properties::{Built, Properties};

/// The front BSDF, and the back one seen from behind (wi.z < 0) with wi.z and wo.z mirrored.
#[derive(Clone, Debug, PartialEq)]
pub struct TwoSided<B> {
    pub bsdfs: Box<[B; 2]>,
}

#[inline]
fn mirror(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

impl<B: Bsdf> Bsdf for TwoSided<B> {
    fn is_smooth(&self) -> bool {
        self.bsdfs[0].is_smooth() || self.bsdfs[1].is_smooth()
    }
    fn eval(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> Vec3 {
        if wi.z > 0.0 {
            self.bsdfs[0].eval(mc, wi, wo)
        } else {
            self.bsdfs[1].eval(mc, mirror(wi), mirror(wo))
        }
    }
    fn pdf(&self, mc: &MaterialContext, wi: Vec3, wo: Vec3) -> f32 {
        if wi.z > 0.0 {
            self.bsdfs[0].pdf(mc, wi, wo)
        } else {
            self.bsdfs[1].pdf(mc, mirror(wi), mirror(wo))
        }
    }
    fn sample(&self, mc: &MaterialContext, wi: Vec3, u1: f32, u2: Vec2) -> Option<BsdfSample> {
        if wi.z > 0.0 {
            self.bsdfs[0].sample(mc, wi, u1, u2)
        } else {
            self.bsdfs[1].sample(mc, mirror(wi), u1, u2).map(|s| BsdfSample { wo: mirror(s.wo), ..s })
        }
    }
}

/// The `twosided` plugin (parameters in the header).
pub fn from_properties<M>(props: &Properties, cx: &mut dyn BsdfContext<M>) -> SceneResult<Built<TwoSided<M>>> {
    let v = nested_bsdfs(props, cx, 2)?;
    let (f, b) = (v[0], *v.get(1).unwrap_or(&v[0]));
    Ok((|| Ok(TwoSided { bsdfs: Box::new([cx.material(f)?, cx.material(b)?]) }))())
}
