//! # lustre — the command-line tool
//!
//! Every subcommand is a thin shell over a library call: the CLI parses flags, applies them
//! on top of the scene's own settings, and reports errors; it owns no rendering logic.

mod convert;
mod lab;
mod merge;
mod movie;
mod sequence;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use lustre_core::scene::{
    Interpolation, PixelFilter, Renderer, SamplerKind, ShadingMode, ToneMap, TraceSchedule,
};
use lustre_core::shading::Convention;
use lustre_core::spectrum::ColorMode;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(
    name = "lustre",
    version,
    about = "A renderer and light-reflection-model laboratory",
    long_about = "Lustre renders scenes with the classic raster pipeline (flat, Gouraud and Phong \
                  shading) and with a ray tracer, using classic and physically based reflection \
                  models.\n\nStart with `lustre render -o out.png` (the built-in default scene)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file, a built-in example, or the default scene.
    Render(RenderArgs),
    /// List the built-in example scenes.
    Scenes,
    /// Write a glTF, Mitsuba 3 or PLY/OBJ file as a Lustre scene (meshes as PLY beside it).
    Convert(convert::ConvertArgs),
    /// List the reflection models and their parameters.
    Models {
        /// Show only this model.
        key: Option<String>,
    },
    /// Join crops rendered with --crop (EXR files) into one image.
    Merge(merge::MergeArgs),
    /// Start the material editor: a local web page with sample spheres, sliders and a
    /// live preview. Prints its address; opens nothing by itself.
    Editor(EditorArgs),
    /// Plots of reflection models: polar lobes, 3D lobes, albedo, image slices, lit spheres.
    #[command(subcommand)]
    Plot(lab::PlotCommand),
    /// The virtual gonioreflectometer: measure a model on a grid of directions (CSV).
    Gonio(lab::GonioArgs),
    /// Fit a model's parameters to measured data.
    Fit {
        /// The model to fit (a registry key, see `lustre models`).
        #[arg(long)]
        model: String,
        #[command(flatten)]
        args: lab::FitArgs,
    },
    /// Fit several models to the same data and rank them, best first.
    Compare {
        /// The models to fit: registry keys or specs whose values are held, comma-separated
        /// (`cook_torrance:distribution=beckmann,shadowing=smith,ward`).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "cook_torrance,ward,oren_nayar,blinn_phong"
        )]
        models: Vec<String>,
        #[command(flatten)]
        args: lab::FitArgs,
    },
    /// Skin colour from melanin and hemoglobin (Tsumura et al. 2003).
    #[command(subcommand)]
    Skin(SkinCommand),
}

#[derive(Subcommand)]
enum SkinCommand {
    /// Split a skin photograph into melanin, hemoglobin and shading maps. The image must be
    /// linear (an EXR, or a PNG whose sRGB encoding is undone), white-balanced, free of
    /// specular highlights and mostly skin; other images are refused with the reason.
    Decompose {
        /// Input image: .exr (linear) or .png (sRGB-encoded unless --linear).
        image: PathBuf,
        /// Folder for the maps (melanin/hemoglobin/shading .exr, previews, vectors.txt).
        #[arg(short, long)]
        out: PathBuf,
        /// The PNG holds linear values (no sRGB decoding).
        #[arg(long)]
        linear: bool,
        /// Use the reference pigment vectors from the absorption spectra instead of ICA.
        #[arg(long)]
        reference_vectors: bool,
    },
    /// Rebuild the image from a decomposition with the pigment densities scaled.
    Synthesize {
        /// A folder written by `lustre skin decompose`.
        decomposition: PathBuf,
        /// Output image (.png or .exr).
        #[arg(short, long)]
        output: PathBuf,
        /// Melanin density scale (above 1: tanning).
        #[arg(long, default_value_t = 1.0)]
        melanin: f64,
        /// Hemoglobin density scale (above 1: flushing).
        #[arg(long, default_value_t = 1.0)]
        hemoglobin: f64,
        /// Shading density scale (1 keeps the lighting).
        #[arg(long, default_value_t = 1.0)]
        shading: f64,
    },
}

#[derive(Args)]
struct EditorArgs {
    /// The material library (TOML `[[material]]` tables, the scene files' syntax) to load
    /// and save. Without it the editor works but cannot save.
    library: Option<PathBuf>,
    /// TCP port (0 picks a free one).
    #[arg(long, default_value_t = 7878)]
    port: u16,
    /// Address to bind. Loopback by default: the editor is a local tool.
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// A scene file whose objects can be sample shapes and take the edited material
    /// ("apply to scene"), besides the built-in examples.
    #[arg(long)]
    scene: Option<PathBuf>,
}

