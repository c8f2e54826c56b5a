//! Accessor decoding (glTF 2.0 §3.6 "Binary Data Storage", §3.6.2.4
//! normalized integers, §3.6.2.3 sparse accessors), to f64.
//!
//! Every bound is checked with checked arithmetic against the bytes that
//! are really there before anything is allocated: `count × byteStride`
//! must fit the buffer view, the view must fit its buffer. Normalized
//! integers decode as in §3.11 / KHR_mesh_quantization:
//! `i8: max(c/127, −1)`, `u8: c/255`, `i16: max(c/32767, −1)`,
//! `u16: c/65535`. `min`/`max` are never trusted.
//!
//! A buffer view with `EXT_meshopt_compression` is read from the
//! extension's own buffer range and decoded (meshoptimizer's own decoders) once per
//! read, to the `count × byteStride` bytes its parent view declares;
//! accessors then read those bytes as they would the parent's.

use super::json::{check_in, object_at, opt_index, opt_str, req_index};
use super::meshopt::{self, Filter, Mode};
use super::store::read_range;
use super::{Asset, IoError};
use serde_json::Value;
use std::borrow::Cow;

/// A buffer view after bound checks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ViewRange {
    /// Its buffer.
    pub buffer: usize,
    /// Where it starts in the buffer (bytes).
    pub offset: usize,
    /// Its length (bytes).
    pub length: usize,
    /// Its byteStride, when given.
    pub stride: Option<usize>,
    /// Where its bytes really are when it is compressed with
    /// `EXT_meshopt_compression`; `buffer`/`offset` above are then the
    /// (maybe data-less) fallback's and `length` the decoded size.
    pub compressed: Option<CompressedView>,
}

/// The `EXT_meshopt_compression` object of a buffer view, after checks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CompressedView {
    /// The buffer view's index, for messages.
    pub view: usize,
    /// The buffer holding the compressed bytes.
    pub buffer: usize,
    /// Where they start in it (bytes).
    pub offset: usize,
    /// How many there are (bytes).
    pub length: usize,
    /// The bitstream.
    pub mode: Mode,
    /// The transform after decoding.
    pub filter: Filter,
    /// Elements encoded.
    pub count: usize,
    /// Bytes per encoded element.
    pub stride: usize,
}

/// Most components an accessor without a buffer view (all zeros, perhaps
/// sparse) may declare: such an accessor has no bytes to bound its count,
/// so this caps the memory taken on its word (2²⁴ components, 128 MiB of
/// f64).
pub(crate) const MAX_ZERO_FILLED_COMPONENTS: usize = 1 << 24;

/// glTF `componentType` codes (§3.6.2.2, table "Accessor Component Types").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ComponentType {
    /// 5120, signed byte.
    I8,
    /// 5121, unsigned byte.
    U8,
    /// 5122, signed short.
    I16,
    /// 5123, unsigned short.
    U16,
    /// 5125, unsigned int.
    U32,
    /// 5126, float.
    F32,
}

impl ComponentType {
    /// Parses the glTF code.
    pub fn from_code(code: u64) -> Option<Self> {
        Some(match code {
            5120 => Self::I8,
            5121 => Self::U8,
            5122 => Self::I16,
            5123 => Self::U16,
            5125 => Self::U32,
            5126 => Self::F32,
            _ => return None,
        })
    }

    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::U32 | Self::F32 => 4,
        }
    }

    /// Reads one component from exactly `size()` bytes.
    fn read(self, b: &[u8], normalized: bool) -> f64 {
        match self {
            Self::I8 => {
                let c = b[0] as i8 as f64;
                if normalized {
                    (c / 127.0).max(-1.0)
                } else {
                    c
                }
            }
            Self::U8 => {
                let c = b[0] as f64;
                if normalized {
                    c / 255.0
                } else {
                    c
                }
            }
            Self::I16 => {
                let c = i16::from_le_bytes([b[0], b[1]]) as f64;
                if normalized {
                    (c / 32767.0).max(-1.0)
                } else {
                    c
                }
            }
            Self::U16 => {
                let c = u16::from_le_bytes([b[0], b[1]]) as f64;
                if normalized {
                    c / 65535.0
                } else {
                    c
                }
            }
            Self::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Self::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        }
    }
}

