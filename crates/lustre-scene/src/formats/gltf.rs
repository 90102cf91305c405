//! glTF 2.0 scenes (`.gltf` with its buffers, or `.glb`), through the `gltf` crate's
//! document model; the buffers are read by this module with bounded reads and every
//! accessor is checked against its buffer view and buffer before a byte is read.
//!
//! What maps to what (the full table is in `docs/formats.md`):
//!
//! - the default scene (else the first), its node hierarchy, each node's matrix or TRS
//!   composed parent-first; a mesh primitive becomes an `[[object]]` with the node's world
//!   matrix as one `matrix` step;
//! - primitives of mode TRIANGLES, with POSITION, NORMAL, TEXCOORD_n, TANGENT (xyz) and
//!   indices; other modes are refused by name;
//! - the first camera met: eye, look-at and up from its node; perspective: `yfov` as the
//!   vertical field of view, `aspectRatio` as the image's width / height; orthographic:
//!   `2 ymag` as the view's height, `xmag / ymag` as the aspect; `znear`/`zfar`;
//! - KHR_lights_punctual: point and spot (candela) and directional (lux) lights, divided by
//!   683 lm/W to radiant intensity (W/sr) and irradiance (W/m^2); spot cones use the
//!   extension's own falloff (spot profile `"gltf"`);
//! - metallic-roughness materials onto `principled`: base_color = baseColorFactor (rgb),
//!   metallic, roughness, specular = 0.5 (F0 = 0.04, glTF's dielectric reflectance);
//!   emissiveFactor (times KHR_materials_emissive_strength) makes the object emissive.
//!
//! - base-colour and metallic-roughness textures with their samplers, UV sets and
//!   `KHR_texture_transform` (gltf_textures.rs); sparse accessors (gltf_accessor.rs).
//!
//! Normal, occlusion and emissive textures are named in a warning and not applied;
//! unsupported extensions are listed.

use super::gltf_buffers::{decode_data_uri, glb_bin_offset, BufferOrigin};
use super::scene_text::{self as text, Imported, MeshFile, UniqueNames};
use super::{gltf_accessor, gltf_textures};
use crate::limits::echo;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;
use lustre_core::math::{Mat4, Vec2, Vec3};
use lustre_core::mesh::TriangleMesh;
use std::collections::HashSet;
use std::fmt::Write;
use std::path::Path;

/// Luminous efficacy of 555 nm light, lm/W: candela -> W/sr and lux -> W/m^2.
pub const LUMENS_PER_WATT: f32 = 683.0;
pub use super::gltf_accessor::MAX_ACCESSOR_COUNT;
/// Deepest node hierarchy followed.
pub const MAX_NODE_DEPTH: usize = 256;
/// The extensions this importer reads.
pub const SUPPORTED_EXTENSIONS: [&str; 3] = [
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
];

/// Import a `.gltf` or `.glb` file; buffers named by relative URIs are read from its folder.
pub fn import_file(path: &Path) -> Result<Imported, String> {
    let name = path.display().to_string();
    let bytes = lustre_core::io::read_bounded(path, lustre_core::io::MAX_MESH_FILE_BYTES)
        .map_err(|e| format!("{name}: cannot read the file: {}", e.reason))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let stem = path
        .file_stem()
        .map_or("gltf".to_string(), |s| s.to_string_lossy().into_owned());
    import_bytes(&bytes, &name, &stem, |uri| {
        let p = base.join(uri);
        lustre_core::io::read_bounded(&p, lustre_core::io::MAX_MESH_FILE_BYTES)
            .map_err(|e| format!("cannot read '{}': {}", p.display(), e.reason))
    })
}

