//! The convergence checkpoints of a target-error render: the per-pixel sample indices at
//! which the render loop tests convergence (and, adaptive, retires converged pixels). They
//! depend on the options alone, never on the clock, so which samples every pixel gets is a
//! function of (seed, options): the render is reproducible, on any number of threads.
//!
//!   c₀ = min(min_spp, goal),   c_{k+1} = min(c_k + ⌈c_k / 4⌉, goal)
//!
//! (adaptive: every c_k rounded up to even, as samples come in image/pilot pairs; the goal
//! is then 2·max_spp, even). A geometric schedule keeps the tests few (about
//! 3.1·log₂(goal/c₀) of them) while a render that converges just after a checkpoint draws at
//! most 25 % more samples than it needed (doubling would allow 100 %). Passes are sized by
//! the clock in between, but each ends at the next checkpoint at the latest.

/// The schedule for one render.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Checkpoints {
    first: u32,
    goal: u32,
    even: bool,
}

impl Checkpoints {
    /// Checkpoints from `min_spp` up to `goal` (both in sample indices); `even` for adaptive
    /// renders. A goal of 0 has none.
    pub fn new(min_spp: u32, goal: u32, even: bool) -> Checkpoints {
        let c = Checkpoints { first: 0, goal, even };
        Checkpoints { first: c.round(min_spp.max(1)), ..c }
    }

    #[inline]
    fn round(&self, c: u32) -> u32 {
        let c = if self.even { c.saturating_add(c & 1) } else { c };
        c.min(self.goal)
    }

    /// The first checkpoint: convergence is trusted from here on.
    pub fn first(&self) -> u32 {
        self.first
    }

    /// The smallest checkpoint above `reached` (the goal once past the last).
    pub fn next_after(&self, reached: u32) -> u32 {
        let mut c = self.first;
        while c <= reached && c < self.goal {
            c = self.round(c.saturating_add(c.div_ceil(4)));
        }
        c.max(self.first)
    }

    /// Whether `reached` is a checkpoint.
    pub fn is_checkpoint(&self, reached: u32) -> bool {
        reached >= self.first && (reached == self.goal || self.next_after(reached.saturating_sub(1)) == reached)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(c: &Checkpoints) -> Vec<u32> {
        let mut out = vec![c.first()];
        while *out.last().unwrap() < c.goal {
            out.push(c.next_after(*out.last().unwrap()));
        }
        out
    }

    #[test]
    fn render_checkpoints_grow_by_a_quarter_up_to_the_goal() {
        let c = Checkpoints::new(16, 256, false);
        assert_eq!(all(&c), [16, 20, 25, 32, 40, 50, 63, 79, 99, 124, 155, 194, 243, 256]);
        let a = Checkpoints::new(16, 512, true);
        let v = all(&a);
        assert!(v.iter().all(|c| c % 2 == 0), "{v:?}");
        assert_eq!(&v[..6], [16, 20, 26, 34, 44, 56]);
        assert_eq!(*v.last().unwrap(), 512);
        // every checkpoint is one, and nothing between two is
        for w in v.windows(2) {
            assert!(a.is_checkpoint(w[0]) && a.is_checkpoint(w[1]));
            assert!((w[0] + 1..w[1]).all(|r| !a.is_checkpoint(r) && a.next_after(r) == w[1]));
        }
        assert!(!a.is_checkpoint(4) && a.next_after(0) == 16 && a.next_after(4) == 16);
        // at most 25 % past any sample count from the first checkpoint on
        for r in 16..512u32 {
            let n = a.next_after(r);
            assert!(n > r && (n - r) as f64 <= 0.25 * r as f64 + 2.0, "{r} → {n}");
        }
    }

    #[test]
    fn render_checkpoints_edge_cases() {
        // min_spp above the goal: one checkpoint, the goal
        assert_eq!(all(&Checkpoints::new(100, 8, false)), [8]);
        // min_spp 0 or 1: from 1 (2 when adaptive)
        assert_eq!(&all(&Checkpoints::new(0, 10, false))[..4], [1, 2, 3, 4]);
        assert_eq!(&all(&Checkpoints::new(1, 10, true))[..3], [2, 4, 6]);
        // the largest goal does not overflow
        let big = Checkpoints::new(16, u32::MAX - 1, true);
        assert_eq!(big.next_after(u32::MAX - 2), u32::MAX - 1);
        assert!(all(&big).len() < 100);
    }
}
