//! A small glTF writer for tests: a quad mesh (4 vertices with normals and UVs, 6 u16
//! indices) placed by a node hierarchy, a perspective camera and a point and a spot light.
//! The same JSON is written as `.gltf` + `.bin` or as one `.glb`.

/// The binary buffer: positions (48 bytes), normals (48), UVs (32), indices (12).
pub fn quad_buffer() -> Vec<u8> {
    let mut b = Vec::new();
    for p in [
        [-0.5f32, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ] {
        for x in p {
            b.extend(x.to_le_bytes());
        }
    }
    for _ in 0..4 {
        for x in [0.0f32, 0.0, 1.0] {
            b.extend(x.to_le_bytes());
        }
    }
    for uv in [[0.0f32, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] {
        for x in uv {
            b.extend(x.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// The document; `buffer_uri` is None for a GLB's binary chunk.
pub fn quad_json(buffer_uri: Option<&str>, buffer_len: usize) -> String {
    let uri = buffer_uri.map_or(String::new(), |u| format!("\"uri\": \"{u}\", "));
    let albedo = data_uri(
        "image/png",
        &png_rgb8(
            2,
            2,
            &[200, 40, 40, 40, 200, 40, 40, 40, 200, 255, 255, 255],
        ),
    );
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual", "EXT_made_up"],
  "scene": 0,
  "scenes": [{{"nodes": [0, 3, 4, 5]}}],
  "nodes": [
    {{"name": "root", "translation": [1, 0, 0], "scale": [2, 2, 2], "children": [1, 2]}},
    {{"name": "child", "translation": [0, 1, 0], "mesh": 0}},
    {{"name": "by_matrix", "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0.5,-1,0.25,1], "mesh": 0}},
    {{"name": "camera", "translation": [0, 0, 10], "camera": 0}},
    {{"name": "lamp", "translation": [0, 4, 4], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
    {{"name": "spot", "translation": [0, 0, 6], "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}}
  ],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.75, "aspectRatio": 1.5, "znear": 0.5, "zfar": 50}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [
    {{"name": "lamp", "type": "point", "color": [1, 0.5, 0.25], "intensity": 6830}},
    {{"name": "spot", "type": "spot", "intensity": 1366, "spot": {{"innerConeAngle": 0.2, "outerConeAngle": 0.5}}}}
  ]}}}},
  "materials": [{{"name": "red", "pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.1, 0.1, 1], "metallicFactor": 0.25, "roughnessFactor": 0.5}}, "occlusionTexture": {{"index": 0}}}}],
  "textures": [{{"source": 0}}],
  "images": [{{"uri": "{albedo}"}}],
  "meshes": [{{"name": "quad", "primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}}, "indices": 3, "material": 0}}]}}],
  "buffers": [{{{uri}"byteLength": {buffer_len}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 96}},
    {{"buffer": 0, "byteOffset": 96, "byteLength": 32}},
    {{"buffer": 0, "byteOffset": 128, "byteLength": 12}}
  ],
  "accessors": [
    {{"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5,-0.5,0], "max": [0.5,0.5,0]}},
    {{"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3"}},
    {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
    {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ]
}}"#
    )
}

#[allow(dead_code)] // the CLI tests use only the .gltf form
/// A GLB: header, JSON chunk (padded with spaces), BIN chunk (padded with zeros).
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(&j);
    out.extend((b.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(&b);
    out
}

/// An 8-bit RGB PNG of `width` x `height` texels, rows top to bottom, stored without
/// compression (zlib "stored" blocks), so a test knows every byte of the image.
#[allow(dead_code)]
pub fn png_rgb8(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    assert_eq!(rgb.len(), (width * height * 3) as usize);
    let mut raw = Vec::new();
    for row in rgb.chunks_exact(width as usize * 3) {
        raw.push(0); // filter type None
        raw.extend(row);
    }
    let mut z = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = raw.chunks(65535).collect();
    for (i, b) in blocks.iter().enumerate() {
        z.push(u8::from(i + 1 == blocks.len()));
        z.extend((b.len() as u16).to_le_bytes());
        z.extend((!(b.len() as u16)).to_le_bytes());
        z.extend(*b);
    }
    let (mut a, mut b) = (1u32, 0u32);
    for &x in &raw {
        a = (a + x as u32) % 65521;
        b = (b + a) % 65521;
    }
    z.extend(((b << 16) | a).to_be_bytes());
    let mut ihdr = Vec::new();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]); // 8 bits, RGB, deflate, no filter, no interlace
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    for (kind, data) in [
        (&b"IHDR"[..], ihdr),
        (&b"IDAT"[..], z),
        (&b"IEND"[..], Vec::new()),
    ] {
        out.extend((data.len() as u32).to_be_bytes());
        let mut chunk = kind.to_vec();
        chunk.extend(&data);
        out.extend(&chunk);
        out.extend(crc32(&chunk).to_be_bytes());
    }
    out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A base64 `data:` URI.
#[allow(dead_code)]
pub fn data_uri(mime: &str, bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = format!("data:{mime};base64,");
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}
