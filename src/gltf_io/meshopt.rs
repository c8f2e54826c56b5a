//! Decoding of buffer views compressed with `EXT_meshopt_compression`
//! (KhronosGroup/glTF, `extensions/2.0/Vendor/EXT_meshopt_compression/
//! README.md`: "JSON schema updates" for the layout rules, Appendix A for
//! the bitstreams, Appendix B for the filters), as gltfpack `-c`/`-cc`
//! writes them.
//!
//! The bitstreams are decoded by meshoptimizer itself, through the
//! `meshopt` crate's FFI (`meshopt_decodeVertexBuffer`,
//! `meshopt_decodeIndexBuffer`, `meshopt_decodeIndexSequence`,
//! `meshopt_decodeFilter{Oct,Quat,Exp}`); its decoders are documented as
//! safe for untrusted input once their preconditions hold, and those
//! preconditions (which are C `assert`s, aborting the process in a debug
//! build) are all checked here first by [`decoded_size`]: stride and count
//! rules per mode and filter, and a decoded size the compressed bytes can
//! really produce ([`MAX_EXPANSION`]), so nothing is allocated on the word
//! of a declared count alone.

use meshopt::ffi;

/// The extension's `mode`: which bitstream the compressed bytes hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// `"ATTRIBUTES"`: byte-wise deltas of elements (vertex and animation
    /// data), Appendix A "Mode 0".
    Attributes,
    /// `"TRIANGLES"`: triangle-list indices, "Mode 1".
    Triangles,
    /// `"INDICES"`: any other index sequence, "Mode 2".
    Indices,
}

impl Mode {
    /// Parses the JSON string.
    pub(crate) fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "ATTRIBUTES" => Self::Attributes,
            "TRIANGLES" => Self::Triangles,
            "INDICES" => Self::Indices,
            _ => return None,
        })
    }
}

/// The extension's `filter`: a transform applied to each element after
/// an `ATTRIBUTES` decode (Appendix B).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Filter {
    /// `"NONE"` (the default): the decoded bytes are the data.
    None,
    /// `"OCTAHEDRAL"`: unit vectors, 4 or 8 bytes per element.
    Octahedral,
    /// `"QUATERNION"`: rotations, 8 bytes (four i16) per element.
    Quaternion,
    /// `"EXPONENTIAL"`: f32 values as 24-bit mantissa and 8-bit exponent.
    Exponential,
}

impl Filter {
    /// Parses the JSON string.
    pub(crate) fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "NONE" => Self::None,
            "OCTAHEDRAL" => Self::Octahedral,
            "QUATERNION" => Self::Quaternion,
            "EXPONENTIAL" => Self::Exponential,
            _ => return None,
        })
    }
}

/// Most bytes one compressed byte can decode to, over all three modes.
/// The attribute codec (version 0, the only one the extension allows)
/// spends at least one header byte per 64 output bytes (2 header bits per
/// group of 16 one-byte deltas, blocks of at most 256 elements) plus a
/// 32-byte tail; triangles take at least one code byte per 3 indices (at
/// most 12 bytes); index sequences at least one byte per index (at most 4
/// bytes). So a `count × byteStride` above 64 × the compressed length
/// cannot come from a valid stream, and refusing it refuses no real file.
pub(crate) const MAX_EXPANSION: usize = 64;

/// The header byte of an attribute stream: 0xa0, codec version 0
/// (Appendix A "Mode 0"; version 1 belongs to `KHR_meshopt_compression`).
const ATTRIBUTES_HEADER: u8 = 0xa0;

