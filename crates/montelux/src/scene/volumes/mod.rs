//! Volumes: a value (one or three channels) at every point of space, Mitsuba 3's
//! `<volume>` plugins (`constvolume`, `gridvolume`). Media read their extinction, albedo
//! and blend weights from them. (Skeleton: filled in by the volumes work.)

pub mod constvolume;
pub mod gridvolume;

use std::sync::Arc;

use glam::{Affine3A, Vec3};

use crate::geometry::Bounds3;
use crate::scene::error::SceneResult;
use crate::scene::properties::{BuildContext, Properties};

/// A grid of voxels (gridvolume.rs).
#[derive(Debug, PartialEq)]
pub struct GridVolume;

/// A volume as the renderer evaluates it.
#[derive(Clone, Debug, PartialEq)]
pub enum Volume {
    /// The same value everywhere, in the unit cube mapped by `to_local`'s inverse.
    Const { value: Vec3, to_local: Affine3A },
    Grid(Arc<GridVolume>),
}

impl Volume {
    /// A constant volume over the unit cube.
    pub fn constant(value: Vec3) -> Volume {
        Volume::Const { value, to_local: Affine3A::IDENTITY }
    }
    /// The value at world point p (three channels; a one-channel grid gives it in all three).
    pub fn eval(&self, _p: Vec3) -> Vec3 {
        match self {
            Volume::Const { value, .. } => *value,
            Volume::Grid(_) => unimplemented!(),
        }
    }
    /// One value at p (Mitsuba's `eval_1`).
    pub fn eval_1(&self, p: Vec3) -> f32 {
        let v = self.eval(p);
        0.212671 * v.x + 0.715160 * v.y + 0.072169 * v.z
    }
    /// The largest value of any channel anywhere.
    pub fn max(&self) -> f32 {
        match self {
            Volume::Const { value, .. } => value.max_element(),
            Volume::Grid(_) => unimplemented!(),
        }
    }
    /// World → the volume's unit cube.
    pub fn to_local(&self) -> Affine3A {
        match self {
            Volume::Const { to_local, .. } => *to_local,
            Volume::Grid(_) => unimplemented!(),
        }
    }
    /// The world-space box of the unit cube.
    pub fn bbox(&self) -> Bounds3 {
        unimplemented!()
    }
    /// Whether it is the same everywhere.
    pub fn is_constant(&self) -> bool {
        matches!(self, Volume::Const { .. })
    }
}

/// A volume-valued parameter: a number, `<rgb>`, `<spectrum>` (constant) or a nested /
/// referenced `<volume>`; `default` (grey) when absent.
pub fn volume_param(props: &Properties, cx: &mut dyn BuildContext, name: &str, default: f32) -> SceneResult<Volume> {
    let _ = (props, cx, name);
    Ok(Volume::constant(Vec3::splat(default)))
}
