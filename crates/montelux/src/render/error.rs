//! The renderer's error type, below everything that returns it (world, material building,
//! the estimators, the render loop).

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// A plugin or parameter the renderer does not evaluate yet.
    #[error("{0} is not supported yet")]
    Unsupported(String),
    /// A render option or probe argument out of range.
    #[error("{0}")]
    InvalidArgument(String),
    /// A pass stopped before it finished (Ctrl-C, or its runner gave up, spans.rs): the film
    /// keeps the passes before it.
    #[error("cancelled")]
    Cancelled,
}
