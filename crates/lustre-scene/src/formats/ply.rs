//! Stanford PLY meshes (Turk 1994, "The PLY Polygon File Format"): ASCII, binary little
//! endian and binary big endian.
//!
//! Read: the `vertex` element's `x y z` (required), `nx ny nz`, texture coordinates (`u v`,
//! `s t` or `texture_u texture_v`) and colours (`red green blue`, integers over 255 or
//! floats), tangents (`tx ty tz`, which Lustre writes for anisotropic models), and the
//! `face` element's `vertex_indices` (or `vertex_index`) list. Polygons are
//! cut into triangle fans from their first corner, as the OBJ loader does, so one mesh
//! gives the same triangles from either file. Every other element and property is read
//! past and ignored.
//!
//! The reader is written for hostile input: the header is at most [`MAX_HEADER_BYTES`]; an
//! element's count is checked against the bytes (binary) or lines (ASCII) left before
//! anything is allocated for it; a polygon has at most [`MAX_POLYGON_CORNERS`] corners;
//! every index is checked against the vertex count. Errors give the line (ASCII, header) or
//! the byte offset (binary) where the file went wrong.

use lustre_core::math::{Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;

/// Longest header read, in bytes: real headers are a few hundred bytes.
pub const MAX_HEADER_BYTES: usize = 64 * 1024;
/// Most corners of one face.
pub const MAX_POLYGON_CORNERS: usize = 1024;

/// A PLY file as Lustre reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlyMesh {
    pub mesh: TriangleMesh,
    /// True when the file gave `nx ny nz` for every vertex.
    pub has_normals: bool,
    /// Linear `[0, 1]` vertex colours when the file has them (read; Lustre's meshes carry no
    /// vertex colour, so the scene loader says they are not applied).
    pub colors: Option<Vec<[f32; 3]>>,
}

/// The three encodings of PLY.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    /// `Some(count type)` for a list property.
    list: Option<Scalar>,
    value: Scalar,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// Parse a PLY file's bytes. `name` names the file in messages.
pub fn parse(bytes: &[u8], name: &str) -> Result<PlyMesh, String> {
    let (encoding, elements, body_start, header_lines) = header(bytes, name)?;
    let mut source = match encoding {
        Encoding::Ascii => Source::Ascii(AsciiSource::new(bytes, body_start, header_lines, name)?),
        _ => Source::Binary {
            bytes,
            at: body_start,
            big: encoding == Encoding::BinaryBigEndian,
        },
    };
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    let mut colors = Vec::new();
    let mut tangents = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let mut vertex_count = None;
    let mut layout = None;
    for element in &elements {
        source.check_room(element, name)?;
        match element.name.as_str() {
            "vertex" if vertex_count.is_none() => {
                let l = VertexLayout::of(element, name)?;
                for _ in 0..element.count {
                    let row = source.row(element, name)?;
                    let at = |i: Option<usize>| i.map(|i| row[i].first().copied().unwrap_or(0.0));
                    let p = [
                        at(Some(l.position[0])),
                        at(Some(l.position[1])),
                        at(Some(l.position[2])),
                    ];
                    positions.push(finite3(
                        p.map(|x| x.unwrap_or(0.0)),
                        "position",
                        &source,
                        name,
                    )?);
                    if let Some(n) = l.normal {
                        normals.push(finite3(n.map(|i| row[i][0]), "normal", &source, name)?);
                    }
                    if let Some([u, v]) = l.uv {
                        let uv = finite3(
                            [row[u][0], row[v][0], 0.0],
                            "texture coordinate",
                            &source,
                            name,
                        )?;
                        uvs.push(Vec2::new(uv.x, uv.y));
                    }
                    if let Some(t) = l.tangent {
                        tangents.push(finite3(t.map(|i| row[i][0]), "tangent", &source, name)?);
                    }
                    if let Some(c) = l.color {
                        let scale = if l.color_integer { 1.0 / 255.0 } else { 1.0 };
                        colors.push(c.map(|i| (row[i][0] * scale) as f32));
                    }
                }
                vertex_count = Some(element.count);
                layout = Some(l);
            }
            "face" => {
                let list = element
                    .properties
                    .iter()
                    .position(|p| {
                        p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
                    })
                    .ok_or_else(|| {
                        format!(
                            "{name}: element \"face\" has no list property \"vertex_indices\" \
                             (or \"vertex_index\")"
                        )
                    })?;
                let Some(count) = vertex_count else {
                    return Err(format!(
                        "{name}: element \"face\" comes before element \"vertex\" (faces index \
                         the vertices read before them)"
                    ));
                };
                for _ in 0..element.count {
                    let row = source.row(element, name)?;
                    let corners = &row[list];
                    if corners.len() < 3 {
                        return Err(source.located(
                            name,
                            format!("a face has {} corners (at least 3)", corners.len()),
                        ));
                    }
                    let mut ids = Vec::with_capacity(corners.len());
                    for &c in corners {
                        if !(c >= 0.0 && c < count as f64 && c.fract() == 0.0) {
                            return Err(source.located(
                                name,
                                format!(
                                    "vertex index {c} is out of range (the file has {count} vertices)"
                                ),
                            ));
                        }
                        ids.push(c as u32);
                    }
                    for k in 1..ids.len() - 1 {
                        indices.push([ids[0], ids[k], ids[k + 1]]);
                    }
                }
            }
            _ => {
                for _ in 0..element.count {
                    source.row(element, name)?;
                }
            }
        }
    }
    let Some(layout) = layout else {
        return Err(format!("{name}: the header declares no element \"vertex\""));
    };
    let count = positions.len();
    let has_normals = layout.normal.is_some() && count > 0;
    let normals = if has_normals {
        // Left as written: the scene loader makes every normal unit length (or replaces a
        // zero one), for OBJ and PLY alike.
        normals
    } else {
        vec![Vec3::ZERO; count]
    };
    Ok(PlyMesh {
        mesh: TriangleMesh {
            positions,
            normals,
            tangents: (layout.tangent.is_some() && count > 0).then_some(tangents),
            uvs: (layout.uv.is_some() && count > 0).then_some(uvs),
            indices,
        },
        has_normals,
        colors: (layout.color.is_some() && count > 0).then_some(colors),
    })
}

