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
  "materials": [{{"name": "red", "pbrMetallicRoughness": {{"baseColorFactor": [0.8, 0.1, 0.1, 1], "metallicFactor": 0.25, "roughnessFactor": 0.5,
     "baseColorTexture": {{"index": 0}}}}}}],
  "textures": [{{"source": 0}}],
  "images": [{{"uri": "albedo.png"}}],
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
