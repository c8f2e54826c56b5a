//! gltf-pace: make glTF 2.0 animation paths move at the speed an animator
//! means.
//!
//! The data flows one way:
//!
//! ```text
//! file ─read─▶ Asset ─tracks─▶ Track ─fit─▶ CubicPath ─measure─▶ ArcLengthMap
//!      ─retime─▶ TimeWarp ─emit─▶ Track ─write back─▶ Asset ─save─▶ file
//! ```
//!
//! The maths modules ([`curve`], [`arclen`], [`ease`], [`retime`]) never
//! see glTF types; [`gltf_io`] never does maths beyond copying numbers.

pub mod arclen;
#[cfg(feature = "cli")]
pub mod cli;
pub mod curve;
pub mod ease;
pub mod emit;
mod geometry;
pub mod gltf_io;
pub mod metrics;
mod numeric;
pub mod reparam;
pub mod retime;
pub mod siblings;
pub mod track;