fn finite3(v: [f64; 3], what: &str, source: &Source, name: &str) -> Result<Vec3, String> {
    if v.iter().all(|x| x.is_finite() && (*x as f32).is_finite()) {
        Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
    } else {
        Err(source.located(name, format!("a vertex {what} is not a finite number")))
    }
}

/// Which properties of the vertex element Lustre reads.
struct VertexLayout {
    position: [usize; 3],
    normal: Option<[usize; 3]>,
    uv: Option<[usize; 2]>,
    tangent: Option<[usize; 3]>,
    color: Option<[usize; 3]>,
    color_integer: bool,
}

impl VertexLayout {
    fn of(element: &Element, name: &str) -> Result<VertexLayout, String> {
        let find = |key: &str| {
            element
                .properties
                .iter()
                .position(|p| p.name == key && p.list.is_none())
        };
        let all = |keys: &[&str]| -> Option<Vec<usize>> { keys.iter().map(|k| find(k)).collect() };
        let position = all(&["x", "y", "z"]).ok_or_else(|| {
            format!("{name}: element \"vertex\" needs scalar properties \"x\", \"y\" and \"z\"")
        })?;
        let uv = [["u", "v"], ["s", "t"], ["texture_u", "texture_v"]]
            .iter()
            .find_map(|keys| all(keys))
            .map(|v| [v[0], v[1]]);
        let color = all(&["red", "green", "blue"]).map(|v| [v[0], v[1], v[2]]);
        Ok(VertexLayout {
            position: [position[0], position[1], position[2]],
            normal: all(&["nx", "ny", "nz"]).map(|v| [v[0], v[1], v[2]]),
            tangent: all(&["tx", "ty", "tz"]).map(|v| [v[0], v[1], v[2]]),
            uv,
            color_integer: color.is_some_and(|c| element.properties[c[0]].value.is_integer()),
            color,
        })
    }
}

