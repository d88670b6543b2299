//! The emitter plugins, one file each (the lights they describe are sampled and evaluated
//! by render/light/).

pub mod area;
pub mod constant;
pub mod directional;
pub mod envmap;
pub mod point;
pub mod spot;
