//! Mitsuba 3 XML scenes (the documented subset of `docs/formats.md`), read with
//! `roxmltree` and turned into Lustre scene text.
//!
//! Read: `<default>` parameters and `$name` substitution, `<include>` (recursion refused),
//! `id`/`<ref>`, the `perspective` sensor (`fov` along `fov_axis`, `to_world`,
//! `near_clip`/`far_clip`) and the `orthographic` one with its `hdrfilm` size and its sampler's `sample_count`, the
//! `path`/`direct` integrators, shapes (`obj`, `ply`, `rectangle`, `cube`, `sphere`, `disk`,
//! `cylinder`), BSDFs (`diffuse`, `conductor`, `roughconductor`, `plastic`, `roughplastic`,
//! `twosided`; bsdf.rs; the `normalmap` and `bumpmap` adapters, relief.rs), their `bitmap` and `checkerboard` textures (texture.rs) and
//! emitters (`point`, `spot`, `directional`, `area`, `envmap`, `constant`).
//! Every error names the file, line and column of the element it is about.

mod bsdf;
mod iors;
mod props;
mod relief;
mod texture;

use super::scene_text::{self as text, Imported, MeshFile, UniqueNames};
use crate::limits::echo;
use glam::{DMat4, DVec3};
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use props::{attr, Props, Src};
use roxmltree::Node;
use std::collections::HashMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Deepest chain of `<include>`s followed.
pub const MAX_INCLUDE_DEPTH: usize = 16;
/// Deepest element nesting a BSDF may sit at (a `twosided` in a `twosided` in ...).
pub const MAX_NESTING: usize = 32;

const BSDFS: &str = "diffuse, conductor, roughconductor, plastic, roughplastic, dielectric, \
                     roughdielectric, thindielectric, twosided, normalmap, bumpmap";

const SHAPES: &str = "obj, ply, rectangle, cube, sphere, disk, cylinder";
const EMITTERS: &str = "point, spot, directional, area (inside a shape), envmap, constant";

/// Import a Mitsuba 3 scene file.
pub fn import_file(path: &Path) -> Result<Imported, String> {
    let mut m = Importer::new(path);
    m.file(path)?;
    m.finish(path)
}

/// Import Mitsuba XML text; `path` names it in messages and anchors the relative paths it
/// gives (an in-memory entry point for tests and fuzzing).
pub fn import_str(text: &str, path: &Path) -> Result<Imported, String> {
    let mut m = Importer::new(path);
    m.text(text, path)?;
    m.finish(path)
}

impl Importer {
    fn new(path: &Path) -> Importer {
        let stem = path
            .file_stem()
            .map_or("scene".to_string(), |s| s.to_string_lossy().into_owned());
        Importer {
            stem,
            defaults: HashMap::new(),
            includes: Vec::new(),
            bsdfs: HashMap::new(),
            textures: HashMap::new(),
            material_bodies: HashMap::new(),
            base: PathBuf::from("."),
            warnings: Vec::new(),
            materials: String::new(),
            objects: String::new(),
            lights: String::new(),
            environment: None,
            camera: None,
            render: String::new(),
            meshes: Vec::new(),
            names: UniqueNames::default(),
            material_count: 0,
        }
    }
}

struct Importer {
    stem: String,
    defaults: HashMap<String, String>,
    /// The files being read, outermost first: an `<include>` of one of them is a cycle.
    includes: Vec<PathBuf>,
    /// Material names by BSDF `id`.
    bsdfs: HashMap<String, String>,
    /// Lustre texture tables by top-level texture `id`.
    textures: HashMap<String, String>,
    /// The scene text of each material written so far (after its name line), by name.
    material_bodies: HashMap<String, String>,
    /// The folder of the file being read: texture files are relative to it.
    base: PathBuf,
    warnings: Vec<String>,
    materials: String,
    objects: String,
    lights: String,
    environment: Option<String>,
    camera: Option<String>,
    render: String,
    meshes: Vec<(String, MeshFile)>,
    names: UniqueNames,
    material_count: usize,
}