/// Checks the extension's layout rules ("JSON schema updates") and the
/// decoded size against [`MAX_EXPANSION`], before anything is read or
/// allocated. Returns `count × stride`, the decoded size in bytes.
pub(crate) fn decoded_size(
    mode: Mode,
    filter: Filter,
    count: usize,
    stride: usize,
    compressed_len: usize,
) -> Result<usize, String> {
    match mode {
        Mode::Attributes => {
            if stride == 0 || stride % 4 != 0 || stride > 256 {
                return Err(format!(
                    "byteStride {stride} of mode ATTRIBUTES must be a multiple of 4 in 4..=256"
                ));
            }
        }
        Mode::Triangles | Mode::Indices => {
            let name = if mode == Mode::Triangles {
                "TRIANGLES"
            } else {
                "INDICES"
            };
            if stride != 2 && stride != 4 {
                return Err(format!("byteStride {stride} of mode {name} must be 2 or 4"));
            }
            if filter != Filter::None {
                return Err(format!("mode {name} allows no filter, not {filter:?}"));
            }
            if mode == Mode::Triangles && count % 3 != 0 {
                return Err(format!(
                    "count {count} of mode TRIANGLES is not a multiple of 3"
                ));
            }
        }
    }
    match filter {
        Filter::Octahedral if stride != 4 && stride != 8 => {
            return Err(format!(
                "byteStride {stride} of filter OCTAHEDRAL must be 4 or 8"
            ))
        }
        Filter::Quaternion if stride != 8 => {
            return Err(format!(
                "byteStride {stride} of filter QUATERNION must be 8"
            ))
        }
        _ => {}
    }
    let size = count
        .checked_mul(stride)
        .ok_or_else(|| format!("count {count} × byteStride {stride} overflows"))?;
    if size > compressed_len.saturating_mul(MAX_EXPANSION) {
        return Err(format!(
            "count {count} × byteStride {stride} = {size} bytes cannot be decoded from \
             {compressed_len} compressed bytes (the codecs expand at most {MAX_EXPANSION}×)"
        ));
    }
    Ok(size)
}

/// Runs the decoder of `mode` on `compressed`, writing `count` elements
/// of `stride` bytes into `dst`; errors with what the decoder's status
/// means.
///
/// # Safety
/// `dst` holds at least `count × stride` bytes, and [`decoded_size`]
/// accepted `mode`, `count` and `stride`.
unsafe fn decode_stream(
    mode: Mode,
    (count, stride): (usize, usize),
    compressed: &[u8],
    dst: *mut std::ffi::c_void,
) -> Result<(), String> {
    // SAFETY: `dst` holds at least `count × stride` bytes (the caller's
    // promise); `compressed` is a live slice of the given length; the
    // preconditions the decoders assert (ATTRIBUTES: 0 < stride ≤ 256,
    // stride % 4 == 0; TRIANGLES: count % 3 == 0; both index modes:
    // stride 2 or 4) were checked by `decoded_size`. The decoders read
    // only inside `compressed` and write only `count × stride` bytes of
    // `dst`, whatever the bytes are.
    let rc = unsafe {
        match mode {
            Mode::Attributes => ffi::meshopt_decodeVertexBuffer(
                dst,
                count,
                stride,
                compressed.as_ptr(),
                compressed.len(),
            ),
            Mode::Triangles => ffi::meshopt_decodeIndexBuffer(
                dst,
                count,
                stride,
                compressed.as_ptr(),
                compressed.len(),
            ),
            Mode::Indices => ffi::meshopt_decodeIndexSequence(
                dst,
                count,
                stride,
                compressed.as_ptr(),
                compressed.len(),
            ),
        }
    };
    match rc {
        0 => Ok(()),
        -1 => Err("compressed stream has an unknown header or codec version".into()),
        -2 => Err(format!(
            "compressed stream of {} bytes is too short for {count} elements of {stride} bytes",
            compressed.len()
        )),
        -3 => Err(format!(
            "compressed stream of {} bytes has bytes left over after {count} elements of {stride} bytes",
            compressed.len()
        )),
        rc => Err(format!("compressed stream is corrupt (decoder error {rc})")),
    }
}