/// Import glTF bytes. `name` names the file in messages, `stem` prefixes the mesh files
/// the scene text names, and `read_uri` supplies an external buffer's bytes.
pub fn import_bytes(
    bytes: &[u8],
    name: &str,
    stem: &str,
    read_uri: impl Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<Imported, String> {
    // The gltf crate subtracts the header's size from the declared length unchecked.
    if bytes.len() >= 12 && bytes.starts_with(b"glTF") {
        let declared = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if declared < 12 {
            return Err(format!(
                "{name}: byte 8: the GLB header declares a total length of {declared} bytes, \
                 less than the 12-byte header itself"
            ));
        }
    }
    let raw = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| format!("{name}: not a valid glTF 2.0 file: {e}"))?;
    check_attribute_indices(raw.document.as_json(), name)?;
    let document = gltf::Document::from_json(raw.document.as_json().clone())
        .map_err(|e| format!("{name}: not a valid glTF 2.0 file: {e}"))?;
    let doc = gltf::Gltf {
        document,
        blob: raw.blob,
    };
    let bin_offset = glb_bin_offset(bytes);
    let mut warnings = Vec::new();
    let unsupported: Vec<&str> = doc
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .collect();
    if !unsupported.is_empty() {
        warnings.push(format!(
            "{name}: extensions not supported, ignored: {}",
            unsupported.join(", ")
        ));
    }
    // Buffers, each checked against its declared length.
    let mut buffers = Vec::new();
    for b in doc.buffers() {
        let (data, origin) = match b.source() {
            gltf::buffer::Source::Bin => (
                doc.blob.clone().ok_or_else(|| {
                    format!(
                        "{name}: buffer {} is the GLB's binary chunk, but the file has none",
                        b.index()
                    )
                })?,
                BufferOrigin::Glb(bin_offset),
            ),
            gltf::buffer::Source::Uri(uri) => match uri.strip_prefix("data:") {
                Some(data) => (
                    decode_data_uri(data)
                        .map_err(|e| format!("{name}: buffer {}: {e}", b.index()))?,
                    BufferOrigin::Uri(format!("the data URI of buffer {}", b.index())),
                ),
                None => (
                    read_uri(uri).map_err(|e| format!("{name}: buffer {}: {e}", b.index()))?,
                    BufferOrigin::Uri(format!("'{}'", echo(uri))),
                ),
            },
        };
        if data.len() < b.length() {
            return Err(format!(
                "{name}: buffer {} declares {} bytes but {} holds {} (truncated)",
                b.index(),
                b.length(),
                origin.describe(),
                data.len()
            ));
        }
        buffers.push((data, origin));
    }
    let images = gltf_textures::Images::read(&doc, name, stem, &buffers, &read_uri)?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| format!("{name}: the file has no scene"))?;

    let mut out = Out {
        name,
        stem,
        buffers: &buffers,
        images,
        warnings,
        objects: String::new(),
        lights: String::new(),
        camera: None,
        cameras_skipped: 0,
        materials: Vec::new(),
        material_names: UniqueNames::default(),
        object_names: UniqueNames::default(),
        meshes: Vec::new(),
        mesh_written: HashSet::new(),
        seen_nodes: HashSet::new(),
        bounds: (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
    };
    for node in scene.nodes() {
        out.node(&doc, node, Mat4::IDENTITY, 0)?;
    }
    out.finish(&doc)
}

