//! The scenes the editor knows, and their meshes as sample shapes.
//!
//! Two kinds of scene: the built-in examples (`lustre scenes`), and at most one scene file
//! named on the command line (`lustre editor --scene FILE`), read and checked once at start
//! so that a bad file is refused there with its line and field, not at the first click.
//! "Apply to scene" renders any of them with the edited material on one object; and any
//! object of any of them can stand in a sample slot instead of the sphere.
//!
//! A scene mesh as a sample shape: the object is taken in world space (its own transform
//! applied), turned so that the scene camera's up is the preview's up (z) and the scene
//! camera looks at it from the side the preview camera looks from, then centred on its
//! bounding box and scaled so that its farthest vertex lies at radius 1.05, the radius the
//! built-in cube and cylinder are fitted to. A scene is loaded the first time one of its
//! meshes is asked for, and its meshes are kept (the triangles are shared, not copied).

use crate::params::BadRequest;
use glam::Quat;
use lustre_core::math::{Mat4, Vec3};
use lustre_core::mesh::TriangleMesh;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Largest mesh accepted as a sample shape, triangles (a preview must stay interactive; the
/// benchmark scene's spheres have 19,600 each, the teapot about 6,000).
pub const MAX_SAMPLE_TRIANGLES: usize = 1_000_000;

/// A sample object: a mesh and the transform that fits it to the preview's framing.
pub struct SampleMesh {
    pub mesh: Arc<TriangleMesh>,
    pub transform: Mat4,
}

impl SampleMesh {
    /// Fit `mesh`, first placed by `placement`, into the sphere of `radius` about the
    /// origin: centre of the bounding box to the origin, farthest vertex at `radius`.
    /// Non-finite vertices (which the rasterizer skips) are ignored.
    pub fn fit(mesh: Arc<TriangleMesh>, placement: Mat4, radius: f32) -> SampleMesh {
        let placed = || {
            mesh.positions
                .iter()
                .map(move |p| placement.transform_point3(*p))
                .filter(|p| p.is_finite())
        };
        let (lo, hi) = placed().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p), hi.max(p)),
        );
        let centre = if lo.x <= hi.x {
            (lo + hi) * 0.5
        } else {
            Vec3::ZERO
        };
        let reach = placed()
            .map(|p| (p - centre).length())
            .fold(0.0f32, f32::max)
            .max(1e-6);
        let transform = Mat4::from_scale(Vec3::splat(radius / reach))
            * Mat4::from_translation(-centre)
            * placement;
        SampleMesh { mesh, transform }
    }
}

/// One scene the editor can render and take meshes from.
pub struct SceneSource {
    /// The name the page and the API use: the example's name, or the file path as given.
    pub name: String,
    pub description: String,
    /// The scene file's text (the example's, or the file's as read at start).
    pub text: String,
    /// Where relative paths in the scene (OBJ files) are looked up.
    pub base_dir: PathBuf,
    /// The name errors quote: `example:NAME` or the file path.
    pub source_name: String,
}

/// A loaded scene's objects, fitted as sample shapes, in the scene's order.
pub type SceneMeshes = Vec<(String, Arc<SampleMesh>)>;

/// The built-in examples and the scene file given at start.
pub struct Scenes {
    sources: Vec<SceneSource>,
    meshes: Mutex<HashMap<String, Arc<SceneMeshes>>>,
}

