//! How a scene is loaded: the `$name` parameters that override its `<default>`s, and an
//! interrupt check the readers poll, so that a long load (10⁶ elements, a large mesh) can be
//! stopped — by Ctrl-C in the CLI, by a KeyboardInterrupt in Python.
//!
//! The check is polled every [`POLL_EVERY`] XML elements, mesh records (PLY vertices and
//! faces, OBJ lines) or built objects, and between inflated chunks of a `.serialized` mesh;
//! when it returns true, loading stops with [`SceneError::interrupted`] naming the file
//! (and the line) it was reading. Parsing the XML text itself (roxmltree, linear and fast)
//! and tobj's pass over an OBJ file are not interrupted midway.

use std::sync::atomic::{AtomicBool, Ordering};

use super::error::{SceneError, SceneResult};

/// Elements, records or objects between two polls of the interrupt check.
pub const POLL_EVERY: usize = 4096;

/// What to poll: nothing, a flag (set by a signal handler), or a function (true: stop).
#[derive(Clone, Copy, Default)]
pub struct Interrupt<'a> {
    check: Check<'a>,
}

#[derive(Clone, Copy, Default)]
enum Check<'a> {
    #[default]
    Never,
    Flag(&'a AtomicBool),
    Call(&'a dyn Fn() -> bool),
}

impl<'a> Interrupt<'a> {
    /// Never interrupted.
    pub const NEVER: Interrupt<'static> = Interrupt { check: Check::Never };

    /// Interrupted once `flag` is set (e.g. by a Ctrl-C handler).
    pub fn flag(flag: &'a AtomicBool) -> Interrupt<'a> {
        Interrupt { check: Check::Flag(flag) }
    }

    /// Interrupted when `f` returns true (it may do more, e.g. check Python's signals).
    pub fn call(f: &'a dyn Fn() -> bool) -> Interrupt<'a> {
        Interrupt { check: Check::Call(f) }
    }

    /// Err([`SceneError::interrupted`]) if the check says stop.
    pub fn check(&self) -> SceneResult<()> {
        let stop = match self.check {
            Check::Never => false,
            Check::Flag(f) => f.load(Ordering::Relaxed),
            Check::Call(f) => f(),
        };
        if stop {
            Err(SceneError::interrupted())
        } else {
            Ok(())
        }
    }

    /// [`check`](Self::check) when `i` is a multiple of [`POLL_EVERY`] (the i-th element).
    #[inline]
    pub fn every(&self, i: usize) -> SceneResult<()> {
        if i.is_multiple_of(POLL_EVERY) {
            self.check()
        } else {
            Ok(())
        }
    }
}

/// Options of [`load_file_with`](crate::scene::load_file_with) and the readers behind it.
#[derive(Clone, Copy, Default)]
pub struct LoadOptions<'a> {
    /// `(name, value)` pairs overriding the scene's `<default>`s (`mitsuba -D name=value`).
    /// Each must be used — substituted as `$name` or named by a `<default>` — or loading
    /// fails naming it and the parameters the scene declares (as Mitsuba 3 does).
    pub params: &'a [(String, String)],
    /// Polled while loading; see the module header.
    pub interrupt: Interrupt<'a>,
}

impl<'a> LoadOptions<'a> {
    /// The given parameters, never interrupted.
    pub fn new(params: &'a [(String, String)]) -> LoadOptions<'a> {
        LoadOptions { params, interrupt: Interrupt::NEVER }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interrupts_poll_their_check() {
        assert!(Interrupt::NEVER.check().is_ok());
        let flag = AtomicBool::new(false);
        let i = Interrupt::flag(&flag);
        assert!(i.check().is_ok());
        flag.store(true, Ordering::Relaxed);
        assert!(i.check().unwrap_err().is_interrupted());
        // `every` polls only every POLL_EVERY-th call
        assert!(i.every(1).is_ok() && i.every(POLL_EVERY + 1).is_ok());
        assert!(i.every(POLL_EVERY).is_err() && i.every(0).is_err());
        let calls = std::cell::Cell::new(0);
        let f = || {
            calls.set(calls.get() + 1);
            calls.get() > 2
        };
        let i = Interrupt::call(&f);
        assert!(i.check().is_ok() && i.check().is_ok() && i.check().is_err());
    }
}