/// A clap value parser for a render setting, from the setting's one list of names
/// (`lustre_core::setting`): the same flags, help and errors as a mirror enum would give.
fn setting<T: Clone + Send + Sync + 'static>(
    names: &'static [&'static str],
    parse: fn(&str) -> Option<T>,
) -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names)
        .try_map(move |s| parse(&s).ok_or_else(|| format!("unknown value '{s}'")))
}

#[derive(Args)]
struct RenderArgs {
    /// Scene file (TOML). Without it (and without --example) the default scene is rendered.
    scene: Option<PathBuf>,
    /// Render a built-in example scene (see `lustre scenes`).
    #[arg(long, conflicts_with = "scene")]
    example: Option<String>,
    /// Output image: .png (8-bit sRGB) or .exr (linear float).
    #[arg(short, long, default_value = "out.png")]
    output: PathBuf,
    /// Renderer: the raster pipeline, or ray-traced direct light, or the path tracer.
    #[arg(long, value_parser = setting(Renderer::NAMES, Renderer::parse))]
    renderer: Option<Renderer>,
    /// Where lighting is evaluated: per polygon, per vertex, or per pixel.
    #[arg(long, value_parser = setting(ShadingMode::NAMES, ShadingMode::parse))]
    shading: Option<ShadingMode>,
    /// Attribute interpolation across triangles.
    #[arg(long, value_parser = setting(Interpolation::NAMES, Interpolation::parse))]
    interpolation: Option<Interpolation>,
    /// Lighting convention (classic intensities or radiometric radiance).
    #[arg(long, value_parser = setting(Convention::NAMES, Convention::parse))]
    convention: Option<Convention>,
    /// Colour mode.
    #[arg(long, value_parser = setting(ColorMode::NAMES, ColorMode::parse))]
    color: Option<ColorMode>,
    /// Image width in pixels (the height follows the scene's aspect unless given).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    height: Option<u32>,
    /// Worker threads (default: all cores). The image is identical for any count.
    #[arg(long)]
    threads: Option<usize>,
    /// Samples per pixel (ray tracer).
    #[arg(long)]
    spp: Option<u32>,
    /// Random seed (ray tracer).
    #[arg(long)]
    seed: Option<u64>,
    /// Longest path for the path tracer.
    #[arg(long)]
    max_depth: Option<u32>,
    /// Sample generator (ray tracer).
    #[arg(long, value_parser = setting(SamplerKind::NAMES, SamplerKind::parse))]
    sampler: Option<SamplerKind>,
    /// Pixel filter handling (ray tracer): importance-sampled or splatted tent.
    #[arg(long, value_parser = setting(PixelFilter::NAMES, PixelFilter::parse))]
    pixel_filter: Option<PixelFilter>,
    /// Path schedule (ray tracer): small batches or wavefront; the same image either way.
    #[arg(long, value_parser = setting(TraceSchedule::NAMES, TraceSchedule::parse))]
    trace_schedule: Option<TraceSchedule>,
    /// Largest RGB component of one sample (ray tracer): brighter samples are scaled down to
    /// it, which removes fireflies and darkens caustics (off by default).
    #[arg(long)]
    sample_clamp: Option<f32>,
    /// Render only the pixel window x0,y0,x1,y1 (half-open); write EXR and join with `lustre merge`.
    #[arg(long, value_parser = parse_crop)]
    crop: Option<[u32; 4]>,
    /// Cull back faces (raster).
    #[arg(long)]
    cull: bool,
    /// Shadows in the raster renderer (traced shadow rays from each lit point).
    #[arg(long)]
    shadows: bool,
    /// Multisample antialiasing in the raster renderer: 1 (off), 4 or 8 samples per pixel.
    #[arg(long, value_parser = ["1", "4", "8"])]
    msaa: Option<String>,
    /// With --msaa: light every sample instead of once per pixel and triangle.
    #[arg(long)]
    sample_shading: bool,
    /// Exposure in stops applied before tone mapping (PNG only).
    #[arg(long)]
    exposure: Option<f32>,
    /// Tone map for PNG output.
    #[arg(long, value_parser = setting(ToneMap::NAMES, ToneMap::parse))]
    tonemap: Option<ToneMap>,
    /// No progress bar or summary.
    #[arg(short, long)]
    quiet: bool,
    #[command(flatten)]
    sequence: sequence::SequenceArgs,
}

