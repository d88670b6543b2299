//! Readers of scene and mesh files, one a format.
