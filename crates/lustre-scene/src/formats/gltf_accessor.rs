//! glTF accessors read into numbers: every byte range checked against its buffer view and
//! its buffer before it is read, normalised integers mapped to [0, 1] or [-1, 1] as the
//! specification says (glTF 2.0 specification, 3.11 "Implementation Note" on normalised
//! values), and sparse accessors (3.6.2.3 "Sparse Accessors") applied: the base (the accessor's own view, or
//! zeros when it has none) with `sparse.count` elements replaced at the listed indices.

use super::gltf_buffers::BufferOrigin;
use gltf::accessor::sparse::IndexType;
use gltf::accessor::{DataType, Dimensions};

/// Most elements one accessor may hold.
pub const MAX_ACCESSOR_COUNT: usize = 1 << 26;

/// The buffers of a file, each with where its bytes came from (for messages).
pub(super) type Buffers = [(Vec<u8>, BufferOrigin)];

/// An accessor's elements as numbers, `dims.multiplicity()` per element. `name` is the
/// file and `what` the attribute, for messages.
pub(super) fn read(
    buffers: &Buffers,
    name: &str,
    a: &gltf::Accessor,
    dims: Dimensions,
    what: &str,
) -> Result<Vec<f64>, String> {
    let err = |m: String| format!("{name}: {what} (accessor {}): {m}", a.index());
    if a.dimensions() != dims {
        return Err(err(format!("type {:?}, expected {dims:?}", a.dimensions())));
    }
    let count = a.count();
    if count > MAX_ACCESSOR_COUNT {
        return Err(err(format!(
            "{count} elements (at most {MAX_ACCESSOR_COUNT})"
        )));
    }
    let n = dims.multiplicity();
    let component = a.data_type().size();
    let element = n * component;
    let mut out = match a.view() {
        Some(view) => {
            let stride = view.stride().unwrap_or(element);
            if stride < element {
                return Err(err(format!(
                    "buffer view {} has a stride of {stride} bytes, less than an element's {element}",
                    view.index()
                )));
            }
            let (data, origin, start) =
                checked_range(buffers, &view, a.offset(), count, stride, element).map_err(&err)?;
            decode(
                data,
                origin,
                start,
                count,
                stride,
                n,
                a.data_type(),
                a.normalized(),
            )
            .map_err(&err)?
        }
        None if a.sparse().is_some() => vec![0.0; count * n],
        None => {
            return Err(err(
                "no buffer view and no sparse substitution (nothing to read)".into(),
            ))
        }
    };
    if let Some(sparse) = a.sparse() {
        let k = sparse.count();
        if k > count {
            return Err(err(format!(
                "sparse: {k} substitutions for {count} elements (at most one per element)"
            )));
        }
        let sparse_err = |m: String| err(format!("sparse {m}"));
        let indices = sparse.indices();
        let index_type = match indices.index_type() {
            IndexType::U8 => DataType::U8,
            IndexType::U16 => DataType::U16,
            IndexType::U32 => DataType::U32,
        };
        let size = index_type.size();
        let (data, origin, start) =
            checked_range(buffers, &indices.view(), indices.offset(), k, size, size)
                .map_err(|m| sparse_err(format!("indices: {m}")))?;
        let at = decode(data, origin, start, k, size, 1, index_type, false)
            .map_err(|m| sparse_err(format!("indices: {m}")))?;
        let values = sparse.values();
        let (data, origin, start) = checked_range(
            buffers,
            &values.view(),
            values.offset(),
            k,
            element,
            element,
        )
        .map_err(|m| sparse_err(format!("values: {m}")))?;
        let v = decode(
            data,
            origin,
            start,
            k,
            element,
            n,
            a.data_type(),
            a.normalized(),
        )
        .map_err(|m| sparse_err(format!("values: {m}")))?;
        for (j, &i) in at.iter().enumerate() {
            if i >= count as f64 {
                return Err(sparse_err(format!(
                    "indices: index {j} is {i}, out of range (the accessor has {count} elements)"
                )));
            }
            let i = i as usize;
            out[i * n..(i + 1) * n].copy_from_slice(&v[j * n..(j + 1) * n]);
        }
    }
    Ok(out)
}

/// The buffer, its origin and the first byte of `count` elements of `element` bytes every
/// `stride` bytes, from byte `offset` of `view`, once the whole range is known to lie in
/// the view and the buffer.
fn checked_range<'b>(
    buffers: &'b Buffers,
    view: &gltf::buffer::View,
    offset: usize,
    count: usize,
    stride: usize,
    element: usize,
) -> Result<(&'b [u8], &'b BufferOrigin, usize), String> {
    let (data, origin) = &buffers[view.buffer().index()];
    // Offsets come from the file and may be anything up to 2^64: add with checks.
    let overflow = || "its byte offsets overflow".to_string();
    let start = view.offset().checked_add(offset).ok_or_else(overflow)?;
    let needed = if count == 0 {
        0
    } else {
        stride
            .checked_mul(count - 1)
            .and_then(|s| s.checked_add(element))
            .ok_or_else(overflow)?
    };
    let end = start.checked_add(needed).ok_or_else(overflow)?;
    let view_end = view
        .offset()
        .checked_add(view.length())
        .ok_or_else(overflow)?;
    if end > view_end {
        return Err(format!(
            "reads bytes {start}..{end} of buffer {} but its view {} ends at byte {view_end}",
            view.buffer().index(),
            view.index()
        ));
    }
    if end > data.len() {
        return Err(format!(
            "reads up to {} but the buffer ends at {} (truncated)",
            origin.at(end),
            data.len()
        ));
    }
    Ok((data, origin, start))
}

/// `count` elements of `n` components from a range [`checked_range`] has checked.
#[allow(clippy::too_many_arguments)]
fn decode(
    data: &[u8],
    origin: &BufferOrigin,
    start: usize,
    count: usize,
    stride: usize,
    n: usize,
    data_type: DataType,
    normalized: bool,
) -> Result<Vec<f64>, String> {
    let component = data_type.size();
    let mut out = Vec::with_capacity(count * n);
    for i in 0..count {
        for k in 0..n {
            let at = start + i * stride + k * component;
            let b = &data[at..at + component];
            let x = match data_type {
                DataType::I8 => {
                    let v = b[0] as i8 as f64;
                    if normalized {
                        (v / 127.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U8 => {
                    let v = b[0] as f64;
                    if normalized {
                        v / 255.0
                    } else {
                        v
                    }
                }
                DataType::I16 => {
                    let v = i16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        (v / 32767.0).max(-1.0)
                    } else {
                        v
                    }
                }
                DataType::U16 => {
                    let v = u16::from_le_bytes([b[0], b[1]]) as f64;
                    if normalized {
                        v / 65535.0
                    } else {
                        v
                    }
                }
                DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                DataType::F32 => {
                    let v = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                    if !v.is_finite() {
                        return Err(format!(
                            "element {i} is not a finite number ({})",
                            origin.at(at)
                        ));
                    }
                    v as f64
                }
            };
            out.push(x);
        }
    }
    Ok(out)
}