fn parse_crop(s: &str) -> Result<[u32; 4], String> {
    let v: Vec<&str> = s.split(',').collect();
    if v.len() != 4 {
        return Err("expected x0,y0,x1,y1".into());
    }
    let mut out = [0u32; 4];
    for (o, t) in out.iter_mut().zip(v) {
        *o = t
            .trim()
            .parse()
            .map_err(|_| format!("'{t}' is not a non-negative integer"))?;
    }
    if out[2] <= out[0] || out[3] <= out[1] {
        return Err("the window must have x1 > x0 and y1 > y0".into());
    }
    Ok(out)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Convert(args) => convert::convert(args),
        Command::Scenes => {
            scenes();
            Ok(())
        }
        Command::Models { key } => models(key.as_deref()),
        Command::Merge(args) => merge::merge(args),
        Command::Skin(cmd) => skin(cmd),
        Command::Plot(cmd) => lab::plot(cmd),
        Command::Gonio(args) => lab::gonio(args),
        Command::Fit { model, args } => lab::fit(model, args),
        Command::Compare { models, args } => lab::compare(models, args),
        Command::Editor(args) => lustre_editor::serve(lustre_editor::EditorOptions {
            library: args.library,
            port: args.port,
            bind: args.bind,
            scene: args.scene,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", error_chain(&e));
            ExitCode::FAILURE
        }
    }
}