/// Decodes one compressed buffer view: `compressed` (the extension's byte
/// range) to `count × stride` bytes, the filter applied. Errors, naming
/// the fault, on any rule [`decoded_size`] checks and on a bitstream the
/// decoder rejects (bad header, truncated, trailing bytes); never panics.
pub(crate) fn decode_view(
    mode: Mode,
    filter: Filter,
    count: usize,
    stride: usize,
    compressed: &[u8],
) -> Result<Vec<u8>, String> {
    let size = decoded_size(mode, filter, count, stride, compressed.len())?;
    if compressed.is_empty() {
        return Err("has no compressed bytes (byteLength 0)".into());
    }
    if mode == Mode::Attributes && compressed[0] != ATTRIBUTES_HEADER {
        return Err(format!(
            "attribute stream header is 0x{:02x}, not 0x{ATTRIBUTES_HEADER:02x} (codec version 0)",
            compressed[0]
        ));
    }
    if count == 0 {
        return Ok(Vec::new());
    }
    // u32 words so the filters' i16/u32 views of the buffer are aligned
    let mut words = vec![0u32; size.div_ceil(4)];
    let dst = words.as_mut_ptr().cast::<std::ffi::c_void>();
    // SAFETY: `words` holds `size` = `count × stride` bytes, and
    // `decoded_size` accepted the mode, count and stride.
    unsafe { decode_stream(mode, (count, stride), compressed, dst)? };
    // SAFETY: `dst` holds `count` elements of `stride` bytes, aligned to 4;
    // the stride rules of each filter (OCTAHEDRAL 4 or 8, QUATERNION 8,
    // EXPONENTIAL a positive multiple of 4, from ATTRIBUTES) were checked.
    // Filters compute on any bit pattern without reading or writing
    // outside the elements.
    unsafe {
        match filter {
            Filter::None => {}
            Filter::Octahedral => ffi::meshopt_decodeFilterOct(dst, count, stride),
            Filter::Quaternion => ffi::meshopt_decodeFilterQuat(dst, count, stride),
            Filter::Exponential => ffi::meshopt_decodeFilterExp(dst, count, stride),
        }
    }
    let mut out = Vec::with_capacity(size);
    for w in &words {
        // the decoders wrote bytes into memory; keep them in that order
        out.extend_from_slice(&w.to_ne_bytes());
    }
    out.truncate(size);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Encodes `data` (`count` elements of `stride` bytes) as an attribute
    /// stream of codec version 0, as gltfpack does for this extension.
    fn encode_attributes(data: &[u8], stride: usize) -> Vec<u8> {
        let count = data.len() / stride;
        // SAFETY: sizes from the library's own bound; `data` holds
        // `count × stride` bytes.
        unsafe {
            let bound = ffi::meshopt_encodeVertexBufferBound(count, stride);
            let mut out = vec![0u8; bound];
            let n = ffi::meshopt_encodeVertexBufferLevel(
                out.as_mut_ptr(),
                out.len(),
                data.as_ptr().cast(),
                count,
                stride,
                2,
                0,
            );
            assert!(n > 0);
            out.truncate(n);
            out
        }
    }

    /// Some bytes that are not all alike, `n` of them.
    fn sample_bytes(n: usize) -> Vec<u8> {
        (0..n as u32)
            .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
            .collect()
    }

    #[test]
    fn a_hand_written_stream_decodes_as_the_specification_says() {
        // Appendix A, mode 0: header 0xa0; one block of 3 elements of 4
        // bytes, so 1 group per byte lane and 1 header byte per lane.
        // Lane 0: header bits 3 (16 literal deltas), deltas zigzag(+1) = 2;
        // lanes 1-3: header bits 0 (all deltas 0). Tail: the baseline
        // element [10, 20, 30, 40] at the end, padded to 32 bytes.
        let mut s = vec![0xa0, 0b11];
        s.extend([2u8; 16]);
        s.extend([0, 0, 0]);
        s.extend([0u8; 28]);
        s.extend([10, 20, 30, 40]);
        let got = decode_view(Mode::Attributes, Filter::None, 3, 4, &s).unwrap();
        assert_eq!(got, [11, 20, 30, 40, 12, 20, 30, 40, 13, 20, 30, 40]);
    }

    #[test]
    fn attribute_streams_round_trip_through_the_encoder() {
        for stride in [4, 8, 12, 16, 64, 256] {
            for count in [1, 15, 16, 17, 255, 256, 257, 1000] {
                let data = sample_bytes(count * stride);
                let enc = encode_attributes(&data, stride);
                assert_eq!(enc[0], 0xa0);
                let got = decode_view(Mode::Attributes, Filter::None, count, stride, &enc).unwrap();
                assert_eq!(got, data, "stride {stride} count {count}");
            }
        }
    }

    #[test]
    fn the_quaternion_and_exponential_filters_decode_what_they_encode() {
        let quats: Vec<[f32; 4]> = (0..50)
            .map(|i| {
                let a = i as f32 * 0.1;
                let (s, c) = (a * 0.5).sin_cos();
                let n = (1.0f32 + 4.0 + 9.0).sqrt();
                [s / n, 2.0 * s / n, 3.0 * s / n, c]
            })
            .collect();
        let mut filtered = vec![0u8; quats.len() * 8];
        // SAFETY: 50 elements of 8 bytes out, 50 × 4 floats in.
        unsafe {
            ffi::meshopt_encodeFilterQuat(
                filtered.as_mut_ptr().cast(),
                quats.len(),
                8,
                12,
                quats.as_ptr().cast(),
            )
        };
        let enc = encode_attributes(&filtered, 8);
        let got = decode_view(Mode::Attributes, Filter::Quaternion, quats.len(), 8, &enc).unwrap();
        for (q, b) in quats.iter().zip(got.chunks_exact(8)) {
            let c: Vec<f32> = b
                .chunks_exact(2)
                .map(|h| i16::from_le_bytes([h[0], h[1]]) as f32 / 32767.0)
                .collect();
            let dot: f32 = q.iter().zip(&c).map(|(a, b)| a * b).sum();
            assert!(dot.abs() > 0.9999, "{q:?} decoded as {c:?}");
        }

        let floats: Vec<f32> = (0..99).map(|i| (i as f32 - 40.0) * 0.37).collect();
        let mut filtered = vec![0u8; floats.len() * 4];
        // SAFETY: 33 elements of 12 bytes out and in.
        unsafe {
            ffi::meshopt_encodeFilterExp(
                filtered.as_mut_ptr().cast(),
                floats.len() / 3,
                12,
                23,
                floats.as_ptr(),
                ffi::meshopt_EncodeExpMode_meshopt_EncodeExpSharedVector,
            )
        };
        let enc = encode_attributes(&filtered, 12);
        let got = decode_view(Mode::Attributes, Filter::Exponential, 33, 12, &enc).unwrap();
        for (want, b) in floats.iter().zip(got.chunks_exact(4)) {
            let v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            assert!(
                (v - want).abs() <= 1e-5 * want.abs().max(16.0),
                "{want} decoded as {v}"
            );
        }
    }

    #[test]
    fn index_streams_round_trip_through_the_encoder() {
        let tris: Vec<u32> = vec![0, 1, 2, 2, 1, 3, 3, 1, 4, 7, 5, 6];
        let seq: Vec<u32> = vec![5, 3, 9, 100, 2, 70_000];
        // SAFETY: buffers sized by the library's own bounds.
        let (t, s) = unsafe {
            let mut t = vec![0u8; ffi::meshopt_encodeIndexBufferBound(tris.len(), 8)];
            let n =
                ffi::meshopt_encodeIndexBuffer(t.as_mut_ptr(), t.len(), tris.as_ptr(), tris.len());
            t.truncate(n);
            let mut s = vec![0u8; ffi::meshopt_encodeIndexSequenceBound(seq.len(), 70_001)];
            let n =
                ffi::meshopt_encodeIndexSequence(s.as_mut_ptr(), s.len(), seq.as_ptr(), seq.len());
            s.truncate(n);
            (t, s)
        };
        let got = decode_view(Mode::Triangles, Filter::None, tris.len(), 2, &t).unwrap();
        // the codec keeps each triangle and the order of triangles, but
        // may rotate a triangle's corners (same winding)
        let rotated = |t: &[u32]| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        };
        let got: Vec<u32> = got
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as u32)
            .collect();
        let canon = |v: &[u32]| v.chunks_exact(3).map(rotated).collect::<Vec<_>>();
        assert_eq!(canon(&got), canon(&tris));
        let got = decode_view(Mode::Indices, Filter::None, seq.len(), 4, &s).unwrap();
        let want: Vec<u8> = seq.iter().flat_map(|&i| i.to_le_bytes()).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn truncated_or_padded_streams_are_refused() {
        let data = sample_bytes(300 * 12);
        let enc = encode_attributes(&data, 12);
        for cut in [1, 2, 17, enc.len() / 2, enc.len() - 1] {
            let r = decode_view(Mode::Attributes, Filter::None, 300, 12, &enc[..cut]);
            assert!(r.is_err(), "cut to {cut} of {} bytes", enc.len());
        }
        let mut longer = enc.clone();
        longer.push(0);
        assert!(decode_view(Mode::Attributes, Filter::None, 300, 12, &longer).is_err());
        assert!(decode_view(Mode::Attributes, Filter::None, 300, 12, &[]).is_err());
        // a version 1 header (KHR_meshopt_compression's) is not this extension's
        let mut v1 = enc.clone();
        v1[0] = 0xa1;
        let e = decode_view(Mode::Attributes, Filter::None, 300, 12, &v1).unwrap_err();
        assert!(e.contains("0xa1"), "{e}");
    }

    #[test]
    fn garbage_never_panics() {
        // every mode and filter over many pseudo-random streams, sizes
        // and counts; the result does not matter, only that it returns
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let cases = [
            (Mode::Attributes, Filter::None, 4),
            (Mode::Attributes, Filter::None, 12),
            (Mode::Attributes, Filter::None, 256),
            (Mode::Attributes, Filter::Octahedral, 4),
            (Mode::Attributes, Filter::Octahedral, 8),
            (Mode::Attributes, Filter::Quaternion, 8),
            (Mode::Attributes, Filter::Exponential, 12),
            (Mode::Triangles, Filter::None, 2),
            (Mode::Triangles, Filter::None, 4),
            (Mode::Indices, Filter::None, 2),
            (Mode::Indices, Filter::None, 4),
        ];
        for _ in 0..300 {
            for &(mode, filter, stride) in &cases {
                let len = (next() % 600) as usize;
                let mut bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
                if let Some(b) = bytes.first_mut() {
                    // a valid header often, to get past the first check
                    if next() % 2 == 0 {
                        *b = match mode {
                            Mode::Attributes => 0xa0,
                            Mode::Triangles => 0xe1,
                            Mode::Indices => 0xd1,
                        };
                    }
                }
                let mut count = (next() % 400) as usize;
                if mode == Mode::Triangles {
                    count -= count % 3;
                }
                let _ = decode_view(mode, filter, count, stride, &bytes);
            }
        }
        // and real streams with bytes flipped
        let enc = encode_attributes(&sample_bytes(200 * 8), 8);
        for i in 0..enc.len() {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut e = enc.clone();
                e[i] ^= flip;
                for filter in [
                    Filter::None,
                    Filter::Quaternion,
                    Filter::Octahedral,
                    Filter::Exponential,
                ] {
                    let _ = decode_view(Mode::Attributes, filter, 200, 8, &e);
                }
            }
        }
    }

    #[test]
    fn layout_rules_are_checked() {
        let ok = |m, f, c, s| decoded_size(m, f, c, s, 1 << 20);
        assert_eq!(ok(Mode::Attributes, Filter::None, 10, 12), Ok(120));
        assert!(ok(Mode::Attributes, Filter::None, 10, 0).is_err());
        assert!(ok(Mode::Attributes, Filter::None, 10, 6).is_err());
        assert!(ok(Mode::Attributes, Filter::None, 10, 260).is_err());
        assert!(ok(Mode::Attributes, Filter::Quaternion, 10, 16).is_err());
        assert!(ok(Mode::Attributes, Filter::Octahedral, 10, 12).is_err());
        assert!(ok(Mode::Attributes, Filter::Octahedral, 10, 8).is_ok());
        assert!(ok(Mode::Attributes, Filter::Exponential, 10, 16).is_ok());
        assert!(ok(Mode::Triangles, Filter::None, 10, 2).is_err());
        assert!(ok(Mode::Triangles, Filter::None, 9, 4).is_ok());
        assert!(ok(Mode::Triangles, Filter::Exponential, 9, 4).is_err());
        assert!(ok(Mode::Indices, Filter::None, 10, 8).is_err());
        assert!(ok(Mode::Indices, Filter::Quaternion, 10, 2).is_err());
    }

    #[test]
    fn an_implausible_declared_size_is_refused_before_allocating() {
        // 2⁴⁰ elements of 256 bytes from a 40-byte stream: refused by the
        // bound, not by an allocation failure
        let mut s = vec![0xa0];
        s.extend([0u8; 39]);
        let e = decode_view(Mode::Attributes, Filter::None, 1 << 40, 256, &s).unwrap_err();
        assert!(e.contains("at most 64"), "{e}");
        let e = decode_view(Mode::Attributes, Filter::None, usize::MAX / 2, 8, &s).unwrap_err();
        assert!(e.contains("overflows"), "{e}");
        // just past the bound, and at it
        assert!(decoded_size(Mode::Attributes, Filter::None, 641, 4, 40).is_err());
        assert_eq!(
            decoded_size(Mode::Attributes, Filter::None, 640, 4, 40),
            Ok(2560)
        );
        // the bound holds for real streams of long runs of equal elements,
        // the codec's best case
        for stride in [4, 16, 256] {
            let count = 4096;
            let enc = encode_attributes(&vec![7u8; count * stride], stride);
            assert!(
                count * stride <= enc.len() * MAX_EXPANSION,
                "stride {stride}: {} bytes",
                enc.len()
            );
            assert!(decode_view(Mode::Attributes, Filter::None, count, stride, &enc).is_ok());
        }
    }
}