/// The header: encoding, elements, the byte where the body starts, and the header's lines.
fn header(bytes: &[u8], name: &str) -> Result<(Encoding, Vec<Element>, usize, usize), String> {
    let window = &bytes[..bytes.len().min(MAX_HEADER_BYTES)];
    let end_marker = b"end_header";
    let mut lines = Vec::new();
    let mut start = 0;
    let mut body = None;
    while start < window.len() {
        let end = window[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(window.len(), |i| start + i);
        let line = &window[start..end];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        lines.push(line);
        start = end + 1;
        if line.trim_ascii() == end_marker {
            body = Some(start.min(bytes.len()));
            break;
        }
    }
    let Some(body_start) = body else {
        return Err(format!(
            "{name}: no \"end_header\" line in the first {} bytes (not a PLY file, or a \
             header longer than Lustre reads)",
            window.len()
        ));
    };
    let at = |i: usize, m: String| format!("{name}:{}: {m}", i + 1);
    if lines.first().map(|l| l.trim_ascii()) != Some(b"ply".as_slice()) {
        return Err(at(0, "a PLY file starts with the line \"ply\"".into()));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (i, raw) in lines.iter().enumerate().skip(1) {
        let text = std::str::from_utf8(raw)
            .map_err(|_| at(i, "the header line is not UTF-8 text".into()))?;
        let words: Vec<&str> = text.split_ascii_whitespace().collect();
        match words.as_slice() {
            [] | ["comment", ..] | ["obj_info", ..] | ["end_header"] => {}
            ["format", f, version] => {
                if *version != "1.0" {
                    return Err(at(i, format!("PLY version {version} (Lustre reads 1.0)")));
                }
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::BinaryLittleEndian,
                    "binary_big_endian" => Encoding::BinaryBigEndian,
                    other => {
                        return Err(at(
                            i,
                            format!(
                                "unknown format \"{}\" (ascii, binary_little_endian, \
                                 binary_big_endian)",
                                crate::limits::echo(other)
                            ),
                        ))
                    }
                });
            }
            ["element", element, count] => {
                let count: usize = count.parse().map_err(|_| {
                    at(
                        i,
                        format!(
                            "element \"{}\": count \"{}\" is not a whole number",
                            crate::limits::echo(element),
                            crate::limits::echo(count)
                        ),
                    )
                })?;
                elements.push(Element {
                    name: element.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            ["property", "list", count_type, value_type, property] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| at(i, "a property before any element".into()))?;
                let scalar = |t: &str| {
                    Scalar::parse(t).ok_or_else(|| {
                        at(i, format!("unknown type \"{}\"", crate::limits::echo(t)))
                    })
                };
                let count = scalar(count_type)?;
                if !count.is_integer() {
                    return Err(at(
                        i,
                        format!("list count type \"{count_type}\" is not an integer type"),
                    ));
                }
                element.properties.push(Property {
                    name: property.to_string(),
                    list: Some(count),
                    value: scalar(value_type)?,
                });
            }
            ["property", value_type, property] => {
                let element = elements
                    .last_mut()
                    .ok_or_else(|| at(i, "a property before any element".into()))?;
                let value = Scalar::parse(value_type).ok_or_else(|| {
                    at(
                        i,
                        format!("unknown type \"{}\"", crate::limits::echo(value_type)),
                    )
                })?;
                element.properties.push(Property {
                    name: property.to_string(),
                    list: None,
                    value,
                });
            }
            _ => {
                return Err(at(
                    i,
                    format!(
                        "unreadable header line \"{}\"",
                        crate::limits::echo(text.trim())
                    ),
                ))
            }
        }
    }
    let encoding = encoding.ok_or_else(|| format!("{name}: the header has no \"format\" line"))?;
    Ok((encoding, elements, body_start, lines.len()))
}

/// The body of the file, as rows of values; each property of a row is a list of numbers
/// (one number for a scalar property).
enum Source<'a> {
    Ascii(AsciiSource<'a>),
    Binary {
        bytes: &'a [u8],
        at: usize,
        big: bool,
    },
}

struct AsciiSource<'a> {
    lines: Vec<&'a str>,
    next: usize,
    /// 1-based line number of `lines[0]`.
    first_line: usize,
}