/// An error and its causes on one line, each said once: a library error that already
/// quotes its cause (a file error quoting the operating system's text) is not followed by
/// the cause again.
fn error_chain(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// `NAME (did you mean "x"?)` or `NAME`, with a huge name shown cut.
fn unknown(name: &str, known: &[&str]) -> String {
    format!(
        "'{}'{}",
        lustre_scene::limits::echo(name),
        lustre_scene::hint::did_you_mean(name, known)
    )
}

/// A model key for the laboratory's `--model KEY[:PARAMS]`, or an error with a hint.
pub(crate) fn check_model_key(spec: &str) -> Result<()> {
    let key = spec.split_once(':').map_or(spec, |(k, _)| k).trim();
    if key == "merl" || key == "heightfield" || lustre_models::find(key).is_some() {
        return Ok(());
    }
    let keys = lustre_models::keys();
    bail!(
        "no model {} (available: {})",
        unknown(key, &keys),
        keys.join(", ")
    )
}

/// A flag's value checked against the limit the scene file's field has.
fn flag_limit<T>(flag: &str, checked: Result<T, String>) -> Result<T> {
    checked.map_err(|m| anyhow::anyhow!("--{flag}: {m}"))
}

fn render(args: RenderArgs) -> Result<()> {
    let animated = if let Some(path) = &args.scene {
        lustre_scene::animation::load_file(path).map_err(|e| anyhow::anyhow!("{e}"))?
    } else if let Some(name) = &args.example {
        let Some(ex) = lustre_scene::example(name) else {
            let names: Vec<&str> = lustre_scene::examples().iter().map(|e| e.name).collect();
            bail!(
                "no built-in scene {} (available: {})",
                unknown(name, &names),
                names.join(", ")
            );
        };
        lustre_scene::animation::load_str(
            ex.toml,
            &format!("example:{}", ex.name),
            lustre_scene::Example::base_dir(),
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?
    } else {
        lustre_scene::animation::AnimatedScene {
            loaded: lustre_scene::default_scene(),
            animation: None,
        }
    };
    let (loaded, animation) = (animated.loaded, animated.animation);
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let loaded_warnings = loaded.warnings;
    let mut scene = loaded.scene;
    use lustre_scene::limits;

    // Flags override the scene's settings.
    let overrides = lustre_render::overrides::Overrides {
        renderer: args.renderer,
        shading: args.shading,
        interpolation: args.interpolation,
        convention: args.convention,
        color_mode: args.color,
        width: args.width,
        height: args.height,
        spp: args.spp,
        seed: args.seed,
        max_depth: args.max_depth,
        exposure: args.exposure,
        tonemap: args.tonemap,
        msaa: args
            .msaa
            .as_deref()
            .map(str::parse)
            .transpose()
            .context("--msaa")?,
        cull_backfaces: args.cull,
        raster_shadows: args.shadows,
        sample_shading: args.sample_shading,
        sampler: args.sampler,
        pixel_filter: args.pixel_filter,
        trace_schedule: args.trace_schedule,
        sample_clamp: args.sample_clamp,
    };
    overrides
        .apply(&mut scene)
        .map_err(|e| anyhow::anyhow!("--{}: {}", e.field, e.message))?;
    let cam = &scene.camera;
    if let Some(c) = args.crop {
        if c[2] > cam.width || c[3] > cam.height {
            bail!(
                "--crop {},{},{},{} reaches outside the {}x{} image",
                c[0],
                c[1],
                c[2],
                c[3],
                cam.width,
                cam.height
            );
        }
    }
    // Renderer-dependent warnings, unless the model's own constructor said it already.
    for w in lustre_scene::render_warnings(&scene) {
        let said = loaded_warnings
            .iter()
            .any(|l| l.contains("delta") && w.split('"').nth(1).is_some_and(|m| l.contains(m)));
        if !said {
            eprintln!("warning: {w}");
        }
    }
    let settings = scene.settings.clone();
    if args.crop.is_some() {
        if settings.renderer == Renderer::Raster {
            bail!("--crop is for the ray tracer (--renderer direct or path)");
        }
        if !has_extension(&args.output, "exr") {
            bail!("--crop writes linear EXR so that `lustre merge` is exact: use -o NAME.exr");
        }
    }

    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = args.threads {
            let n = i64::try_from(n).unwrap_or(i64::MAX);
            b = b.num_threads(flag_limit("threads", limits::threads(n))?);
        }
        b.build().context("cannot start the worker threads")?
    };
    if animation.is_some() || args.sequence.is_used() {
        return sequence::run(&args, &loaded.source, &scene, animation.as_ref(), &pool);
    }

    let bar = progress_bar(args.quiet);
    let report = |f: f32| bar.set_position((f.clamp(0.0, 1.0) * 1000.0) as u64);
    let start = Instant::now();
    let (film, output, placed) = pool.install(|| {
        render_frame(
            std::slice::from_ref(&scene),
            args.crop,
            &args.output,
            &report,
        )
    })?;
    let elapsed = start.elapsed();
    bar.finish_and_clear();
    write_film(&film, &output, placed, &scene)?;
    if !args.quiet {
        // The raster renderer's choice is the shading; the ray tracers' is the samples.
        let method = match settings.renderer {
            Renderer::Raster => format!("{} shading", settings.shading.name()),
            Renderer::Direct | Renderer::Path => format!("{} spp", settings.spp),
        };
        eprintln!(
            "{}: {}x{}, {} triangles, {} renderer, {method}, {:.3} s -> {}",
            loaded.source,
            film.width,
            film.height,
            scene.triangle_count(),
            settings.renderer.name(),
            elapsed.as_secs_f64(),
            output.display()
        );
    }
    Ok(())
}

/// Write a rendered film: a crop as a placed EXR window, a whole frame as PNG or EXR.
pub(crate) fn write_film(
    film: &lustre_core::film::Film,
    output: &Path,
    placed: Option<(u32, u32)>,
    scene: &lustre_core::scene::Scene,
) -> Result<()> {
    let written = match placed {
        Some((x0, y0)) => {
            let cam = &scene.camera;
            film.write_exr_placed(output, cam.width, cam.height, x0, y0)
        }
        None => film.write(output, scene.settings.exposure, scene.settings.tonemap),
    };
    written.map_err(|e| anyhow::anyhow!("{e}"))
}

/// Render one frame with the scene's renderer: `slices` holds the scene at each instant of
/// the shutter (one for a still frame; the ray tracers average several for motion blur, the
/// rasterizer draws the first). Returns the film, the file it goes to (a crop's name says
/// its window) and a crop's place in the whole image.
/// A rendered frame: its film, the file to write it to, and where a crop sits in the image.
pub(crate) type RenderedFrame = (lustre_core::film::Film, PathBuf, Option<(u32, u32)>);

pub(crate) fn render_frame(
    slices: &[lustre_core::scene::Scene],
    crop: Option<[u32; 4]>,
    output: &Path,
    report: &(dyn Fn(f32) + Sync),
) -> Result<RenderedFrame> {
    let job = lustre_render::Job {
        crop,
        progress: Some(report),
        cancel: None,
    };
    let rendered =
        lustre_render::render_slices(slices, &job).map_err(|e| anyhow::anyhow!("{e}"))?;
    // A crop is written as its own window, placed in the whole image (see `lustre merge`);
    // the file name says where it sits too.
    Ok(match crop {
        Some(_) => {
            let w = rendered.window;
            (rendered.film, crop_file_name(output, w), Some((w[0], w[1])))
        }
        None => (rendered.film, output.to_path_buf(), None),
    })
}

/// A bar that appears only when a render takes longer than a moment (and never with -q or
/// when stderr is not a terminal: indicatif hides itself then).
fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {percent}% (eta {eta})",
        )
        .expect("static template"),
    );
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

fn scenes() {
    println!("Built-in scenes (render one with `lustre render --example NAME`):\n");
    let width = lustre_scene::examples()
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(0);
    for e in lustre_scene::examples() {
        println!("  {:width$}  {}", e.name, e.description);
    }
}

