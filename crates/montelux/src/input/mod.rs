//! Untrusted input: what every reader of a user's file (scene XML, meshes, spectra, images)
//! shares — reading a file within bounds ([`bounded`]) and quoting its contents in an error
//! message without echoing them ([`excerpt`]).

pub mod bounded;
pub mod excerpt;
pub mod tensor_file;

pub use bounded::{read_bounded, read_text_bounded};
pub use excerpt::{excerpt, excerpt_bytes};