impl<'a> AsciiSource<'a> {
    fn new(bytes: &'a [u8], start: usize, header_lines: usize, name: &str) -> Result<Self, String> {
        let text = std::str::from_utf8(&bytes[start..]).map_err(|e| {
            format!(
                "{name}: the ASCII body is not text (byte {} is not UTF-8)",
                start + e.valid_up_to()
            )
        })?;
        Ok(AsciiSource {
            lines: text.lines().collect(),
            next: 0,
            first_line: header_lines + 1,
        })
    }
}

impl Source<'_> {
    /// Where the reader is, for a message: `file:LINE:` or `file: byte N:`.
    fn located(&self, name: &str, message: String) -> String {
        match self {
            Source::Ascii(a) => format!(
                "{name}:{}: {message}",
                a.first_line + a.next.saturating_sub(1)
            ),
            Source::Binary { at, .. } => format!("{name}: byte {at}: {message}"),
        }
    }

    /// Refuse an element whose count cannot fit in what is left of the file, before
    /// anything is allocated for it.
    fn check_room(&self, element: &Element, name: &str) -> Result<(), String> {
        let (left, per_row, unit) = match self {
            Source::Ascii(a) => (a.lines.len() - a.next, 1usize, "lines"),
            Source::Binary { bytes, at, .. } => {
                let row: usize = element
                    .properties
                    .iter()
                    .map(|p| p.list.map_or(p.value.size(), |c| c.size()))
                    .sum();
                (bytes.len() - at, row.max(1), "bytes")
            }
        };
        if element
            .count
            .checked_mul(per_row)
            .is_none_or(|need| need > left)
        {
            return Err(self.located(
                name,
                format!(
                    "element \"{}\" declares {} rows but only {left} {unit} are left (the file \
                     is truncated, or the count is wrong)",
                    crate::limits::echo(&element.name),
                    element.count
                ),
            ));
        }
        Ok(())
    }

    fn row(&mut self, element: &Element, name: &str) -> Result<Vec<Vec<f64>>, String> {
        match self {
            Source::Ascii(a) => {
                let Some(line) = a.lines.get(a.next) else {
                    return Err(format!(
                        "{name}: the file ends inside element \"{}\"",
                        element.name
                    ));
                };
                a.next += 1;
                let line_no = a.first_line + a.next - 1;
                let mut words = line.split_ascii_whitespace();
                let mut row = Vec::with_capacity(element.properties.len());
                let mut word = |what: &str, t: Scalar| -> Result<f64, String> {
                    let w = words.next().ok_or_else(|| {
                        format!(
                            "{name}:{line_no}: element \"{}\": the line ends before {what}",
                            element.name
                        )
                    })?;
                    // An f32 property reads as f32 directly: a decimal that names an f32
                    // exactly could round differently through f64.
                    let parsed = if t == Scalar::F32 {
                        w.parse::<f32>().map(f64::from).ok()
                    } else {
                        w.parse::<f64>().ok()
                    };
                    let v: f64 = parsed.ok_or(()).map_err(|_| {
                        format!(
                            "{name}:{line_no}: element \"{}\" {what}: \"{}\" is not a number",
                            element.name,
                            crate::limits::echo(w)
                        )
                    })?;
                    if t.is_integer() && v.fract() != 0.0 {
                        return Err(format!("{name}:{line_no}: element \"{}\" {what}: \"{w}\" is not a whole number", element.name));
                    }
                    Ok(v)
                };
                for p in &element.properties {
                    let what = format!("property \"{}\"", p.name);
                    match p.list {
                        None => row.push(vec![word(&what, p.value)?]),
                        Some(c) => {
                            let n = word(&what, c)?;
                            if !(n >= 0.0 && n <= MAX_POLYGON_CORNERS as f64) {
                                return Err(format!("{name}:{line_no}: {what}: a list of {n} values (at most {MAX_POLYGON_CORNERS})"));
                            }
                            let mut list = Vec::with_capacity(n as usize);
                            for _ in 0..n as usize {
                                list.push(word(&what, p.value)?);
                            }
                            row.push(list);
                        }
                    }
                }
                if let Some(extra) = words.next() {
                    return Err(format!(
                        "{name}:{line_no}: element \"{}\": unexpected \"{}\" after the last property",
                        element.name,
                        crate::limits::echo(extra)
                    ));
                }
                Ok(row)
            }
            Source::Binary { bytes, at, big } => {
                let mut row = Vec::with_capacity(element.properties.len());
                for p in &element.properties {
                    match p.list {
                        None => row.push(vec![scalar(bytes, at, *big, p.value, name, &p.name)?]),
                        Some(c) => {
                            let list_at = *at;
                            let n = scalar(bytes, at, *big, c, name, &p.name)?;
                            if !(n >= 0.0 && n <= MAX_POLYGON_CORNERS as f64) {
                                return Err(format!("{name}: byte {list_at}: property \"{}\": a list of {n} values (at most {MAX_POLYGON_CORNERS})", p.name));
                            }
                            let mut list = Vec::with_capacity(n as usize);
                            for _ in 0..n as usize {
                                list.push(scalar(bytes, at, *big, p.value, name, &p.name)?);
                            }
                            row.push(list);
                        }
                    }
                }
                Ok(row)
            }
        }
    }
}