fn models(only: Option<&str>) -> Result<()> {
    use lustre_core::brdf::ParamKind;
    if let Some(k) = only {
        if lustre_models::find(k).is_none() {
            let keys = lustre_models::keys();
            bail!(
                "no model {} (available: {})",
                unknown(k, &keys),
                keys.join(", ")
            );
        }
    }
    for m in lustre_models::REGISTRY {
        if only.is_some_and(|k| k != m.key) {
            continue;
        }
        println!("{} — {}", m.key, m.title);
        println!("    {}", m.summary);
        println!("    {}", m.citation);
        for p in m.params {
            let range = match p.kind {
                ParamKind::Float { min, max } => format!("[{min}, {max}]"),
                ParamKind::Color { min, max } => format!("rgb in [{min}, {max}]"),
                ParamKind::Bool => "true | false".into(),
                ParamKind::Choice(c) => c.join(" | "),
                ParamKind::Text => "text".into(),
                ParamKind::File => "file path (relative to the scene file)".into(),
            };
            let default = lustre_core::schema::default_text(p.default);
            let unit = if p.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", p.unit)
            };
            let when = p
                .active_when
                .map(|w| format!(" (only when {} = {})", w.param, w.values.join(" | ")))
                .unwrap_or_default();
            println!(
                "      {:<18} {:<22} default {:<18} {}{when}",
                p.name,
                format!("{range}{unit}"),
                default,
                p.doc
            );
        }
        if let Some(notes) = lustre_models::data_notes(m.key) {
            print!("{notes}");
        }
        println!();
    }
    Ok(())
}

fn skin(cmd: SkinCommand) -> Result<()> {
    use lustre_analysis::skin;
    match cmd {
        SkinCommand::Decompose {
            image,
            out,
            linear,
            reference_vectors,
        } => {
            let (pixels, w, h) = if has_extension(&image, "exr") {
                let f = lustre_core::film::Film::read_exr(&image)
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                (f.pixels, f.width as usize, f.height as usize)
            } else {
                skin::read_png(&image, !linear).map_err(|e| anyhow::anyhow!("{e}"))?
            };
            let vectors = reference_vectors.then(skin::PigmentVectors::reference);
            let dec = skin::decompose(&pixels, w, h, vectors)
                .map_err(|e| anyhow::anyhow!("{}: {e}", image.display()))?;
            skin::save_decomposition(&out, &dec, &pixels).map_err(|e| anyhow::anyhow!("{e}"))?;
            let usable = dec.valid.iter().filter(|&&v| v).count();
            eprintln!(
                "{}: {usable} of {} pixels decomposed -> {}",
                image.display(),
                dec.valid.len(),
                out.display()
            );
            Ok(())
        }
        SkinCommand::Synthesize {
            decomposition,
            output,
            melanin,
            hemoglobin,
            shading,
        } => {
            for (name, v) in [
                ("melanin", melanin),
                ("hemoglobin", hemoglobin),
                ("shading", shading),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("--{name} must be a non-negative number");
                }
            }
            let (dec, original) =
                skin::load_decomposition(&decomposition).map_err(|e| anyhow::anyhow!("{e}"))?;
            let pixels = skin::synthesize(
                &dec,
                skin::Scales {
                    melanin,
                    hemoglobin,
                    shading,
                },
                Some(&original),
            );
            let film = lustre_core::film::Film {
                width: dec.width as u32,
                height: dec.height as u32,
                pixels,
            };
            film.write(&output, 0.0, ToneMap::Clamp)
                .map_err(|e| anyhow::anyhow!("{e}"))
        }
    }
}

fn has_extension(p: &Path, ext: &str) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// `frame.exr` + window -> `frame.x0_y0_x1_y1.exr` (unless the name already says it).
pub(crate) fn crop_file_name(output: &Path, w: [u32; 4]) -> PathBuf {
    if window_from_name(output) == Some(w) {
        return output.to_path_buf();
    }
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("crop");
    output.with_file_name(format!("{stem}.{}_{}_{}_{}.exr", w[0], w[1], w[2], w[3]))
}

/// Read the window from a file name like `frame.0_0_256_128.exr`.
pub(crate) fn window_from_name(p: &Path) -> Option<[u32; 4]> {
    let stem = p.file_stem()?.to_str()?;
    let suffix = stem.rsplit('.').next()?;
    let v: Vec<u32> = suffix.split('_').filter_map(|t| t.parse().ok()).collect();
    (v.len() == 4).then(|| [v[0], v[1], v[2], v[3]])
}
