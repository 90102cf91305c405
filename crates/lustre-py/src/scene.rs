//! `lustre.Scene` and `lustre.render`: scenes from files, TOML text or Python dicts, rendered
//! through [`lustre_render::render`], the path the CLI takes, so the floats that come back are
//! the floats the CLI writes to an EXR file and [`encode_png`] gives its PNG bytes.

use crate::value_error;
use lustre_core::film::Film;
use lustre_core::scene::{
    Interpolation, PixelFilter, Renderer, SamplerKind, ShadingMode, ToneMap, TraceSchedule,
};
use lustre_core::shading::Convention;
use lustre_core::spectrum::ColorMode;
use lustre_render::overrides::Overrides;
use lustre_scene::LoadedScene;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3, PyReadonlyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How often a waiting render looks at Python's signals and calls the progress callback.
const POLL: Duration = Duration::from_millis(50);

#[pyclass(module = "lustre._lustre", frozen)]
#[derive(Clone)]
pub struct Scene {
    pub(crate) loaded: LoadedScene,
}

fn scene_error(e: impl std::fmt::Display) -> PyErr {
    value_error(e.to_string())
}

/// A Python value as TOML: dicts are tables, lists and tuples arrays; `path` names the
/// field in errors (`objects[2].material`).
fn to_toml(path: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        let i: i64 = v
            .extract()
            .map_err(|_| value_error(format!("{path}: the integer does not fit 64 bits")))?;
        return Ok(toml::Value::Integer(i));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.downcast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, item) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| value_error(format!("{path}: table keys must be strings")))?;
            let sub = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            t.insert(key, to_toml(&sub, &item)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            a.push(to_toml(&format!("{path}[{i}]"), &item?)?);
        }
        return Ok(toml::Value::Array(a));
    }
    // NumPy scalars and arrays: their Python values.
    if v.hasattr("tolist")? {
        return to_toml(path, &v.call_method0("tolist")?);
    }
    Err(value_error(format!(
        "{path}: {} has no TOML form (use numbers, strings, bools, lists and dicts)",
        v.get_type().name()?
    )))
}

#[pymethods]
impl Scene {
    /// Load a scene file (relative paths inside it are relative to its folder).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Scene> {
        let loaded = lustre_scene::load_file(&path).map_err(scene_error)?;
        Ok(Scene { loaded })
    }

    /// A scene from TOML text; `base_dir` anchors the relative paths it names.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None, name="<string>"))]
    fn from_toml(text: &str, base_dir: Option<PathBuf>, name: &str) -> PyResult<Scene> {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        let loaded = lustre_scene::load_str(text, name, &base).map_err(scene_error)?;
        Ok(Scene { loaded })
    }

    /// A scene from a dict with the scene file's layout (`{"camera": {...}, "objects":
    /// [...]}`). Errors name the field as the scene file would.
    #[staticmethod]
    #[pyo3(signature = (scene, base_dir=None))]
    fn from_dict(scene: &Bound<'_, PyDict>, base_dir: Option<PathBuf>) -> PyResult<Scene> {
        let value = to_toml("", scene.as_any())?;
        let text = toml::to_string(&value)
            .map_err(|e| value_error(format!("the dict has no TOML form: {e}")))?;
        Scene::from_toml(&text, base_dir, "<dict>")
    }

    /// A built-in example scene (see `lustre.examples()`).
    #[staticmethod]
    fn example(name: &str) -> PyResult<Scene> {
        let Some(ex) = lustre_scene::example(name) else {
            let names: Vec<&str> = lustre_scene::examples().iter().map(|e| e.name).collect();
            return Err(value_error(format!(
                "no built-in scene '{name}'{} (available: {})",
                lustre_scene::hint::did_you_mean(name, &names),
                names.join(", ")
            )));
        };
        let loaded = lustre_scene::load_str(
            ex.toml,
            &format!("example:{}", ex.name),
            lustre_scene::Example::base_dir(),
        )
        .map_err(scene_error)?;
        Ok(Scene { loaded })
    }

    /// The scene `lustre render` draws without arguments.
    #[staticmethod]
    fn default() -> Scene {
        Scene {
            loaded: lustre_scene::default_scene(),
        }
    }

    /// The loader's warnings.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warnings.clone()
    }

    /// Where the scene came from: a path, `example:NAME`, `<string>` or `<dict>`.
    #[getter]
    fn source(&self) -> String {
        self.loaded.source.clone()
    }

    /// (width, height) in pixels.
    #[getter]
    fn size(&self) -> (u32, u32) {
        let c = &self.loaded.scene.camera;
        (c.width, c.height)
    }

    /// The renderer the scene's settings name: raster, direct or path.
    #[getter]
    fn renderer(&self) -> &'static str {
        self.loaded.scene.settings.renderer.name()
    }

    fn __repr__(&self) -> String {
        let (w, h) = self.size();
        format!(
            "Scene({}, {w}x{h}, {} triangles, renderer={})",
            self.loaded.source,
            self.loaded.scene.triangle_count(),
            self.renderer()
        )
    }
}

