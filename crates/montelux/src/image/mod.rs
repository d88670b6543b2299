//! Images: EXR, PNG and PFM reading and writing, tone mapping.