impl Scenes {
    /// The built-in examples, then `file` if given (read and loaded once here: an error
    /// names the file, line and field).
    pub fn new(file: Option<&Path>) -> anyhow::Result<Scenes> {
        let mut sources: Vec<SceneSource> = lustre_scene::examples()
            .iter()
            .map(|e| SceneSource {
                name: e.name.to_string(),
                description: e.description.to_string(),
                text: e.toml.to_string(),
                base_dir: lustre_scene::Example::base_dir().to_path_buf(),
                source_name: format!("example:{}", e.name),
            })
            .collect();
        if let Some(path) = file {
            let text =
                lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_SCENE_FILE_BYTES)
                    .map_err(|e| anyhow::anyhow!("cannot read scene {e}"))?;
            let base_dir = path
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."))
                .to_path_buf();
            let mut name = path.display().to_string();
            while sources.iter().any(|s| s.name == name) {
                name = format!("file:{name}");
            }
            let source = SceneSource {
                description: format!("the scene file {}", path.display()),
                source_name: path.display().to_string(),
                name,
                text,
                base_dir,
            };
            // Refuse a broken file now rather than at the first click.
            source
                .load()
                .map_err(|e| anyhow::anyhow!("{}", e.message))?;
            sources.push(source);
        }
        Ok(Scenes {
            sources,
            meshes: Mutex::new(HashMap::new()),
        })
    }

    pub fn sources(&self) -> &[SceneSource] {
        &self.sources
    }

    /// The scene of this name, or a 400 listing the names.
    pub fn get(&self, name: &str) -> Result<&SceneSource, BadRequest> {
        self.sources.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.sources.iter().map(|s| s.name.as_str()).collect();
            BadRequest::new(format!(
                "unknown scene '{name}' (known: {})",
                names.join(", ")
            ))
        })
    }

    /// The meshes of a scene, loading it the first time.
    pub fn meshes(&self, scene: &str) -> Result<Arc<SceneMeshes>, BadRequest> {
        let source = self.get(scene)?;
        if let Some(m) = self.lock().get(scene) {
            return Ok(m.clone());
        }
        // Loaded outside the lock: another scene's meshes stay available meanwhile (two
        // first requests for one scene may both load it; the results are equal).
        let loaded = Arc::new(source.meshes()?);
        self.lock().insert(scene.to_string(), loaded.clone());
        Ok(loaded)
    }

    /// One object of a scene as a sample shape.
    pub fn mesh(&self, scene: &str, object: &str) -> Result<Arc<SampleMesh>, BadRequest> {
        let meshes = self.meshes(scene)?;
        let (_, m) = meshes
            .iter()
            .find(|(name, _)| name == object)
            .ok_or_else(|| {
                let names: Vec<&str> = meshes.iter().map(|(n, _)| n.as_str()).collect();
                BadRequest::new(format!(
                    "shape: scene '{scene}' has no object '{object}' (its objects: {})",
                    names.join(", ")
                ))
            })?;
        let triangles = m.mesh.triangle_count();
        if triangles == 0 {
            return Err(BadRequest::new(format!(
                "shape: object '{object}' of scene '{scene}' has no triangles"
            )));
        }
        if triangles > MAX_SAMPLE_TRIANGLES {
            return Err(BadRequest::new(format!(
                "shape: object '{object}' of scene '{scene}' has {triangles} triangles; a sample shape has at most {MAX_SAMPLE_TRIANGLES}"
            )));
        }
        Ok(m.clone())
    }

    /// `GET /api/scenes`: every scene with the objects a material can be applied to.
    pub fn json(&self) -> Value {
        let list: Vec<Value> = self
            .sources
            .iter()
            .map(|s| {
                let objects = s
                    .text
                    .parse::<toml::Table>()
                    .map(|t| crate::apply::objects_of(&t))
                    .unwrap_or_default();
                json!({ "name": s.name, "description": s.description, "objects": objects })
            })
            .collect();
        json!({ "scenes": list })
    }

    /// `POST /api/meshes {scene}`: the scene's objects that can be sample shapes.
    pub fn meshes_json(&self, scene: &str) -> Result<Value, BadRequest> {
        let meshes = self.meshes(scene)?;
        let list: Vec<Value> = meshes
            .iter()
            .map(|(name, m)| {
                let triangles = m.mesh.triangle_count();
                json!({ "name": name, "triangles": triangles,
                        "usable": triangles > 0 && triangles <= MAX_SAMPLE_TRIANGLES })
            })
            .collect();
        Ok(json!({ "scene": scene, "meshes": list }))
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<SceneMeshes>>> {
        self.meshes.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl SceneSource {
    /// Load the scene text as a scene file.
    pub fn load_text(&self, text: &str) -> Result<lustre_scene::LoadedScene, BadRequest> {
        lustre_scene::load_str(text, &self.source_name, &self.base_dir)
            .map_err(|e| BadRequest::new(e.to_string()))
    }

    fn load(&self) -> Result<lustre_scene::LoadedScene, BadRequest> {
        self.load_text(&self.text)
    }

    /// Every object of the scene, fitted to the preview's framing (see the module page).
    fn meshes(&self) -> Result<SceneMeshes, BadRequest> {
        let scene = self.load()?.scene;
        let orient = orientation(&scene.camera);
        Ok(scene
            .objects
            .iter()
            .map(|o| {
                let fitted = SampleMesh::fit(o.mesh.clone(), orient * o.transform, 1.05);
                (o.name.clone(), Arc::new(fitted))
            })
            .collect())
    }
}

/// The rotation that turns the scene camera's up into +z and its horizontal view direction
/// into +y, the preview camera's (which looks from -y toward the origin, z up).
fn orientation(cam: &lustre_core::camera::Camera) -> Mat4 {
    let up = cam.up.normalize_or_zero();
    if up == Vec3::ZERO {
        return Mat4::IDENTITY;
    }
    let to_z = Quat::from_rotation_arc(up, Vec3::Z);
    let forward = to_z * (cam.look_at - cam.eye);
    let level = Vec3::new(forward.x, forward.y, 0.0);
    let turn = if level.length() > 1e-6 * forward.length().max(1e-30) {
        Quat::from_rotation_arc(level.normalize(), Vec3::Y)
    } else {
        // Looking straight down or up: keep the rotation about z as it is.
        Quat::IDENTITY
    };
    Mat4::from_quat(turn * to_z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fitted_mesh_fills_the_unit_framing() {
        let mesh = Arc::new(lustre_scene::shapes::cuboid(Vec3::new(4.0, 2.0, 2.0)));
        let placement = Mat4::from_translation(Vec3::new(10.0, -3.0, 7.0));
        let s = SampleMesh::fit(mesh.clone(), placement, 1.05);
        let placed: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|p| s.transform.transform_point3(*p))
            .collect();
        let reach = placed.iter().map(|p| p.length()).fold(0.0f32, f32::max);
        assert!((reach - 1.05).abs() < 1e-4, "{reach}");
        let centre = placed.iter().copied().sum::<Vec3>() / placed.len() as f32;
        assert!(centre.length() < 1e-4, "{centre}");
    }

    #[test]
    fn a_y_up_scene_is_turned_z_up_and_seen_from_its_camera_side() {
        // The Cornell box camera: up +y, looking along +z.
        let cam = lustre_core::camera::Camera {
            eye: Vec3::new(278.0, 273.0, -800.0),
            look_at: Vec3::new(278.0, 273.0, 0.0),
            up: Vec3::Y,
            ..crate::render::camera(8, 8)
        };
        let r = orientation(&cam);
        assert!(r.transform_vector3(Vec3::Y).abs_diff_eq(Vec3::Z, 1e-5));
        assert!(r.transform_vector3(Vec3::Z).abs_diff_eq(Vec3::Y, 1e-5));
    }
}
