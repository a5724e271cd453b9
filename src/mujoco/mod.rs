//! Safe wrapper over Debian's MuJoCo 2.2 C library; the only module with `unsafe` code.
mod arrays;
mod callbacks;
mod data;
mod error;
pub(crate) mod ffi;
mod model;
pub mod render;

pub use arrays::{ArrayValues, ModelArray};
pub use data::{Data, PhysicsState};
pub use error::MjError;
pub use model::{check_version, header_version, library_version, version_string, Model, ObjKind};
