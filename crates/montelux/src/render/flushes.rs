//! The flushes of a render: the per-pixel sample indices at which the tiles' f64 windows are
//! folded into the film's store (film.rs). Floating-point sums depend on how they are
//! grouped, so the image is a function of the seed and options only if these points are:
//! they come from the options and the image size, never from the clock.
//!
//!   boundaries: the first pass's end f (2; 4 adaptive), every multiple of the span
//!   s = max(1, ⌈2¹⁸ / pixels⌉) (rounded up to even when adaptive), every convergence
//!   checkpoint of a target-error render (checkpoints.rs), and the goal.
//!
//! A span of about 2¹⁸ samples keeps the folds (some 50 ns a window pixel) a few per cent of the
//! work at 1 spp and far below it otherwise, while a pass (whole spans; the clock picks how
//! many) still ends within a second or so. A time limit may end a pass between boundaries:
//! such a render is reproducible only up to where the time stopped it.

use super::checkpoints::Checkpoints;

/// Samples per flush span (over the whole image).
pub const SPAN_SAMPLES: u64 = 1 << 18;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Flushes {
    first: u32,
    span: u32,
    goal: u32,
    checkpoints: Option<Checkpoints>,
}

impl Flushes {
    /// The boundaries of a render of `pixels` pixels up to the sample index `goal`.
    pub fn new(pixels: u64, goal: u32, adaptive: bool, checkpoints: Option<Checkpoints>) -> Flushes {
        let span = SPAN_SAMPLES.div_ceil(pixels.max(1)).clamp(1, 1 << 30) as u32;
        let span = if adaptive { span + (span & 1) } else { span };
        Flushes { first: if adaptive { 4 } else { 2 }, span, goal, checkpoints }
    }

    /// The smallest boundary above `reached` (the goal at most).
    pub fn next_after(&self, reached: u32) -> u32 {
        let mut next = (reached / self.span).saturating_add(1).saturating_mul(self.span);
        if reached < self.first {
            next = next.min(self.first);
        }
        if let Some(c) = self.checkpoints {
            let checkpoint = c.next_after(reached);
            if checkpoint > reached {
                next = next.min(checkpoint);
            }
        }
        next.min(self.goal).max(reached.saturating_add(1).min(self.goal))
    }

    /// The smallest boundary at or above `index` (the goal at most).
    pub fn round_up(&self, reached: u32, index: u32) -> u32 {
        let mut b = self.next_after(reached);
        while b < index && b < self.goal {
            b = self.next_after(b);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn render_flushes_are_fixed_by_the_options() {
        // a 16 × 16 film: spans of 1024 samples, the first pass's end, the goal
        let f = Flushes::new(256, 3000, false, None);
        let mut all = vec![f.next_after(0)];
        while *all.last().unwrap() < 3000 {
            all.push(f.next_after(*all.last().unwrap()));
        }
        assert_eq!(all, [2, 1024, 2048, 3000]);
        assert_eq!(f.round_up(2, 1500), 2048);
        assert_eq!(f.round_up(0, 1), 2);
        // checkpoints are boundaries; adaptive ones are even
        let c = Checkpoints::new(16, 512, true);
        let a = Flushes::new(1 << 19, 512, true, Some(c));
        let mut b = 0;
        while b < 512 {
            let n = a.next_after(b);
            assert!(n > b && n.is_multiple_of(2), "{b} → {n}");
            assert!(c.next_after(b) >= n, "no checkpoint is skipped: {b} → {n}");
            b = n;
        }
        assert_eq!(a.next_after(0), 2);
        assert_eq!(a.next_after(4), 6);
        assert_eq!(a.round_up(16, 20), 20);
        // an 8K film flushes after every sample
        assert_eq!(Flushes::new(7680 * 4320, 64, false, None).next_after(5), 6);
    }
}
