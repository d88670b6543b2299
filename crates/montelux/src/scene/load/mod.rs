//! The reader of Mitsuba 3's XML scene files (syntax, references, defaults, includes,
//! transforms; the plugins read their own parameters).

pub mod mitsuba_xml;

pub use super::load_options::{Interrupt, LoadOptions};

#[cfg(test)]
mod hostile_tests;
