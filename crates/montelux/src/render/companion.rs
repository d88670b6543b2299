//! Companion films: a further film of a render (outputs.rs) whose every sample is a function
//! of the main film's sample, so it can be filled in the main film's own pass instead of a
//! pass of its own (which would trace every path again). So far `moment`'s films of its
//! first nested integrator n₁ (whose R G B are the main film): the XYZ of each sample,
//!   X = M·L,   and its per-channel square (M·L)²   (M: Mitsuba's sRGB → XYZ matrix),
//! where L is the main film's sample before the filter weight (the sensor's weight
//! included), the weight applied after, as `Method::radiance` computes them in a pass of
//! their own: the same numbers, so the same film to the bit (tested, render/tests.rs).

use glam::Vec3;

use super::method::{moment_of, Method};
use super::outputs::Channels;

/// How a companion film's sample follows from the main film's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Companion {
    /// `moment`'s first moment of the main estimator: its XYZ.
    Xyz,
    /// Its second moment: the XYZ squared, channel by channel.
    XyzSquared,
}

impl Companion {
    /// The companion that further film `pass` is of a main film rendered by `main`, if any.
    pub fn of(main: &Method, pass: &Method) -> Option<Companion> {
        match pass {
            Method::Moment { nested, square } if **nested == *main => Some(if *square { Companion::XyzSquared } else { Companion::Xyz }),
            _ => None,
        }
    }

    /// The further films of `channels` that are companions of the main film rendered by
    /// `main`: (pass index, companion), in pass order.
    pub fn of_render(main: &Method, channels: &Channels) -> Vec<(usize, Companion)> {
        channels.passes.iter().enumerate().filter_map(|(k, p)| Companion::of(main, &p.method).map(|c| (k, c))).collect()
    }

    /// The companion's sample from the main film's sample `l` (before the filter weight).
    #[inline]
    pub fn value(self, l: Vec3) -> Vec3 {
        moment_of(l, self == Companion::XyzSquared)
    }
}