impl Importer {
    fn file(&mut self, path: &Path) -> Result<(), String> {
        let name = path.display().to_string();
        let text = lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_SCENE_FILE_BYTES)
            .map_err(|e| format!("{name}: cannot read the file: {}", e.reason))?;
        self.text(&text, path)
    }

    fn text(&mut self, text: &str, path: &Path) -> Result<(), String> {
        let name = path.display().to_string();
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let p = e.pos();
            format!("{name}:{}:{}: not well-formed XML: {e}", p.row, p.col)
        })?;
        let src = Src {
            name: &name,
            doc: &doc,
        };
        let root = doc.root_element();
        if root.tag_name().name() != "scene" {
            return Err(src.err(root, "a Mitsuba scene's root element is <scene>"));
        }
        if let Some(v) = root.attribute("version") {
            if !v.starts_with('3') && !v.starts_with("2.") {
                self.warnings.push(format!(
                    "{}: scene version {} (Lustre reads Mitsuba 3 scenes)",
                    src.at(root),
                    echo(v)
                ));
            }
        }
        let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        self.includes.push(canonical);
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let outer = std::mem::replace(&mut self.base, base.clone());
        for node in root.children().filter(Node::is_element) {
            self.top_level(src, node, &base)?;
        }
        self.base = outer;
        self.includes.pop();
        Ok(())
    }

    fn attr(&self, src: Src, node: Node, key: &str) -> Result<Option<String>, String> {
        attr(src, node, key, &self.defaults)
    }

    fn kind(&self, src: Src, node: Node) -> Result<String, String> {
        self.attr(src, node, "type")?
            .ok_or_else(|| src.err(node, "needs a \"type\""))
    }

    fn top_level(&mut self, src: Src, node: Node, base: &Path) -> Result<(), String> {
        match node.tag_name().name() {
            "default" => {
                let key = node.attribute("name").ok_or_else(|| src.err(node, "needs a \"name\""))?;
                let value = node.attribute("value").ok_or_else(|| src.err(node, "needs a \"value\""))?;
                self.defaults.entry(key.to_string()).or_insert_with(|| value.to_string());
            }
            "include" => {
                let file = self.attr(src, node, "filename")?.ok_or_else(|| src.err(node, "needs a \"filename\""))?;
                let path = base.join(&file);
                let canonical = src.readable(node, &path)?;
                if let Some(i) = self.includes.iter().position(|p| *p == canonical) {
                    let chain: Vec<String> = self.includes[i..].iter().chain([&canonical]).map(|p| p.display().to_string()).collect();
                    return Err(src.err(node, format!("recursive include: {}", chain.join(" -> "))));
                }
                if self.includes.len() >= MAX_INCLUDE_DEPTH {
                    return Err(src.err(node, format!("includes nested deeper than {MAX_INCLUDE_DEPTH}")));
                }
                self.file(&path)?;
            }
            "bsdf" => {
                self.bsdf(src, node)?;
            }
            "shape" => self.shape(src, node, base)?,
            "emitter" => self.emitter(src, node, base)?,
            "sensor" => self.sensor(src, node)?,
            "integrator" => self.integrator(src, node)?,
            "texture" => self.top_level_texture(src, node)?,
            "medium" | "phase" => self.warnings.push(format!(
                "{}: <{}> is not read (participating media are not supported by this importer)",
                src.at(node),
                node.tag_name().name()
            )),
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "unknown element <{}> (Lustre reads default, include, sensor, integrator, bsdf, shape, emitter)",
                        echo(other)
                    ),
                ))
            }
        }
        Ok(())
    }

    fn note_unread(&mut self, src: Src, node: Node, props: &Props, kind: &str) {
        let unread = props.unread(src);
        if !unread.is_empty() {
            self.warnings.push(format!(
                "{}: {} \"{kind}\": properties not read: {}",
                src.at(node),
                node.tag_name().name(),
                unread.join(", ")
            ));
        }
    }

    fn shape(&mut self, src: Src, node: Node, base: &Path) -> Result<(), String> {
        let kind = self.kind(src, node)?;
        let props = Props::read(src, node, &self.defaults)?;
        let to_world = props.transform(src, "to_world")?.unwrap_or(DMat4::IDENTITY);
        let mut material = None;
        let mut emission = None;
        for child in node.children().filter(Node::is_element) {
            match child.tag_name().name() {
                "bsdf" | "ref" => material = Some(self.bsdf(src, child)?),
                "emitter" => {
                    let t = self.kind(src, child)?;
                    if t != "area" {
                        return Err(src.err(
                            child,
                            format!("a shape's emitter must be \"area\", not \"{}\"", echo(&t)),
                        ));
                    }
                    let p = Props::read(src, child, &self.defaults)?;
                    emission = Some(p.color(src, "radiance", [1.0; 3], &mut self.warnings)?);
                    self.note_unread(src, child, &p, "area");
                }
                _ => {}
            }
        }
        let object = self.names.take(
            &self
                .attr(src, node, "id")?
                .unwrap_or_else(|| format!("{kind} shape")),
        );
        let mut out = format!("\n[[object]]\nname = {}\n", text::quote(&object));
        let mut placement = DMat4::IDENTITY;
        match kind.as_str() {
            "obj" | "ply" => {
                let file = props
                    .text(src, "filename")?
                    .ok_or_else(|| src.err(node, "needs a <string name=\"filename\">"))?;
                let location = crate::obj::Located::Disk(base.join(&file));
                let (obj, notes) = super::load_mesh(&location).map_err(|e| src.err(node, e))?;
                for n in notes {
                    self.warnings.push(format!("{}: {n}", src.at(node)));
                }
                let (mesh, has_normals) = merge_parts(obj);
                if mesh.indices.is_empty() {
                    return Err(
                        src.err(node, format!("'{}' has no triangles", location.describe()))
                    );
                }
                let stored = format!("{}.shape{}.ply", self.stem, self.meshes.len());
                self.meshes
                    .push((stored.clone(), MeshFile { mesh, has_normals }));
                let _ = write!(out, "shape = \"mesh\"\nfile = {}\n", text::quote(&stored));
                if props.get("face_normals").is_some() {
                    self.warnings.push(format!("{}: face_normals is not read (Lustre uses the file's normals, or computes them with a crease)", src.at(node)));
                }
            }
            "rectangle" => out.push_str("shape = \"quad\"\nsize = 2.0\n"),
            "cube" => out.push_str("shape = \"box\"\nsize = 2.0\n"),
            "sphere" => {
                let radius = props.float(src, "radius", 1.0)?;
                let center = props.vector(src, "center")?.unwrap_or(DVec3::ZERO);
                let _ = writeln!(out, "shape = \"sphere\"\nradius = {radius:?}");
                placement = DMat4::from_translation(center);
            }
            "disk" => out.push_str("shape = \"revolution\"\nprofile = [[1.0, 0.0], [0.0, 0.0]]\n"),
            "cylinder" => {
                let p0 = props.vector(src, "p0")?.unwrap_or(DVec3::ZERO);
                let p1 = props.vector(src, "p1")?.unwrap_or(DVec3::Z);
                let radius = props.float(src, "radius", 1.0)?;
                let axis = p1 - p0;
                let height = axis.length();
                if !(height > 0.0) {
                    return Err(src.err(node, "p0 and p1 coincide"));
                }
                let _ = write!(out, "shape = \"cylinder\"\nradius = {radius:?}\nheight = {height:?}\ncaps = false\n");
                let rotation = glam::DQuat::from_rotation_arc(DVec3::Z, axis / height);
                placement = DMat4::from_translation(p0) * DMat4::from_quat(rotation);
            }
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "unknown or unsupported shape \"{}\" (Lustre reads {SHAPES})",
                        echo(other)
                    ),
                ))
            }
        }
        if props.get("flip_normals").is_some() {
            self.warnings
                .push(format!("{}: flip_normals is not read", src.at(node)));
        }
        self.note_unread(src, node, &props, &kind);
        if let Some(m) = material {
            let _ = writeln!(out, "material = {}", text::quote(&m));
        }
        let world = to_world * placement;
        if world != DMat4::IDENTITY {
            let _ = writeln!(out, "transform = {}", text::matrix_step(&to_f32(world)));
        }
        if let Some(e) = emission {
            let _ = writeln!(out, "emission = [{:?}, {:?}, {:?}]", e[0], e[1], e[2]);
        }
        self.objects.push_str(&out);
        Ok(())
    }

    fn emitter(&mut self, src: Src, node: Node, base: &Path) -> Result<(), String> {
        let kind = self.kind(src, node)?;
        let props = Props::read(src, node, &self.defaults)?;
        let to_world = props.transform(src, "to_world")?;
        let m = to_world.unwrap_or(DMat4::IDENTITY);
        let name = self.names.take(
            &self
                .attr(src, node, "id")?
                .unwrap_or_else(|| format!("{kind} emitter")),
        );
        let mut out = format!("\n[[light]]\nname = {}\n", text::quote(&name));
        let power = |c: [f64; 3]| {
            let peak = c.iter().copied().fold(0.0f64, f64::max);
            let color = if peak > 0.0 {
                c.map(|x| x / peak)
            } else {
                [1.0; 3]
            };
            format!(
                "color = [{:?}, {:?}, {:?}]\nintensity = {peak:?}\n",
                color[0], color[1], color[2]
            )
        };
        match kind.as_str() {
            "point" => {
                let position = match props.vector(src, "position")? {
                    Some(p) => p,
                    None => m.transform_point3(DVec3::ZERO),
                };
                let i = props.color(src, "intensity", [1.0; 3], &mut self.warnings)?;
                let _ = write!(
                    out,
                    "type = \"point\"\nposition = {}\n{}",
                    v3(position),
                    power(i)
                );
            }
            "spot" => {
                let cutoff = props.float(src, "cutoff_angle", 20.0)?;
                let beam = props.float(src, "beam_width", cutoff * 0.75)?;
                let i = props.color(src, "intensity", [1.0; 3], &mut self.warnings)?;
                let position = m.transform_point3(DVec3::ZERO);
                let direction = m.transform_vector3(DVec3::Z).normalize_or_zero();
                let _ = write!(
                    out,
                    "type = \"spot\"\nposition = {}\ndirection = {}\ncutoff = {cutoff:?}\nprofile = \"linear_angle\"\ninner_angle = {beam:?}\n{}",
                    v3(position),
                    v3(direction),
                    power(i)
                );
            }
            "directional" => {
                let direction = match props.vector(src, "direction")? {
                    Some(d) => d,
                    None => m.transform_vector3(DVec3::Z),
                };
                let e = props.color(src, "irradiance", [1.0; 3], &mut self.warnings)?;
                let _ = write!(
                    out,
                    "type = \"directional\"\ndirection = {}\n{}",
                    v3(direction),
                    power(e)
                );
            }
            "constant" | "envmap" => {
                let mut env = String::from("\n[environment]\n");
                if kind == "constant" {
                    let r = props.color(src, "radiance", [1.0; 3], &mut self.warnings)?;
                    let _ = writeln!(env, "radiance = [{:?}, {:?}, {:?}]", r[0], r[1], r[2]);
                } else {
                    let file = props
                        .text(src, "filename")?
                        .ok_or_else(|| src.err(node, "needs a <string name=\"filename\">"))?;
                    let path = base.join(&file);
                    let path = src.readable(node, &path)?;
                    let _ = writeln!(
                        env,
                        "file = {}\nscale = {:?}",
                        text::quote(&path.display().to_string()),
                        props.float(src, "scale", 1.0)?
                    );
                    if to_world.is_some() {
                        self.warnings.push(format!(
                            "{}: envmap to_world is not applied (the map's up is +y, as Mitsuba's default)",
                            src.at(node)
                        ));
                    }
                }
                self.note_unread(src, node, &props, &kind);
                if self.environment.is_some() {
                    self.warnings.push(format!(
                        "{}: a second environment emitter is ignored",
                        src.at(node)
                    ));
                } else {
                    self.environment = Some(env);
                }
                return Ok(());
            }
            "area" => {
                return Err(src.err(
                    node,
                    "an area emitter belongs inside the <shape> that emits",
                ))
            }
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "unknown or unsupported emitter \"{}\" (Lustre reads {EMITTERS})",
                        echo(other)
                    ),
                ))
            }
        }
        self.note_unread(src, node, &props, &kind);
        self.lights.push_str(&out);
        Ok(())
    }

    fn sensor(&mut self, src: Src, node: Node) -> Result<(), String> {
        let kind = self.kind(src, node)?;
        if !matches!(kind.as_str(), "perspective" | "thinlens" | "orthographic") {
            return Err(src.err(
                node,
                format!(
                    "unsupported sensor \"{}\" (Lustre reads perspective, thinlens, orthographic)",
                    echo(&kind)
                ),
            ));
        }
        if kind == "thinlens" {
            self.warnings.push(format!(
                "{}: thinlens sensor read as a pinhole (perspective): no depth of field",
                src.at(node)
            ));
        }
        if self.camera.is_some() {
            self.warnings
                .push(format!("{}: a second sensor is ignored", src.at(node)));
            return Ok(());
        }
        let props = Props::read(src, node, &self.defaults)?;
        let (mut width, mut height) = (768i64, 576i64);
        for child in node.children().filter(Node::is_element) {
            let p = Props::read(src, child, &self.defaults)?;
            match child.tag_name().name() {
                "film" => {
                    width = p.integer(src, "width", 768)?;
                    height = p.integer(src, "height", 576)?;
                }
                "sampler" => {
                    let spp = p.integer(src, "sample_count", 4)?;
                    let _ = writeln!(self.render, "spp = {spp}");
                }
                _ => {}
            }
        }
        let aspect = width as f64 / height as f64;
        let near = props.float(src, "near_clip", 0.01)?;
        let far = props.float(src, "far_clip", 10000.0)?;
        let m = props.transform(src, "to_world")?.unwrap_or(DMat4::IDENTITY);
        let eye = m.transform_point3(DVec3::ZERO);
        let forward = m.transform_vector3(DVec3::Z);
        let up = m.transform_vector3(DVec3::Y);
        if kind == "orthographic" {
            // Mitsuba's orthographic film spans x in [-1, 1] and y in [-1/aspect, 1/aspect]
            // of camera space (src/sensors/orthographic.cpp), scaled by to_world.
            let view_height = 2.0 / aspect * up.length();
            self.note_unread(src, node, &props, &kind);
            self.camera = Some(format!(
                "[camera]\neye = {}\nlook_at = {}\nup = {}\nprojection = \"orthographic\"\nview_height = {view_height:?}\nwidth = {width}\nheight = {height}\nnear = {near:?}\nfar = {far:?}\n",
                v3(eye),
                v3(eye + forward),
                v3(up)
            ));
            return Ok(());
        }
        if props.get("focal_length").is_some() {
            return Err(src.err(
                node,
                "focal_length is not read; give the field of view as <float name=\"fov\">",
            ));
        }
        let fov = props.float(src, "fov", f64::NAN)?;
        if !(fov > 0.0 && fov < 180.0) {
            return Err(src.err(node, "needs <float name=\"fov\"> in (0, 180) degrees"));
        }
        let axis = props.text(src, "fov_axis")?.unwrap_or_else(|| "x".into());
        let half = (fov.to_radians() / 2.0).tan();
        let vertical = match axis.as_str() {
            "y" => None,
            "x" => Some(half / aspect),
            "diagonal" => Some(half / (1.0 + aspect * aspect).sqrt()),
            "smaller" if aspect >= 1.0 => None,
            "smaller" => Some(half / aspect),
            "larger" if aspect <= 1.0 => None,
            "larger" => Some(half / aspect),
            other => {
                return Err(src.err(
                    node,
                    format!(
                        "fov_axis \"{}\" (x, y, diagonal, smaller, larger)",
                        echo(other)
                    ),
                ))
            }
        };
        let fov_y = vertical.map_or(fov, |t| 2.0 * t.atan().to_degrees());
        self.note_unread(src, node, &props, &kind);
        self.camera = Some(format!(
            "[camera]\neye = {}\nlook_at = {}\nup = {}\nfov = {fov_y:?}\nwidth = {width}\nheight = {height}\nnear = {near:?}\nfar = {far:?}\n",
            v3(eye),
            v3(eye + forward),
            v3(up)
        ));
        Ok(())
    }

    fn integrator(&mut self, src: Src, node: Node) -> Result<(), String> {
        let kind = self.kind(src, node)?;
        let props = Props::read(src, node, &self.defaults)?;
        let renderer = match kind.as_str() {
            "path" => "path",
            "direct" => "direct",
            other => {
                self.warnings.push(format!(
                    "{}: integrator \"{}\" is rendered with Lustre's path tracer",
                    src.at(node),
                    echo(other)
                ));
                "path"
            }
        };
        let _ = writeln!(self.render, "renderer = \"{renderer}\"");
        if renderer == "path" {
            // Mitsuba counts the camera segment (max_depth 1 = emitters seen directly);
            // Lustre counts bounces. -1 is unbounded in Mitsuba.
            let depth = props.integer(src, "max_depth", -1)?;
            let bounces = if depth < 0 { 64 } else { (depth - 1).max(0) };
            let _ = writeln!(
                self.render,
                "max_depth = {}",
                bounces.min(crate::limits::MAX_DEPTH)
            );
        }
        self.note_unread(src, node, &props, &kind);
        Ok(())
    }

    fn finish(self, path: &Path) -> Result<Imported, String> {
        let camera = self
            .camera
            .ok_or_else(|| format!("{}: the scene has no <sensor>", path.display()))?;
        if self.objects.is_empty() {
            return Err(format!("{}: the scene has no <shape>", path.display()));
        }
        let mut render = self.render;
        if !render.contains("renderer =") {
            // Mitsuba's default integrator is the path tracer.
            render.push_str("renderer = \"path\"\n");
        }
        let mut toml = format!(
            "# Imported from {} by Lustre: see docs/formats.md for what maps to what.\n\n{camera}\n\
             [render]\nshading = \"phong\"\nconvention = \"radiometric\"\n{render}",
            path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned())
        );
        if let Some(env) = &self.environment {
            toml.push_str(env);
        }
        toml.push_str(&self.materials);
        toml.push_str(&self.lights);
        toml.push_str(&self.objects);
        Ok(Imported {
            toml,
            meshes: self.meshes,
            images: Vec::new(),
            warnings: self.warnings,
        })
    }
}

fn v3(v: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

fn to_f32(m: DMat4) -> Mat4 {
    m.as_mat4()
}

/// An OBJ's groups as one mesh (Mitsuba reads an OBJ file as one shape).
fn merge_parts(obj: crate::obj::ObjFile) -> (TriangleMesh, bool) {
    let mut parts = obj.parts;
    if parts.len() == 1 {
        let p = parts.pop().expect("one part");
        return (p.mesh, p.has_normals);
    }
    let has_normals = parts.iter().all(|p| p.has_normals);
    let with_uvs = parts.iter().all(|p| p.mesh.uvs.is_some());
    let mut out = TriangleMesh::default();
    let mut uvs = Vec::new();
    for p in parts {
        let offset = out.positions.len() as u32;
        out.positions.extend(&p.mesh.positions);
        out.normals.extend(&p.mesh.normals);
        if let Some(u) = &p.mesh.uvs {
            uvs.extend(u);
        }
        out.indices
            .extend(p.mesh.indices.iter().map(|t| t.map(|i| i + offset)));
    }
    out.uvs = with_uvs.then_some(uvs);
    if !has_normals {
        out.normals = vec![Vec3::ZERO; out.positions.len()];
    }
    (out, has_normals)
}
