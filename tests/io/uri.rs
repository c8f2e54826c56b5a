//! URI resolution: escape attempts are refused with an error naming the
//! buffer or image; a relative URI into a subfolder works, also after
//! conversion (the output is self-contained).

use crate::common;

use gltf_pace::gltf_io::{Asset, IoError, SaveOptions};
use std::path::Path;

fn write_asset(
    dir: &Path,
    name: &str,
    buffer_uri: &str,
    image_uri: Option<&str>,
) -> std::path::PathBuf {
    let image = image_uri.map_or(String::new(), |u| format!(r#","images":[{{"uri":"{u}"}}]"#));
    let text = format!(
        r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"uri":"{buffer_uri}","byteLength":4}}]{image}}}"#
    );
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write asset");
    p
}

#[test]
fn escape_attempts_are_refused() {
    let root = tempfile::tempdir().expect("tempdir");
    let inner = root.path().join("inner");
    std::fs::create_dir(&inner).expect("mkdir");
    std::fs::write(root.path().join("outside.bin"), [1u8, 2, 3, 4]).expect("write");
    std::fs::write(inner.join("ok.bin"), [1u8, 2, 3, 4]).expect("write");
    let abs = root.path().join("outside.bin").display().to_string();
    let cases = [
        "../outside.bin",
        "sub/../../outside.bin",
        abs.as_str(),
        "file:///etc/passwd",
        "file:../outside.bin",
        "https://example.com/x.bin",
        "%FF.bin",
        "ok%2.bin",
        "..%2Foutside.bin",
        "%2E%2E/outside.bin",
        "..%5Coutside.bin",
        ".",
    ];
    for uri in cases {
        let p = write_asset(&inner, "a.gltf", uri, None);
        match Asset::load(&p) {
            Err(IoError::Uri { place, .. }) => assert_eq!(place, "buffers[0].uri", "{uri}"),
            Err(other) => panic!("{uri}: wrong error {other}"),
            Ok(_) => panic!("{uri} was accepted"),
        }
        // an image is not needed to re-time: it is never read, its
        // reference is kept as written, and a warning names it
        let p = write_asset(&inner, "b.gltf", "ok.bin", Some(uri));
        let a = Asset::load(&p).unwrap_or_else(|e| panic!("image {uri}: {e}"));
        let w = a.load_warnings();
        assert!(
            w.len() == 1 && w[0].contains("images[0].uri"),
            "{uri}: {w:?}"
        );
        let out = root.path().join("out");
        std::fs::create_dir_all(&out).expect("mkdir");
        a.save(&out.join("b.gltf"), &Default::default())
            .expect("save");
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("b.gltf")).expect("read"))
                .expect("json");
        assert_eq!(doc["images"][0]["uri"], uri, "kept as written");
        assert_eq!(
            std::fs::read_dir(&out).expect("ls").count(),
            2,
            "{uri}: only b.gltf and b.bin"
        );
        std::fs::remove_dir_all(&out).expect("rm");
    }
    // A folder is not a regular file.
    std::fs::create_dir(inner.join("dir.bin")).expect("mkdir");
    let p = write_asset(&inner, "c.gltf", "dir.bin", None);
    assert!(matches!(Asset::load(&p), Err(IoError::Uri { .. })));
}

#[cfg(unix)]
#[test]
fn symlink_out_of_the_folder_is_refused() {
    let root = tempfile::tempdir().expect("tempdir");
    let inner = root.path().join("inner");
    std::fs::create_dir(&inner).expect("mkdir");
    std::fs::write(root.path().join("secret.bin"), [9u8; 4]).expect("write");
    std::os::unix::fs::symlink(root.path().join("secret.bin"), inner.join("link.bin"))
        .expect("symlink");
    let p = write_asset(&inner, "a.gltf", "link.bin", None);
    assert!(matches!(Asset::load(&p), Err(IoError::Uri { .. })));
}

#[test]
fn relative_uri_into_a_subfolder_works_and_survives_conversion() {
    let dir = tempfile::tempdir().expect("tempdir");
    let sub = dir.path().join("sub dir");
    std::fs::create_dir(&sub).expect("mkdir");
    std::fs::write(sub.join("data.bin"), [1u8, 2, 3, 4, 5, 6]).expect("write");
    // A 1×1 PNG (signature is all the validator's mime check reads first).
    let png = std::fs::read(common::fixture("pixel.png")).expect("pixel.png");
    std::fs::write(sub.join("tex.png"), &png).expect("write");
    let p = write_asset(
        dir.path(),
        "a.gltf",
        "sub%20dir/data.bin",
        Some("sub%20dir/tex.png"),
    );
    let a = Asset::load(&p).expect("subfolder URI");
    assert_eq!(
        a.read_buffer(0).expect("read"),
        Some(vec![1u8, 2, 3, 4]),
        "at most byteLength bytes read"
    );

    let out = tempfile::tempdir().expect("tempdir");
    a.save(&out.path().join("b.gltf"), &SaveOptions::default())
        .expect("save");
    assert_eq!(
        std::fs::read(out.path().join("sub dir/tex.png")).expect("copied image"),
        png
    );
    assert_eq!(
        std::fs::read(out.path().join("b.bin")).expect("bin"),
        [1u8, 2, 3, 4]
    );
    let b = Asset::load(&out.path().join("b.gltf")).expect("reload");
    assert_eq!(b.document()["images"], a.document()["images"]);
    a.save(&out.path().join("c.glb"), &SaveOptions::default())
        .expect("save glb");
    assert!(Asset::load(&out.path().join("c.glb")).is_ok());
    a.save(
        &out.path().join("e.gltf"),
        &SaveOptions::default().with_buffers(gltf_pace::gltf_io::Buffers::Embed),
    )
    .expect("embed");
    let e = Asset::load(&out.path().join("e.gltf")).expect("reload embedded");
    let uri = e.document()["images"][0]["uri"].as_str().expect("uri");
    assert!(uri.starts_with("data:image/png;base64,"), "{uri}");
    let report = common::validate(&out.path().join("e.gltf"));
    assert_eq!(report.num_errors, 0, "{:?}", report.errors());
}

#[test]
fn buffer_file_shorter_than_byte_length_is_an_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("short.bin"), [1u8, 2]).expect("write");
    let p = write_asset(dir.path(), "a.gltf", "short.bin", None);
    let err = Asset::load(&p).expect_err("short buffer").to_string();
    assert!(
        err.contains("buffers[0].uri") && err.contains("byteLength 4"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn fifo_input_and_fifo_buffer_are_refused_without_blocking() {
    let dir = tempfile::tempdir().expect("tempdir");
    let fifo = dir.path().join("pipe.bin");
    let status = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo");
    assert!(status.success());
    assert!(matches!(Asset::load(&fifo), Err(IoError::Read { .. })));
    let p = write_asset(dir.path(), "a.gltf", "pipe.bin", None);
    assert!(matches!(Asset::load(&p), Err(IoError::Uri { .. })));
    assert!(matches!(Asset::load(dir.path()), Err(IoError::Read { .. })));
}
