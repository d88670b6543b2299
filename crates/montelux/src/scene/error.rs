//! Errors of scene loading: each names the file, and where known the line and the element,
//! so a user can find the problem in their own file.

use std::fmt;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    pub file: Option<PathBuf>,
    pub line: Option<usize>,
    /// The element or record at fault, e.g. `<bsdf type="foo">` or `vertex 12`.
    pub element: Option<String>,
    pub message: String,
}

impl SceneError {
    pub fn new(message: impl Into<String>) -> Self {
        SceneError { file: None, line: None, element: None, message: message.into() }
    }
    pub fn in_file(mut self, file: impl AsRef<Path>) -> Self {
        if self.file.is_none() {
            self.file = Some(file.as_ref().to_path_buf());
        }
        self
    }
    pub fn at_line(mut self, line: usize) -> Self {
        if self.line.is_none() {
            self.line = Some(line);
        }
        self
    }
    pub fn at_element(mut self, element: impl Into<String>) -> Self {
        if self.element.is_none() {
            self.element = Some(element.into());
        }
        self
    }
    /// An I/O failure on `file`.
    pub fn io(file: impl AsRef<Path>, e: std::io::Error) -> Self {
        SceneError::new(format!("cannot read: {e}")).in_file(file)
    }
    /// Loading was stopped by its interrupt check (`load_options`): Ctrl-C, a
    /// KeyboardInterrupt.
    pub fn interrupted() -> Self {
        SceneError::new(INTERRUPTED)
    }
    /// Whether this is [`SceneError::interrupted`] (wherever it was raised).
    pub fn is_interrupted(&self) -> bool {
        self.message == INTERRUPTED
    }
}

/// The message of an interrupted load.
const INTERRUPTED: &str = "interrupted: loading stopped";

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (&self.file, self.line) {
            (Some(p), Some(l)) => write!(f, "{}:{l}: ", p.display())?,
            (Some(p), None) => write!(f, "{}: ", p.display())?,
            (None, Some(l)) => write!(f, "line {l}: ",)?,
            (None, None) => {}
        }
        if let Some(e) = &self.element {
            write!(f, "{e}: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

pub type SceneResult<T> = Result<T, SceneError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_names_file_line_and_element() {
        let e = SceneError::new("unknown plugin").at_element("<bsdf type=\"foo\">").at_line(12).in_file("a/scene.xml");
        assert_eq!(e.to_string(), "a/scene.xml:12: <bsdf type=\"foo\">: unknown plugin");
    }
}
