//! Reading, editing and writing glTF: decoding, URIs, round trips, streaming, compression, corpora, mutations and playback.

#[path = "../common/mod.rs"]
mod common;

mod corpus;
mod decode;
mod edit;
mod gltf_crate;
mod meshopt;
mod mutation;
mod play;
mod roundtrip;
mod stream;
mod uri;
