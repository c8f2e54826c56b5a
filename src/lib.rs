//! gltf-pace: make glTF 2.0 animation paths move at the speed an animator
//! means.
//!
//! [`reparam()`] re-times the translation channels of an [`Asset`] that are
//! paths (cameras, lights, objects) for constant speed or an ease, moves
//! what hangs on them with them, and leaves the rest (skeletons, jitter,
//! broken channels, anything it would play worse) as it was;
//! [`retime_track`] does the same for one [`Track`] on its own.
//!
//! ```
//! use gltf_pace::{reparam, Asset, Options, SaveOptions, Status};
//!
//! let mut asset = Asset::load("fixtures/camera_path.gltf".as_ref())?;
//! let report = reparam(&mut asset, &Options::default())?;
//! let camera = &report.channels[0];
//! assert_eq!(camera.status, Status::Retimed);
//! assert!(camera.moving_speed_dev_after.unwrap() < 1e-4); // was 0.86
//! let bytes = asset.to_bytes(true)?; // a GLB, for a pipeline
//! assert_eq!(&bytes[..4], b"glTF");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The data flows one way, one module a stage:
//!
//! ```text
//! file ─read─▶ Asset ─tracks─▶ Track ─fit─▶ CubicPath ─measure─▶ ArcLengthMap
//!      ─retime─▶ TimeWarp ─emit─▶ Track ─write back─▶ Asset ─save─▶ file
//! ```
//!
//! ([`gltf_io`], [`track`], [`curve`], [`arclen`], [`retime`] with
//! [`ease`], [`emit`], then [`gltf_io`] again; [`metrics`] plays the
//! result as a player does.) The maths modules never see glTF types;
//! [`gltf_io`] never does maths beyond copying numbers. The command line
//! is `gltf_pace::cli` (the default feature `cli`).

pub use gltf_io::{Asset, Buffers, IoError, SaveOptions};
pub use reparam::{
    reparam, retime_track, ChannelReport, Options, Reason, ReparamError, Report, Retimed, Status,
};
pub use targets::Targets;
pub use track::{Interpolation, TargetPath, Track};

pub mod arclen;
#[cfg(feature = "cli")]
pub mod cli;
pub mod curve;
pub mod ease;
pub mod emit;
mod geometry;
pub mod gltf_io;
pub mod metrics;
mod names;
mod numeric;
mod orient;
#[cfg(feature = "cli")]
mod plot;
pub mod reparam;
pub mod retime;
pub mod siblings;
mod space;
mod targets;
pub mod track;