fn choice<T: Copy>(field: &str, value: Option<&str>, options: &[(&str, T)]) -> PyResult<Option<T>> {
    let Some(v) = value else { return Ok(None) };
    options
        .iter()
        .find(|(n, _)| *n == v)
        .map(|(_, t)| Some(*t))
        .ok_or_else(|| {
            let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
            value_error(format!(
                "{field}: '{v}' is not one of: {}",
                names.join(", ")
            ))
        })
}

/// A render setting by the name its enum spells (the scene file's and the CLI's names).
fn named<T>(
    field: &str,
    value: Option<&str>,
    names: &[&str],
    parse: fn(&str) -> Option<T>,
) -> PyResult<Option<T>> {
    let Some(v) = value else { return Ok(None) };
    parse(v).map(Some).ok_or_else(|| {
        value_error(format!(
            "{field}: '{v}' is not one of: {}",
            names.join(", ")
        ))
    })
}

/// The image, its window, and the exposure and tone map its PNG uses.
type Rendered<'py> = (Bound<'py, PyArray3<f32>>, [u32; 4], f32, &'static str);

/// Render `scene` with its own settings, each keyword replacing one. Returns (image,
/// window, exposure, tonemap): the (H, W, 3) float32 linear image of the window
/// `[x0, y0, x1, y1]` (the whole frame without a crop) and the display settings its PNG uses.
#[pyfunction]
#[pyo3(signature = (scene, *, renderer=None, spp=None, seed=None, crop=None, width=None,
    height=None, max_depth=None, shading=None, interpolation=None, convention=None,
    color=None, exposure=None, tonemap=None, msaa=None, cull=false, shadows=false,
    sample_shading=false, sampler=None, pixel_filter=None, trace_schedule=None,
    sample_clamp=None, threads=None, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn render<'py>(
    py: Python<'py>,
    scene: &Scene,
    renderer: Option<&str>,
    spp: Option<u32>,
    seed: Option<u64>,
    crop: Option<[u32; 4]>,
    width: Option<u32>,
    height: Option<u32>,
    max_depth: Option<u32>,
    shading: Option<&str>,
    interpolation: Option<&str>,
    convention: Option<&str>,
    color: Option<&str>,
    exposure: Option<f32>,
    tonemap: Option<&str>,
    msaa: Option<u32>,
    cull: bool,
    shadows: bool,
    sample_shading: bool,
    sampler: Option<&str>,
    pixel_filter: Option<&str>,
    trace_schedule: Option<&str>,
    sample_clamp: Option<f32>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Rendered<'py>> {
    use Renderer as R;
    let overrides = Overrides {
        renderer: choice(
            "renderer",
            renderer,
            &[
                ("raster", R::Raster),
                ("direct", R::Direct),
                ("path", R::Path),
            ],
        )?,
        shading: choice(
            "shading",
            shading,
            &[
                ("flat", ShadingMode::Flat),
                ("gouraud", ShadingMode::Gouraud),
                ("phong", ShadingMode::Phong),
                ("fast-phong", ShadingMode::FastPhong),
            ],
        )?,
        interpolation: choice(
            "interpolation",
            interpolation,
            &[
                ("perspective", Interpolation::Perspective),
                ("screen", Interpolation::Screen),
            ],
        )?,
        convention: choice(
            "convention",
            convention,
            &[
                ("classic", Convention::Classic),
                ("radiometric", Convention::Radiometric),
            ],
        )?,
        color_mode: choice(
            "color",
            color,
            &[("rgb", ColorMode::Rgb), ("spectral", ColorMode::Spectral)],
        )?,
        width,
        height,
        spp,
        seed,
        max_depth,
        exposure,
        tonemap: choice(
            "tonemap",
            tonemap,
            &[("clamp", ToneMap::Clamp), ("reinhard", ToneMap::Reinhard)],
        )?,
        msaa,
        cull_backfaces: cull,
        raster_shadows: shadows,
        sample_shading,
        sampler: named("sampler", sampler, SamplerKind::NAMES, SamplerKind::parse)?,
        pixel_filter: named(
            "pixel_filter",
            pixel_filter,
            PixelFilter::NAMES,
            PixelFilter::parse,
        )?,
        trace_schedule: named(
            "trace_schedule",
            trace_schedule,
            TraceSchedule::NAMES,
            TraceSchedule::parse,
        )?,
        sample_clamp,
    };
    let mut scene = scene.loaded.scene.clone();
    overrides.apply(&mut scene).map_err(|e| {
        value_error(format!(
            "{}: {}",
            e.field.replace("/--", "/").replace('-', "_"),
            e.message
        ))
    })?;
    lustre_render::check_crop(&scene, crop).map_err(scene_error)?;
    let pool = match threads {
        Some(n) => {
            let n = lustre_scene::limits::threads(i64::try_from(n).unwrap_or(i64::MAX))
                .map_err(|m| value_error(format!("threads: {m}")))?;
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| value_error(format!("cannot start the worker threads: {e}")))?,
            )
        }
        None => None,
    };

    let cancel = AtomicBool::new(false);
    let done = AtomicU32::new(0);
    let report = |f: f32| done.store(f.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
    let job = lustre_render::Job {
        crop,
        progress: Some(&report),
        cancel: Some(&cancel),
    };
    let mut python_error = None;
    let result = std::thread::scope(|s| {
        let (tx, mut rx) = mpsc::channel();
        let (scene, job, pool) = (&scene, &job, &pool);
        s.spawn(move || {
            let r = match pool {
                Some(p) => p.install(|| lustre_render::render(scene, job)),
                None => lustre_render::render(scene, job),
            };
            let _ = tx.send(r);
        });
        let mut shown = u32::MAX;
        loop {
            // The receiver travels into the GIL-free closure and back (it is Send, not Sync).
            let (back, waited) = py.allow_threads(move || {
                let w = rx.recv_timeout(POLL);
                (rx, w)
            });
            rx = back;
            // Ctrl-C and a failing callback stop the render; the first error is raised
            // once the render threads have let go of the scene.
            if python_error.is_none() {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    python_error = Some(e);
                }
            }
            if let (Some(cb), None) = (&progress, &python_error) {
                let now = done.load(Ordering::Relaxed);
                let finished = waited.is_ok();
                let value = if finished { 1.0f32.to_bits() } else { now };
                if value != shown {
                    shown = value;
                    if let Err(e) = cb.call1((f32::from_bits(value),)) {
                        cancel.store(true, Ordering::Relaxed);
                        python_error = Some(e);
                    }
                }
            }
            match waited {
                Ok(r) => return r,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(lustre_render::RenderError::Invalid(
                        "the render thread stopped without a result".into(),
                    ))
                }
            }
        }
    });
    if let Some(e) = python_error {
        return Err(e);
    }
    let rendered = result.map_err(scene_error)?;
    let settings = &scene.settings;
    let tonemap = match settings.tonemap {
        ToneMap::Clamp => "clamp",
        ToneMap::Reinhard => "reinhard",
    };
    Ok((
        film_to_array(py, rendered.film),
        rendered.window,
        settings.exposure,
        tonemap,
    ))
}