fn scalar(
    bytes: &[u8],
    at: &mut usize,
    big: bool,
    t: Scalar,
    name: &str,
    property: &str,
) -> Result<f64, String> {
    let size = t.size();
    let Some(b) = bytes.get(*at..*at + size) else {
        return Err(format!(
            "{name}: byte {}: the file ends inside property \"{property}\" ({} bytes left, {size} needed)",
            *at,
            bytes.len().saturating_sub(*at)
        ));
    };
    *at += size;
    let mut a = [0u8; 8];
    a[..size].copy_from_slice(b);
    if big {
        a[..size].reverse();
    }
    Ok(match t {
        Scalar::I8 => a[0] as i8 as f64,
        Scalar::U8 => a[0] as f64,
        Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
        Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
        Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
        Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
        Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
        Scalar::F64 => f64::from_le_bytes(a),
    })
}

/// Write a mesh as PLY: positions, then normals, UVs and tangents when `with_normals` / the mesh has
/// them, and triangles as `uchar`-counted `uint` lists. Binary encodings store the `f32`
/// values bit for bit, so a mesh read back is the mesh written; ASCII writes each `f32` in
/// its shortest form that reads back to the same value.
pub fn write(mesh: &TriangleMesh, with_normals: bool, encoding: Encoding) -> Vec<u8> {
    let uvs = mesh
        .uvs
        .as_ref()
        .filter(|u| u.len() == mesh.positions.len());
    let tangents = mesh
        .tangents
        .as_ref()
        .filter(|t| t.len() == mesh.positions.len());
    let format = match encoding {
        Encoding::Ascii => "ascii",
        Encoding::BinaryLittleEndian => "binary_little_endian",
        Encoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut head = format!(
        "ply\nformat {format} 1.0\ncomment written by Lustre\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\n",
        mesh.positions.len()
    );
    if with_normals {
        head.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if uvs.is_some() {
        head.push_str("property float u\nproperty float v\n");
    }
    if tangents.is_some() {
        head.push_str("property float tx\nproperty float ty\nproperty float tz\n");
    }
    head.push_str(&format!(
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.indices.len()
    ));
    let mut out = head.into_bytes();
    let vertex = |i: usize| {
        let mut v = mesh.positions[i].to_array().to_vec();
        if with_normals {
            v.extend(mesh.normals[i].to_array());
        }
        if let Some(u) = uvs {
            v.extend(u[i].to_array());
        }
        if let Some(t) = tangents {
            v.extend(t[i].to_array());
        }
        v
    };
    let big = encoding == Encoding::BinaryBigEndian;
    for i in 0..mesh.positions.len() {
        let values = vertex(i);
        if encoding == Encoding::Ascii {
            let words: Vec<String> = values.iter().map(|x| format!("{x:?}")).collect();
            out.extend(words.join(" ").as_bytes());
            out.push(b'\n');
        } else {
            for x in values {
                out.extend(if big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                });
            }
        }
    }
    for t in &mesh.indices {
        if encoding == Encoding::Ascii {
            out.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).as_bytes());
        } else {
            out.push(3);
            for i in t {
                out.extend(if big {
                    i.to_be_bytes()
                } else {
                    i.to_le_bytes()
                });
            }
        }
    }
    out
}