/// Components per element of an accessor `type` (§3.6.2.2).
pub(crate) fn type_components(ty: &str) -> Option<usize> {
    Some(match ty {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// Byte layout of one element: (columns, rows per column, column stride
/// in bytes). Matrix columns start on 4-byte boundaries (§3.6.2.4 "Data
/// Alignment"), which pads MAT2/MAT3 of 1-byte and MAT3 of 2-byte
/// components.
fn element_layout(ty: &str, ct: ComponentType) -> (usize, usize, usize) {
    let s = ct.size();
    match ty {
        "MAT2" => (2, 2, (2 * s).div_ceil(4) * 4),
        "MAT3" => (3, 3, (3 * s).div_ceil(4) * 4),
        "MAT4" => (4, 4, 4 * s),
        _ => {
            let n = type_components(ty).unwrap_or(1);
            (1, n, n * s)
        }
    }
}

/// Decodes `count` elements laid out `(cols, rows, col_stride)`, each
/// `stride` bytes after the last, from the start of `bytes` (which holds
/// them all) onto `out`. The component type is matched once, outside the
/// loops; tightly packed vectors and scalars decode as one run.
fn read_elements(
    bytes: &[u8],
    count: usize,
    stride: usize,
    layout: (usize, usize, usize),
    ct: ComponentType,
    normalized: bool,
    out: &mut Vec<f64>,
) {
    fn run<const S: usize>(
        bytes: &[u8],
        count: usize,
        stride: usize,
        (cols, rows, col_stride): (usize, usize, usize),
        out: &mut Vec<f64>,
        f: impl Fn([u8; S]) -> f64,
    ) {
        let word = |at: usize| -> [u8; S] {
            let mut w = [0u8; S];
            w.copy_from_slice(&bytes[at..at + S]);
            w
        };
        if cols == 1 && stride == rows * S {
            out.extend(
                bytes[..count * stride]
                    .chunks_exact(S)
                    .map(|b| f(b.try_into().expect("S bytes"))),
            );
            return;
        }
        for e in 0..count {
            let base = e * stride;
            for c in 0..cols {
                for r in 0..rows {
                    out.push(f(word(base + c * col_stride + r * S)));
                }
            }
        }
    }
    use ComponentType as C;
    match ct {
        C::F32 => run::<4>(bytes, count, stride, layout, out, |b| {
            f32::from_le_bytes(b) as f64
        }),
        C::U32 => run::<4>(bytes, count, stride, layout, out, |b| {
            u32::from_le_bytes(b) as f64
        }),
        C::I8 | C::U8 => run::<1>(bytes, count, stride, layout, out, |b| {
            ct.read(&b, normalized)
        }),
        C::I16 | C::U16 => run::<2>(bytes, count, stride, layout, out, |b| {
            ct.read(&b, normalized)
        }),
    }
}

/// An accessor's element format, after checks.
#[derive(Debug, Clone, Copy)]
struct Element {
    ct: ComponentType,
    /// Integer components map to [0, 1] or [−1, 1].
    normalized: bool,
    /// Components per element.
    components: usize,
    /// Its [`element_layout`] in a buffer.
    layout: (usize, usize, usize),
}

impl Element {
    /// Bytes one element takes in a buffer.
    fn size(self) -> usize {
        self.layout.0 * self.layout.2
    }
}

/// The `type` and checked element format of accessor object `a`; `bad`
/// names the member at fault.
fn element<'a>(
    a: &'a serde_json::Map<String, Value>,
    bad: &dyn Fn(&str, String) -> IoError,
) -> Result<(&'a str, Element), IoError> {
    let ct_code = a
        .get("componentType")
        .and_then(super::json::as_uint)
        .unwrap_or(0);
    let ct = ComponentType::from_code(ct_code).ok_or_else(|| {
        bad(
            "componentType",
            format!("{ct_code} is not a glTF component type"),
        )
    })?;
    let ty = a.get("type").and_then(Value::as_str).unwrap_or("");
    let components = type_components(ty)
        .ok_or_else(|| bad("type", format!("{ty:?} is not a glTF accessor type")))?;
    let normalized = a
        .get("normalized")
        .and_then(Value::as_bool)
        .unwrap_or(false);
    if normalized && matches!(ct, ComponentType::F32 | ComponentType::U32) {
        return Err(bad(
            "normalized",
            "is only allowed for 8- and 16-bit integers".into(),
        ));
    }
    let layout = element_layout(ty, ct);
    Ok((
        ty,
        Element {
            ct,
            normalized,
            components,
            layout,
        },
    ))
}

/// Decodes the one element at the start of `bytes` into `out` (its
/// components), component by component.
fn read_element(bytes: &[u8], elem: Element, out: &mut [f64]) {
    let (cols, rows, col_stride) = elem.layout;
    let s = elem.ct.size();
    let mut j = 0;
    for c in 0..cols {
        for r in 0..rows {
            let at = c * col_stride + r * s;
            out[j] = elem.ct.read(&bytes[at..at + s], elem.normalized);
            j += 1;
        }
    }
}

/// The `mode` (required) and `filter` (NONE when absent) of an
/// `EXT_meshopt_compression` object `e` at `eplace`.
fn mode_and_filter(
    file: &str,
    e: &serde_json::Map<String, Value>,
    eplace: &str,
) -> Result<(Mode, Filter), IoError> {
    let mode_name = opt_str(file, e, "mode", eplace)?
        .ok_or_else(|| IoError::invalid(file, format!("{eplace}.mode"), "is missing"))?;
    let mode = Mode::parse(mode_name).ok_or_else(|| {
        IoError::invalid(
            file,
            format!("{eplace}.mode"),
            format!("{mode_name:?} is not ATTRIBUTES, TRIANGLES or INDICES"),
        )
    })?;
    let filter_name = opt_str(file, e, "filter", eplace)?.unwrap_or("NONE");
    let filter = Filter::parse(filter_name).ok_or_else(|| {
        IoError::invalid(
            file,
            format!("{eplace}.filter"),
            format!("{filter_name:?} is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL"),
        )
    })?;
    Ok((mode, filter))
}

/// A decoded accessor.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Decoded {
    /// Number of elements.
    pub count: usize,
    /// Components per element.
    pub components: usize,
    /// The accessor `type` (`SCALAR`, `VEC3`, ...).
    pub ty: String,
    /// The component type.
    pub(crate) component_type: ComponentType,
    /// Whether integer components were normalized.
    pub normalized: bool,
    /// `count × components` values, element after element.
    pub values: Vec<f64>,
}

impl Asset {
    /// Buffer view `view` after bound checks: its buffer, byte range and
    /// byteStride, and where its compressed bytes are when it has
    /// `EXT_meshopt_compression`. Errors when the bytes it needs (the
    /// compressed ones, if any) are in a buffer without data.
    pub(crate) fn view_range(&self, view: usize, place: &str) -> Result<ViewRange, IoError> {
        let file = &self.name;
        let views = self.root_array("bufferViews");
        check_in(file, view, views.len(), place, "bufferView")?;
        let vplace = format!("bufferViews[{view}]");
        let v = object_at(file, &views[view], &vplace)?;
        let buffer = req_index(file, v, "buffer", &vplace)?;
        check_in(
            file,
            buffer,
            self.buffers.len(),
            &format!("{vplace}.buffer"),
            "buffer",
        )?;
        let offset = opt_index(file, v, "byteOffset", &vplace)?.unwrap_or(0);
        let length = req_index(file, v, "byteLength", &vplace)?;
        let stride = opt_index(file, v, "byteStride", &vplace)?;
        let compressed = match v
            .get("extensions")
            .and_then(|e| e.get("EXT_meshopt_compression"))
        {
            Some(ext) => Some(self.compressed_view(ext, view, length, stride)?),
            None => None,
        };
        // the parent range is checked against its buffer's bytes, which
        // are only needed (and so required) when the view is not compressed
        match self.buffers[buffer].len() {
            Some(data_len) => self.check_range(&vplace, buffer, offset, length, data_len)?,
            None if compressed.is_some() => {}
            None => {
                return Err(IoError::invalid(
                    file,
                    &vplace,
                    format!("buffer {buffer} has no data"),
                ))
            }
        }
        Ok(ViewRange {
            buffer,
            offset,
            length,
            stride,
            compressed,
        })
    }

    /// Errors unless bytes `offset..offset + length` lie inside buffer
    /// `buffer` of `data_len` bytes.
    fn check_range(
        &self,
        place: &str,
        buffer: usize,
        offset: usize,
        length: usize,
        data_len: u64,
    ) -> Result<(), IoError> {
        offset
            .checked_add(length)
            .filter(|&e| e as u64 <= data_len)
            .map(|_| ())
            .ok_or_else(|| {
                IoError::invalid(
                    &self.name,
                    place,
                    format!("bytes {offset}+{length} run past buffer {buffer} of {data_len} bytes"),
                )
            })
    }

    /// The checked `EXT_meshopt_compression` object `ext` of the buffer
    /// view `view`, whose own byteLength is `length` and byteStride
    /// `stride`: its buffer range lies inside a buffer with data, mode and
    /// filter are known, and `count × byteStride` obeys the extension's
    /// rules, equals `length`, and is no more than the compressed bytes
    /// can decode to.
    fn compressed_view(
        &self,
        ext: &Value,
        view: usize,
        length: usize,
        stride: Option<usize>,
    ) -> Result<CompressedView, IoError> {
        let file = &self.name;
        let eplace = format!("bufferViews[{view}].extensions.EXT_meshopt_compression");
        let e = object_at(file, ext, &eplace)?;
        let buffer = req_index(file, e, "buffer", &eplace)?;
        check_in(
            file,
            buffer,
            self.buffers.len(),
            &format!("{eplace}.buffer"),
            "buffer",
        )?;
        let data_len = self.buffers[buffer].len().ok_or_else(|| {
            IoError::invalid(file, &eplace, format!("buffer {buffer} has no data"))
        })?;
        let offset = opt_index(file, e, "byteOffset", &eplace)?.unwrap_or(0);
        let clen = req_index(file, e, "byteLength", &eplace)?;
        self.check_range(&eplace, buffer, offset, clen, data_len)?;
        let estride = req_index(file, e, "byteStride", &eplace)?;
        let count = req_index(file, e, "count", &eplace)?;
        let (mode, filter) = mode_and_filter(file, e, &eplace)?;
        if stride.is_some_and(|s| s != estride) {
            return Err(IoError::invalid(
                file,
                format!("{eplace}.byteStride"),
                format!(
                    "{estride} differs from the buffer view's byteStride {}",
                    stride.unwrap_or(0)
                ),
            ));
        }
        let size = meshopt::decoded_size(mode, filter, count, estride, clen)
            .map_err(|why| IoError::invalid(file, &eplace, why))?;
        if size != length {
            return Err(IoError::invalid(
                file,
                &eplace,
                format!(
                    "count {count} × byteStride {estride} = {size} bytes, but the buffer view's byteLength is {length}"
                ),
            ));
        }
        Ok(CompressedView {
            view,
            buffer,
            offset,
            length: clen,
            mode,
            filter,
            count,
            stride: estride,
        })
    }

    /// `len` bytes of buffer view `view` from `from` (checked by the
    /// caller to lie inside it), read from wherever they are; a
    /// compressed view is read and decoded whole, once per call.
    fn view_read(
        &self,
        view: &ViewRange,
        from: usize,
        len: usize,
    ) -> Result<Cow<'_, [u8]>, IoError> {
        let Some(c) = view.compressed else {
            return self.raw_read(view.buffer, view.offset + from, len);
        };
        let bytes = self.raw_read(c.buffer, c.offset, c.length)?;
        let mut decoded = meshopt::decode_view(c.mode, c.filter, c.count, c.stride, &bytes)
            .map_err(|why| {
                IoError::invalid(
                    &self.name,
                    format!("bufferViews[{}].extensions.EXT_meshopt_compression", c.view),
                    why,
                )
            })?;
        decoded.truncate(from + len);
        decoded.drain(..from);
        Ok(Cow::Owned(decoded))
    }

    /// `len` bytes of buffer `buffer` from `offset` (checked by the caller
    /// to lie inside it and to have data).
    fn raw_read(&self, buffer: usize, offset: usize, len: usize) -> Result<Cow<'_, [u8]>, IoError> {
        let layout = self.buffers[buffer]
            .data
            .as_ref()
            .expect("view_range checked the buffer has data");
        read_range(layout, &self.chunks, offset as u64, len as u64)
            .map_err(|source| self.read_error(layout, source))
    }

    /// The values of accessor `index`, element after element, decoded to
    /// f64 (sparse substitutions applied, normalized integers mapped to
    /// [0, 1] or [−1, 1]); `place` names the referencing member for
    /// messages (e.g. `animations[0].samplers[1].output`).
    pub fn accessor_values(&self, index: usize, place: &str) -> Result<Vec<f64>, IoError> {
        Ok(self.decode_accessor(index, place)?.values)
    }

    /// The bytes accessor `index`'s elements take, tightly packed
    /// (count × element size; 0 when it cannot be read).
    pub(crate) fn accessor_bytes(&self, index: usize) -> usize {
        let Some(a) = self.root_array("accessors").get(index) else {
            return 0;
        };
        let count = a.get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
        let ty = a.get("type").and_then(Value::as_str).unwrap_or("SCALAR");
        let ct = a
            .get("componentType")
            .and_then(Value::as_u64)
            .and_then(ComponentType::from_code);
        ct.map_or(0, |ct| {
            let (cols, _, col_stride) = element_layout(ty, ct);
            count.saturating_mul(cols * col_stride)
        })
    }

    /// Decodes accessor `index` with its layout; see [`Self::accessor_values`].
    pub(crate) fn decode_accessor(&self, index: usize, place: &str) -> Result<Decoded, IoError> {
        let file = &self.name;
        let accessors = self.root_array("accessors");
        check_in(file, index, accessors.len(), place, "accessor")?;
        let aplace = format!("accessors[{index}]");
        let a = object_at(file, &accessors[index], &aplace)?;
        let bad = |what: &str, why: String| {
            IoError::invalid(file, format!("{place}: accessor {index} {what}"), why)
        };
        let (ty, elem) = element(a, &bad)?;
        let count = opt_index(file, a, "count", &aplace)?
            .ok_or_else(|| bad("count", "is missing".into()))?;
        if count == 0 {
            return Err(IoError::invalid(
                file,
                place,
                format!("accessor {index} has 0 elements"),
            ));
        }
        let total = count
            .checked_mul(elem.components)
            .ok_or_else(|| bad("count", format!("{count} overflows")))?;
        let mut values = match opt_index(file, a, "bufferView", &aplace)? {
            Some(view) => self.view_elements(a, (&aplace, view), (count, total), elem, &bad)?,
            None if total > MAX_ZERO_FILLED_COMPONENTS => {
                return Err(bad(
                    "count",
                    format!("{count} elements without a buffer view exceed the limit of {MAX_ZERO_FILLED_COMPONENTS} components"),
                ));
            }
            None => vec![0.0; total],
        };
        if let Some(sparse) = a.get("sparse") {
            self.apply_sparse(sparse, &aplace, count, elem, &mut values)
                .map_err(|e| match e {
                    IoError::Invalid {
                        file,
                        place: p,
                        reason,
                    } => IoError::Invalid {
                        file,
                        place: format!("{place}: {p}"),
                        reason,
                    },
                    other => other,
                })?;
        }
        Ok(Decoded {
            count,
            components: elem.components,
            ty: ty.to_string(),
            component_type: elem.ct,
            normalized: elem.normalized,
            values,
        })
    }

    /// The `total` components of the `count` elements accessor `a`
    /// (`aplace`) reads from buffer view `view`, after checking that they
    /// fit it; only the bytes the accessor spans are read.
    fn view_elements(
        &self,
        a: &serde_json::Map<String, Value>,
        (aplace, view): (&str, usize),
        (count, total): (usize, usize),
        elem: Element,
        bad: &dyn Fn(&str, String) -> IoError,
    ) -> Result<Vec<f64>, IoError> {
        let elem_size = elem.size();
        let range = self.view_range(view, &format!("{aplace}.bufferView"))?;
        let stride = range.stride.unwrap_or(elem_size);
        if stride < elem_size {
            return Err(bad(
                "bufferView",
                format!("byteStride {stride} is less than the element size {elem_size}"),
            ));
        }
        let offset = opt_index(&self.name, a, "byteOffset", aplace)?.unwrap_or(0);
        let need = (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(offset))
            .and_then(|x| x.checked_add(elem_size))
            .filter(|&n| n <= range.length)
            .ok_or_else(|| {
                bad(
                    "count",
                    format!(
                        "{count} elements of {elem_size} bytes (stride {stride}, offset {offset}) do not fit buffer view {view} of {} bytes",
                        range.length
                    ),
                )
            })?;
        let bytes = self.view_read(&range, offset, need - offset)?;
        let mut out = Vec::with_capacity(total);
        read_elements(
            &bytes,
            count,
            stride,
            elem.layout,
            elem.ct,
            elem.normalized,
            &mut out,
        );
        Ok(out)
    }

    /// Applies the `sparse` object of accessor `aplace` (of `count`
    /// elements) to its `values`: checked indices, strictly increasing,
    /// each replacing one element.
    fn apply_sparse(
        &self,
        sparse: &Value,
        aplace: &str,
        count: usize,
        elem: Element,
        values: &mut [f64],
    ) -> Result<(), IoError> {
        let file = &self.name;
        let splace = format!("{aplace}.sparse");
        let sp = object_at(file, sparse, &splace)?;
        let n = req_index(file, sp, "count", &splace)?;
        if n == 0 || n > count {
            return Err(IoError::invalid(
                file,
                format!("{splace}.count"),
                format!("{n} is not in 1..={count}"),
            ));
        }
        let iplace = format!("{splace}.indices");
        let (ict, ibytes) = self.sparse_indices(sp, &iplace, n)?;
        let vplace = format!("{splace}.values");
        let val = object_at(file, sp.get("values").unwrap_or(&Value::Null), &vplace)?;
        let elem_size = elem.size();
        let vbytes = self.sparse_slice(val, &vplace, n, elem_size)?;
        let mut prev: Option<usize> = None;
        for k in 0..n {
            let idx = ict.read(&ibytes[k * ict.size()..(k + 1) * ict.size()], false) as usize;
            if idx >= count || prev.is_some_and(|p| idx <= p) {
                return Err(IoError::invalid(
                    file,
                    &iplace,
                    format!("index {idx} at {k} is out of range or not increasing"),
                ));
            }
            prev = Some(idx);
            let to = &mut values[idx * elem.components..(idx + 1) * elem.components];
            read_element(&vbytes[k * elem_size..], elem, to);
        }
        Ok(())
    }

    /// The component type and the `n` indices' bytes of a sparse
    /// `indices` object (at `iplace`).
    fn sparse_indices(
        &self,
        sp: &serde_json::Map<String, Value>,
        iplace: &str,
        n: usize,
    ) -> Result<(ComponentType, Cow<'_, [u8]>), IoError> {
        let file = &self.name;
        let ind = object_at(file, sp.get("indices").unwrap_or(&Value::Null), iplace)?;
        let ict = ind
            .get("componentType")
            .and_then(super::json::as_uint)
            .and_then(ComponentType::from_code);
        let ict = match ict {
            Some(c @ (ComponentType::U8 | ComponentType::U16 | ComponentType::U32)) => c,
            _ => {
                return Err(IoError::invalid(
                    file,
                    format!("{iplace}.componentType"),
                    "must be 5121, 5123 or 5125",
                ))
            }
        };
        Ok((ict, self.sparse_slice(ind, iplace, n, ict.size())?))
    }

    /// The `n × size` bytes a sparse `indices`/`values` object points at.
    fn sparse_slice(
        &self,
        obj: &serde_json::Map<String, Value>,
        place: &str,
        n: usize,
        size: usize,
    ) -> Result<Cow<'_, [u8]>, IoError> {
        let file = &self.name;
        let view = req_index(file, obj, "bufferView", place)?;
        let range = self.view_range(view, &format!("{place}.bufferView"))?;
        let offset = opt_index(file, obj, "byteOffset", place)?.unwrap_or(0);
        let len = n
            .checked_mul(size)
            .filter(|&l| l.checked_add(offset).is_some_and(|e| e <= range.length))
            .ok_or_else(|| {
                IoError::invalid(
                    file,
                    place,
                    format!("{n} entries do not fit buffer view {view}"),
                )
            })?;
        self.view_read(&range, offset, len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The layout-following decode one component at a time, as the
    /// specification describes it, for comparison.
    fn reference(
        bytes: &[u8],
        count: usize,
        stride: usize,
        (cols, rows, col_stride): (usize, usize, usize),
        ct: ComponentType,
        normalized: bool,
    ) -> Vec<f64> {
        let s = ct.size();
        let mut out = Vec::new();
        for e in 0..count {
            for c in 0..cols {
                for r in 0..rows {
                    let at = e * stride + c * col_stride + r * s;
                    out.push(ct.read(&bytes[at..at + s], normalized));
                }
            }
        }
        out
    }

    #[test]
    fn read_elements_matches_the_component_by_component_decode() {
        // bytes that are finite and distinct as every component type
        let bytes: Vec<u8> = (0..4096u32)
            .map(|i| (i.wrapping_mul(37) % 61) as u8 + 1)
            .collect();
        let types = [
            ComponentType::I8,
            ComponentType::U8,
            ComponentType::I16,
            ComponentType::U16,
            ComponentType::U32,
            ComponentType::F32,
        ];
        for ct in types {
            for ty in ["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"] {
                for normalized in [false, true] {
                    let layout = element_layout(ty, ct);
                    let elem = layout.0 * layout.2;
                    // packed, and strided by a few 4-byte steps
                    for stride in [elem, elem.div_ceil(4) * 4 + 4, elem.div_ceil(4) * 4 + 12] {
                        let count = 7;
                        let mut got = Vec::new();
                        read_elements(&bytes, count, stride, layout, ct, normalized, &mut got);
                        let want = reference(&bytes, count, stride, layout, ct, normalized);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&got), bits(&want), "{ct:?} {ty} {normalized} {stride}");
                    }
                }
            }
        }
    }
}