fn film_to_array(py: Python<'_>, film: Film) -> Bound<'_, PyArray3<f32>> {
    let (w, h) = (film.width as usize, film.height as usize);
    let flat: Vec<f32> = film.pixels.into_iter().flatten().collect();
    Array3::from_shape_vec((h, w, 3), flat)
        .expect("a film has width x height pixels")
        .into_pyarray(py)
}

/// The PNG file bytes `lustre render -o x.png` writes for this linear image.
#[pyfunction]
#[pyo3(signature = (image, exposure=0.0, tonemap="clamp"))]
pub fn encode_png<'py>(
    py: Python<'py>,
    image: PyReadonlyArray3<'py, f32>,
    exposure: f32,
    tonemap: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let tonemap = choice(
        "tonemap",
        Some(tonemap),
        &[("clamp", ToneMap::Clamp), ("reinhard", ToneMap::Reinhard)],
    )?
    .expect("a value was given");
    let exposure = lustre_scene::limits::exposure(exposure as f64)
        .map_err(|m| value_error(format!("exposure: {m}")))?;
    let film = film_from_array(&image)?;
    let bytes = py
        .allow_threads(|| film.encode_png(exposure, tonemap))
        .map_err(|e| value_error(format!("cannot encode the PNG: {e}")))?;
    Ok(PyBytes::new(py, &bytes))
}

fn film_from_array(image: &PyReadonlyArray3<'_, f32>) -> PyResult<Film> {
    let v = image.as_array();
    let [h, w, c] = v.shape() else {
        unreachable!("a 3-dimensional array")
    };
    if *c != 3 {
        return Err(value_error(format!(
            "image: expected an (H, W, 3) array, got shape {:?}",
            v.shape()
        )));
    }
    let (width, height) = lustre_scene::limits::image_size(*w as i64, *h as i64)
        .map_err(|m| value_error(format!("image: {m}")))?;
    let pixels = v
        .to_shape((h * w, 3))
        .map_err(|e| value_error(format!("image: {e}")))?
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    Ok(Film {
        width,
        height,
        pixels,
    })
}

/// Write a linear image as the EXR file `lustre render -o x.exr` writes.
#[pyfunction]
pub fn write_exr(py: Python<'_>, path: PathBuf, image: PyReadonlyArray3<'_, f32>) -> PyResult<()> {
    let film = film_from_array(&image)?;
    py.allow_threads(|| film.write_exr(&path))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(e.to_string()))
}