/// Every attribute's accessor index in range, checked before the `gltf` crate's
/// validation, whose POSITION check indexes the accessor list before checking the index.
fn check_attribute_indices(root: &gltf::json::Root, name: &str) -> Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for index in prim.attributes.values() {
                if index.value() >= root.accessors.len() {
                    return Err(format!(
                        "{name}: mesh {m} primitive {p}: attribute accessor {} does not exist                          (the file has {} accessors)",
                        index.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

struct Out<'a> {
    name: &'a str,
    stem: &'a str,
    buffers: &'a [(Vec<u8>, BufferOrigin)],
    /// The images of the applied textures (gltf_textures.rs).
    images: gltf_textures::Images,
    warnings: Vec<String>,
    objects: String,
    lights: String,
    camera: Option<String>,
    cameras_skipped: usize,
    /// Material index (None: glTF's default material) and its scene name, in first use.
    materials: Vec<(Option<usize>, String)>,
    material_names: UniqueNames,
    object_names: UniqueNames,
    meshes: Vec<(String, MeshFile)>,
    mesh_written: HashSet<String>,
    seen_nodes: HashSet<usize>,
    bounds: (Vec3, Vec3),
}

impl Out<'_> {
    fn node(
        &mut self,
        doc: &gltf::Document,
        node: gltf::Node,
        parent: Mat4,
        depth: usize,
    ) -> Result<(), String> {
        let label = node_label(&node);
        if !self.seen_nodes.insert(node.index()) {
            return Err(format!(
                "{}: {label} appears twice in the scene's hierarchy (a glTF node hierarchy is a tree)",
                self.name
            ));
        }
        if depth > MAX_NODE_DEPTH {
            return Err(format!(
                "{}: {label} is nested deeper than {MAX_NODE_DEPTH} levels",
                self.name
            ));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(format!(
                "{}: {label}: its transform is not finite",
                self.name
            ));
        }
        if node.skin().is_some() || node.weights().is_some() {
            self.warnings.push(format!(
                "{}: {label}: skinning and morph targets are ignored (the rest pose is drawn)",
                self.name
            ));
        }
        if let Some(mesh) = node.mesh() {
            self.mesh(doc, &node, &mesh, world)?;
        }
        if let Some(camera) = node.camera() {
            self.camera(&camera, world);
        }
        if let Some(light) = node.light() {
            self.light(&node, &light, world)?;
        }
        for child in node.children() {
            self.node(doc, child, world, depth + 1)?;
        }
        Ok(())
    }

    fn mesh(
        &mut self,
        doc: &gltf::Document,
        node: &gltf::Node,
        mesh: &gltf::Mesh,
        world: Mat4,
    ) -> Result<(), String> {
        let _ = doc;
        let mesh_label = mesh.name().map_or(format!("mesh {}", mesh.index()), |n| {
            format!("mesh {} \"{}\"", mesh.index(), echo(n))
        });
        for prim in mesh.primitives() {
            let what = format!("{mesh_label} primitive {}", prim.index());
            if prim.mode() != Mode::Triangles {
                return Err(format!(
                    "{}: {what}: mode {} is not supported (Lustre renders TRIANGLES only)",
                    self.name,
                    mode_name(prim.mode())
                ));
            }
            let file = format!("{}.mesh{}.{}.ply", self.stem, mesh.index(), prim.index());
            if self.mesh_written.insert(file.clone()) {
                let (set, warning) = gltf_textures::uv_set(&prim.material(), self.name);
                self.warnings.extend(warning);
                let m = self.primitive(&prim, &what, set)?;
                self.meshes.push((file.clone(), m));
            }
            let m = &self
                .meshes
                .iter()
                .find(|(f, _)| *f == file)
                .expect("just stored")
                .1;
            let (lo, hi) = m.mesh.bounds();
            for corner in 0..8 {
                let p = Vec3::new(
                    if corner & 1 == 0 { lo.x } else { hi.x },
                    if corner & 2 == 0 { lo.y } else { hi.y },
                    if corner & 4 == 0 { lo.z } else { hi.z },
                );
                let w = world.transform_point3(p);
                if w.is_finite() {
                    self.bounds = (self.bounds.0.min(w), self.bounds.1.max(w));
                }
            }
            let material = self.material(&prim.material());
            let node_name = node
                .name()
                .map_or(format!("node {}", node.index()), str::to_string);
            let object = self
                .object_names
                .take(&format!("{node_name}/{}", prim.index()));
            let _ = writeln!(self.objects, "\n[[object]]\nname = {}\nshape = \"mesh\"\nfile = {}\nmaterial = {}\ntransform = {}",
                text::quote(&object), text::quote(&file), text::quote(&material), text::matrix_step(&world));
            let emissive = prim.material().emissive_factor();
            let strength = prim.material().emissive_strength().unwrap_or(1.0);
            let emission = emissive.map(|c| c * strength);
            if emission.iter().any(|&c| c > 0.0) {
                let _ = writeln!(self.objects, "emission = {}", text::rgb(emission));
                if prim.material().double_sided() {
                    let _ = writeln!(self.objects, "two_sided = true");
                }
            }
        }
        Ok(())
    }

    fn primitive(
        &self,
        prim: &gltf::Primitive,
        what: &str,
        uv_set: u32,
    ) -> Result<MeshFile, String> {
        let positions_acc = prim
            .get(&Semantic::Positions)
            .ok_or_else(|| format!("{}: {what} has no POSITION attribute", self.name))?;
        let positions = self.read_vec3(&positions_acc, &format!("{what} POSITION"))?;
        let count = positions.len();
        let normals = match prim.get(&Semantic::Normals) {
            Some(a) => Some(self.read_vec3(&a, &format!("{what} NORMAL"))?),
            None => None,
        };
        // The UV set the material's textures read; v flipped to Lustre's convention
        // (v = 0 at an image's bottom row), which glTF puts at the top row.
        let set = uv_set;
        let uv_attr = format!("TEXCOORD_{set}");
        let uvs = match prim.get(&Semantic::TexCoords(set)) {
            Some(a) => {
                let v = self.read(&a, Dimensions::Vec2, &format!("{what} {uv_attr}"))?;
                Some(
                    v.chunks_exact(2)
                        .map(|c| Vec2::new(c[0] as f32, (1.0 - c[1]) as f32))
                        .collect::<Vec<_>>(),
                )
            }
            None if set > 0 => {
                return Err(format!(
                    "{}: {what}: its material's textures read {uv_attr}, which the primitive does not have",
                    self.name
                ))
            }
            None => None,
        };
        let tangents = match prim.get(&Semantic::Tangents) {
            Some(a) => {
                let v = self.read(&a, Dimensions::Vec4, &format!("{what} TANGENT"))?;
                Some(
                    v.chunks_exact(4)
                        .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
                        .collect::<Vec<_>>(),
                )
            }
            None => None,
        };
        for (attr, n) in [
            ("NORMAL", normals.as_ref().map(Vec::len)),
            (uv_attr.as_str(), uvs.as_ref().map(Vec::len)),
            ("TANGENT", tangents.as_ref().map(Vec::len)),
        ] {
            if let Some(n) = n.filter(|&n| n != count) {
                return Err(format!(
                    "{}: {what}: {attr} has {n} elements but POSITION has {count}",
                    self.name
                ));
            }
        }
        let indices: Vec<u32> = match prim.indices() {
            Some(a) => {
                if !matches!(a.data_type(), DataType::U8 | DataType::U16 | DataType::U32) {
                    return Err(format!("{}: {what} indices (accessor {}): component type {:?} (indices are unsigned integers)", self.name, a.index(), a.data_type()));
                }
                let v = self.read(&a, Dimensions::Scalar, &format!("{what} indices"))?;
                let mut out = Vec::with_capacity(v.len());
                for (i, x) in v.into_iter().enumerate() {
                    if x >= count as f64 {
                        return Err(format!(
                            "{}: {what} indices (accessor {}): index {i} is {x}, out of range (POSITION has {count} vertices)",
                            self.name,
                            a.index()
                        ));
                    }
                    out.push(x as u32);
                }
                out
            }
            None => (0..count as u32).collect(),
        };
        if !indices.len().is_multiple_of(3) {
            return Err(format!(
                "{}: {what}: {} indices is not a whole number of triangles",
                self.name,
                indices.len()
            ));
        }
        let has_normals = normals.is_some();
        let mesh = TriangleMesh {
            positions,
            normals: normals.unwrap_or_else(|| vec![Vec3::ZERO; count]),
            tangents,
            uvs,
            indices: indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        };
        Ok(MeshFile { mesh, has_normals })
    }

    fn read_vec3(&self, a: &gltf::Accessor, what: &str) -> Result<Vec<Vec3>, String> {
        let v = self.read(a, Dimensions::Vec3, what)?;
        Ok(v.chunks_exact(3)
            .map(|c| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32))
            .collect())
    }

    /// An accessor's elements as numbers (see [`gltf_accessor::read`]).
    fn read(&self, a: &gltf::Accessor, dims: Dimensions, what: &str) -> Result<Vec<f64>, String> {
        gltf_accessor::read(self.buffers, self.name, a, dims, what)
    }

    /// The scene name of a primitive's material, written on first use.
    fn material(&mut self, m: &gltf::Material) -> String {
        if let Some((_, name)) = self.materials.iter().find(|(i, _)| *i == m.index()) {
            return name.clone();
        }
        let wanted = match (m.index(), m.name()) {
            (None, _) => "gltf_default".to_string(),
            (Some(_), Some(n)) => n.to_string(),
            (Some(i), None) => format!("material {i}"),
        };
        let name = self.material_names.take(&wanted);
        self.materials.push((m.index(), name.clone()));
        name
    }

    fn camera(&mut self, camera: &gltf::Camera, world: Mat4) {
        if self.camera.is_some() {
            self.cameras_skipped += 1;
            return;
        }
        // (aspect ratio, the projection's lines of the [camera] table, znear, zfar).
        let (aspect, projection, znear, zfar) = match camera.projection() {
            gltf::camera::Projection::Perspective(p) => (
                p.aspect_ratio(),
                format!("fov = {}\n", text::num(p.yfov().to_degrees())),
                p.znear(),
                p.zfar(),
            ),
            // xmag and ymag are half the view's width and height (glTF 2.0, 3.10.3).
            gltf::camera::Projection::Orthographic(o) => (
                Some(o.xmag() / o.ymag()),
                format!(
                    "projection = \"orthographic\"\nview_height = {}\n",
                    text::num(2.0 * o.ymag().abs())
                ),
                o.znear(),
                Some(o.zfar()),
            ),
        };
        let eye = world.transform_point3(Vec3::ZERO);
        let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
        let (width, height) = match aspect {
            Some(aspect) if aspect.is_finite() && aspect > 0.0 => match exact_size(aspect) {
                Some(size) => size,
                None => {
                    let h = 480u32;
                    let w = ((aspect * h as f32).round() as u32)
                        .clamp(1, crate::limits::MAX_RESOLUTION as u32);
                    self.warnings.push(format!(
                        "{}: camera aspect ratio {aspect} is not a ratio of whole pixels near 480 rows; the image is {w} x {h}",
                        self.name
                    ));
                    (w, h)
                }
            },
            _ => (640, 480),
        };
        let mut s = String::new();
        let _ = write!(s, "[camera]\neye = {}\nlook_at = {}\nup = {}\n{projection}width = {width}\nheight = {height}\nnear = {}\n",
            text::vec3(eye), text::vec3(eye + forward), text::vec3(up), text::num(znear));
        match zfar {
            Some(f) => {
                let _ = writeln!(s, "far = {}", text::num(f));
            }
            None => s.push_str("far = @FAR@\n"),
        }
        self.camera = Some(s);
    }

    fn light(
        &mut self,
        node: &gltf::Node,
        light: &gltf::khr_lights_punctual::Light,
        world: Mat4,
    ) -> Result<(), String> {
        use gltf::khr_lights_punctual::Kind;
        let name = light
            .name()
            .map_or(format!("light {}", light.index()), str::to_string);
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(-Vec3::Z).normalize_or_zero();
        let intensity = light.intensity() / LUMENS_PER_WATT;
        if light.range().is_some() {
            self.warnings.push(format!("{}: {}: light \"{}\": range is ignored (the light falls off as 1/d^2 to every distance)", self.name, node_label(node), echo(&name)));
        }
        let mut s = format!(
            "\n[[light]]\nname = {}\ncolor = {}\nintensity = {}\n",
            text::quote(&name),
            text::rgb(light.color()),
            text::num(intensity)
        );
        match light.kind() {
            Kind::Directional => {
                let _ = writeln!(
                    s,
                    "type = \"directional\"\ndirection = {}",
                    text::vec3(direction)
                );
            }
            Kind::Point => {
                let _ = writeln!(s, "type = \"point\"\nposition = {}", text::vec3(position));
            }
            Kind::Spot {
                inner_cone_angle,
                outer_cone_angle,
            } => {
                let _ = writeln!(s, "type = \"spot\"\nposition = {}\ndirection = {}\ncutoff = {}\nprofile = \"gltf\"\ninner_angle = {}",
                    text::vec3(position), text::vec3(direction), text::num(outer_cone_angle.to_degrees()), text::num(inner_cone_angle.to_degrees()));
            }
        }
        self.lights.push_str(&s);
        Ok(())
    }

    fn finish(mut self, doc: &gltf::Document) -> Result<Imported, String> {
        if self.cameras_skipped > 0 {
            self.warnings.push(format!(
                "{}: the first camera is used; {} other(s) ignored",
                self.name, self.cameras_skipped
            ));
        }
        let (lo, hi) = self.bounds;
        let camera = match self.camera.take() {
            Some(c) => {
                let center = 0.5 * (lo + hi);
                let radius = 0.5 * (hi - lo).length();
                let far = if radius.is_finite() {
                    (radius * 4.0 + center.length() * 2.0).max(1.0)
                } else {
                    1000.0
                };
                c.replace("@FAR@", &text::num(far))
            }
            None => {
                self.warnings.push(format!(
                    "{}: the scene has no camera; one is placed to frame it",
                    self.name
                ));
                let (eye, look, near, far) = text::framing_camera(lo, hi);
                format!(
                    "[camera]\neye = {}\nlook_at = {}\nfov = 45\nnear = {}\nfar = {}\n",
                    text::vec3(eye),
                    text::vec3(look),
                    text::num(near),
                    text::num(far)
                )
            }
        };
        let mut toml = format!(
            "# Imported from {} by Lustre: see docs/formats.md for what maps to what.\n\n{camera}\n\
             [render]\nrenderer = \"raster\"\nshading = \"phong\"\nconvention = \"radiometric\"\n",
            self.name.rsplit('/').next().unwrap_or(self.name)
        );
        for (index, name) in &self.materials {
            let Some(m) = index.and_then(|i| doc.materials().nth(i)) else {
                // glTF's default material: white, fully metallic, fully rough (3.9.6).
                let _ = write!(toml, "\n[[material]]\nname = {}\nmodel = \"principled\"\nbase_color = [1.0, 1.0, 1.0]\nmetallic = 1.0\nroughness = 1.0\nspecular = 0.5\n", text::quote(name));
                continue;
            };
            let pbr = m.pbr_metallic_roughness();
            let [r, g, b, a] = pbr.base_color_factor();
            let what = |slot: &str| format!("{}: material \"{}\" {slot}", self.name, echo(name));
            let mut base_color = text::rgb([r, g, b]);
            let mut metallic = text::num(pbr.metallic_factor());
            let mut roughness = text::num(pbr.roughness_factor());
            if let Some(info) = pbr.base_color_texture() {
                base_color = gltf_textures::texture_table(
                    &info,
                    &self.images,
                    "srgb",
                    None,
                    &base_color,
                    &mut self.warnings,
                    &what("baseColorTexture"),
                );
            }
            if let Some(info) = pbr.metallic_roughness_texture() {
                let w = what("metallicRoughnessTexture");
                metallic = gltf_textures::texture_table(
                    &info,
                    &self.images,
                    "linear",
                    Some(2),
                    &metallic,
                    &mut self.warnings,
                    &w,
                );
                // The sampler's warnings are said once, for the metallic reading.
                let mut again = Vec::new();
                roughness = gltf_textures::texture_table(
                    &info,
                    &self.images,
                    "linear",
                    Some(1),
                    &roughness,
                    &mut again,
                    &w,
                );
            }
            let _ = write!(toml, "\n[[material]]\nname = {}\nmodel = \"principled\"\nbase_color = {base_color}\nmetallic = {metallic}\nroughness = {roughness}\nspecular = 0.5\n",
                text::quote(name));
            if let Some(info) = m.normal_texture() {
                let table = gltf_textures::normal_map_table(
                    &info,
                    &self.images,
                    &mut self.warnings,
                    &what("normalTexture"),
                );
                let _ = writeln!(toml, "normal_map = {table}");
            }
            if a < 1.0 || m.alpha_mode() != gltf::material::AlphaMode::Opaque {
                self.warnings.push(format!("{}: material \"{}\": alpha (base colour alpha {a}, mode {:?}) is ignored; the surface is opaque", self.name, echo(name), m.alpha_mode()));
            }
            let mut textures = Vec::new();
            let mut note = |slot: &str, t: Option<gltf::texture::Texture>| {
                if let Some(t) = t {
                    let image = t.source();
                    let from = match image.source() {
                        gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                            format!("'{}'", echo(uri))
                        }
                        _ => format!("embedded image {}", image.index()),
                    };
                    textures.push(format!("{slot} ({from})"));
                }
            };
            note(
                "occlusionTexture",
                m.occlusion_texture().map(|i| i.texture()),
            );
            note("emissiveTexture", m.emissive_texture().map(|i| i.texture()));
            if !textures.is_empty() {
                self.warnings.push(format!(
                    "{}: material \"{}\": textures not applied (docs/formats.md says why): {}",
                    self.name,
                    echo(name),
                    textures.join(", ")
                ));
            }
        }
        toml.push_str(&self.lights);
        toml.push_str(&self.objects);
        if self.objects.is_empty() {
            return Err(format!("{}: the scene has no mesh to draw", self.name));
        }
        Ok(Imported {
            toml,
            meshes: self.meshes,
            images: self.images.files,
            warnings: self.warnings,
        })
    }
}

/// A whole-pixel image size of exactly this aspect ratio, height between 360 and 1080.
fn exact_size(aspect: f32) -> Option<(u32, u32)> {
    (360u32..=1080).find_map(|h| {
        let w = aspect as f64 * h as f64;
        let r = w.round();
        ((w - r).abs() < 1e-4 && r >= 1.0 && r <= crate::limits::MAX_RESOLUTION as f64)
            .then_some((r as u32, h))
    })
}

fn node_label(node: &gltf::Node) -> String {
    match node.name() {
        Some(n) => format!("node {} \"{}\"", node.index(), echo(n)),
        None => format!("node {}", node.index()),
    }
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}
