//! Frame sequences: `lustre render scene.toml --frames 0..120 -o out/frame_%04d.png`.
//!
//! Each frame is the scene at that frame's instant ([`Animation::scene_at`]) rendered by the
//! same code as a single frame, so frame N of a sequence has the bytes of `--frame N`. A frame
//! whose file exists is skipped (an interrupted sequence resumes where it stopped) unless
//! `--force`; every frame is written under a temporary name and renamed, so an interrupted
//! write leaves no half file that a resumed run would take for finished.

use crate::{render_frame, write_film, RenderArgs};
use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use lustre_core::film::Film;
use lustre_core::scene::{Renderer, Scene, ShadingMode};
use lustre_scene::animation::Animation;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Args, Default)]
pub(crate) struct SequenceArgs {
    /// Render the frames FIRST..END (END excluded; `0..` for all) of the scene's
    /// `[animation]`; -o is then a pattern like out/frame_%04d.png.
    #[arg(long, value_parser = parse_range, conflicts_with = "frame")]
    pub(crate) frames: Option<(u64, Option<u64>)>,
    /// Render frame N of the scene's `[animation]` (default 0).
    #[arg(long)]
    pub(crate) frame: Option<u64>,
    /// Render frames whose output file already exists (they are skipped otherwise).
    #[arg(long)]
    pub(crate) force: bool,
    /// Also write the frames as an animated PNG.
    #[arg(long, value_name = "FILE.png")]
    pub(crate) apng: Option<PathBuf>,
    /// Also write the frames as an animated GIF (256 colours per frame).
    #[arg(long, value_name = "FILE.gif")]
    pub(crate) gif: Option<PathBuf>,
    /// Also encode the frames as a video (.mp4 or .webm) with the `ffmpeg` program.
    #[arg(long, value_name = "FILE.mp4|FILE.webm")]
    pub(crate) video: Option<PathBuf>,
    /// Also write a contact sheet: the frames on a grid in one PNG.
    #[arg(long, value_name = "FILE.png")]
    pub(crate) contact_sheet: Option<PathBuf>,
    /// Draw each frame once per shading mode, side by side left to right in the order given
    /// (raster renderer), e.g. flat,gouraud,phong,fast-phong: the highlight that crawls under
    /// Gouraud shading beside the one that stays under Phong's.
    #[arg(long, value_delimiter = ',', value_name = "MODES")]
    pub(crate) compare_shading: Vec<String>,
    /// The shutter's opening and closing, in frames after each frame's instant
    /// (0 <= OPEN <= CLOSE <= 1), instead of the `[animation]` table's.
    #[arg(long, value_parser = parse_shutter, value_name = "OPEN,CLOSE")]
    pub(crate) shutter: Option<[f64; 2]>,
    /// Instants the shutter is split into for the ray tracers' motion blur (1 to 256; 1 turns
    /// it off), instead of the `[animation]` table's.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub(crate) time_samples: Option<u32>,
}

fn parse_shutter(s: &str) -> Result<[f64; 2], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| format!("'{t}' is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [a, b] if (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && a <= b => Ok([a, b]),
        _ => Err("expected OPEN,CLOSE with 0 <= OPEN <= CLOSE <= 1".into()),
    }
}

impl SequenceArgs {
    pub(crate) fn is_used(&self) -> bool {
        self.frames.is_some()
            || self.frame.is_some()
            || self.apng.is_some()
            || self.gif.is_some()
            || self.video.is_some()
            || self.contact_sheet.is_some()
            || self.shutter.is_some()
            || self.time_samples.is_some()
    }

    fn movies(&self) -> bool {
        self.apng.is_some()
            || self.gif.is_some()
            || self.video.is_some()
            || self.contact_sheet.is_some()
    }
}

/// `A..B`, `A..` or `A` (one frame).
fn parse_range(s: &str) -> Result<(u64, Option<u64>), String> {
    let num = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("'{t}' is not a frame number (expected FIRST..END, e.g. 0..120)"))
    };
    match s.split_once("..") {
        Some((a, "")) => Ok((num(a)?, None)),
        Some((a, b)) => {
            let (a, b) = (num(a)?, num(b)?);
            if b <= a {
                return Err(format!(
                    "the range {a}..{b} holds no frame (END is excluded)"
                ));
            }
            Ok((a, Some(b)))
        }
        None => num(s).map(|a| (a, Some(a + 1))),
    }
}

/// The output file of frame `n`: the pattern's one `%d` or `%0Nd` replaced by the number.
pub(crate) fn frame_path(pattern: &Path, n: u64) -> Result<PathBuf> {
    let text = pattern.to_str().with_context(|| {
        format!(
            "the output pattern {} is not valid UTF-8",
            pattern.display()
        )
    })?;
    let Some(at) = text.find('%') else {
        return Ok(pattern.to_path_buf());
    };
    let rest = &text[at + 1..];
    let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
    if !rest[digits.len()..].starts_with('d') || text[at + 1 + digits.len() + 1..].contains('%') {
        bail!(
            "-o {}: a frame pattern holds one %d or %0Nd (e.g. out/frame_%04d.png) and no other %",
            pattern.display()
        );
    }
    let width: usize = if digits.is_empty() {
        0
    } else {
        digits.parse().unwrap_or(0).min(20)
    };
    let name = format!(
        "{}{:0width$}{}",
        &text[..at],
        n,
        &text[at + 2 + digits.len()..]
    );
    Ok(PathBuf::from(name))
}

/// Refuse an output folder that cannot be made or written, before any frame is rendered.
fn check_writable(first: &Path, pattern: &Path) -> Result<()> {
    let dir = match first.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).with_context(|| {
        format!(
            "-o {}: cannot create the folder {}",
            pattern.display(),
            dir.display()
        )
    })?;
    let probe = dir.join(format!(".lustre-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").with_context(|| {
        format!(
            "-o {}: cannot write in the folder {}",
            pattern.display(),
            dir.display()
        )
    })?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// `out/frame_0001.png` -> `out/frame_0001.partial.png`: the extension still says the format.
fn partial_name(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("frame");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("png");
    path.with_file_name(format!(".{stem}.partial.{ext}"))
}

/// The scene at each instant the frame's shutter is sampled at: several for the ray tracers
/// when the shutter is open, else the one instant it opens.
fn frame_slices(anim: &Animation, base: &Scene, frame: u64) -> Result<Vec<Scene>> {
    let mut times = anim.shutter_times(frame);
    if base.settings.renderer == Renderer::Raster {
        times.truncate(1);
    }
    times
        .into_iter()
        .map(|t| anim.scene_at(base, t).map_err(|e| anyhow::anyhow!("{e}")))
        .collect()
}

pub(crate) fn run(
    args: &RenderArgs,
    source: &str,
    base: &Scene,
    animation: Option<&Animation>,
    pool: &rayon::ThreadPool,
) -> Result<()> {
    let seq = &args.sequence;
    let Some(anim) = animation else {
        bail!(
            "{source}: --frames, --frame and the movie outputs need an [animation] table in the \
             scene (see docs/animation.md)"
        );
    };
    let mut anim = anim.clone();
    if let Some(s) = seq.shutter {
        anim.shutter = s;
    }
    if let Some(k) = seq.time_samples {
        anim.time_samples = k;
    }
    let anim = &anim;
    let (first, end) = match (seq.frames, seq.frame) {
        (Some((a, b)), _) => (a, b.unwrap_or(anim.frames as u64)),
        (None, Some(n)) => (n, n + 1),
        (None, None) if seq.movies() => (0, anim.frames as u64),
        (None, None) => (0, 1),
    };
    anim.check_frame(first)
        .map_err(|e| anyhow::anyhow!("--frames/--frame: {e}"))?;
    anim.check_frame(end - 1)
        .map_err(|e| anyhow::anyhow!("--frames/--frame: {e}"))?;
    let many = end - first > 1;
    if many && args.crop.is_some() {
        bail!("--crop renders one frame: use it with --frame N");
    }
    let has_pattern = args.output.to_str().is_some_and(|s| s.contains('%'));
    if many && !has_pattern {
        bail!(
            "-o {}: {} frames need a file-name pattern such as out/frame_%04d.png",
            args.output.display(),
            end - first
        );
    }
    if base.settings.renderer == Renderer::Raster && anim.has_motion_blur() && !args.quiet {
        eprintln!(
            "warning: the shutter is open for part of each frame, but motion blur is the ray \
             tracer's (--renderer direct or path): the raster renderer draws the instant the \
             shutter opens"
        );
    }
    let modes: Vec<ShadingMode> = seq
        .compare_shading
        .iter()
        .map(|m| {
            ShadingMode::parse(m).with_context(|| {
                format!(
                    "--compare-shading: '{}' is not a shading mode (one of {})",
                    lustre_scene::limits::echo(m),
                    ShadingMode::NAMES.join(", ")
                )
            })
        })
        .collect::<Result<_>>()?;
    if !modes.is_empty() && (base.settings.renderer != Renderer::Raster || args.crop.is_some()) {
        bail!("--compare-shading is for the raster renderer's shading modes, without --crop");
    }
    let paths: Vec<PathBuf> = (first..end)
        .map(|n| frame_path(&args.output, n))
        .collect::<Result<_>>()?;
    check_writable(&paths[0], &args.output)?;

    let todo: Vec<(u64, &PathBuf)> = (first..end)
        .zip(&paths)
        .filter(|(_, p)| seq.force || !p.exists())
        .collect();
    let skipped = paths.len() - todo.len();
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(todo.len() as u64 * 1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta})",
            )
            .expect("static template"),
        );
        bar.enable_steady_tick(Duration::from_millis(250));
        bar
    };
    let start = Instant::now();
    for (i, (n, path)) in todo.iter().enumerate() {
        bar.set_message(format!("frame {n} ({} of {})", i + 1, todo.len()));
        let slices = frame_slices(anim, base, *n)?;
        let done = i as u64 * 1000;
        let report = |f: f32| bar.set_position(done + (f.clamp(0.0, 1.0) * 1000.0) as u64);
        let tmp = partial_name(path);
        let (film, written, placed) = if modes.is_empty() {
            pool.install(|| render_frame(&slices, args.crop, &tmp, &report))?
        } else {
            let films = modes
                .iter()
                .enumerate()
                .map(|(k, &mode)| {
                    let mut s = slices.clone();
                    s.iter_mut().for_each(|s| s.settings.shading = mode);
                    let part = |f: f32| report((k as f32 + f) / modes.len() as f32);
                    Ok(pool.install(|| render_frame(&s, None, &tmp, &part))?.0)
                })
                .collect::<Result<Vec<Film>>>()?;
            (side_by_side(&films), tmp.clone(), None)
        };
        write_film(&film, &written, placed, &slices[0])?;
        let target = if placed.is_some() {
            crate::crop_file_name(
                path,
                [
                    placed.map_or(0, |p| p.0),
                    placed.map_or(0, |p| p.1),
                    placed.map_or(0, |p| p.0) + film.width,
                    placed.map_or(0, |p| p.1) + film.height,
                ],
            )
        } else {
            (*path).clone()
        };
        std::fs::rename(&written, &target).with_context(|| {
            format!("cannot move {} to {}", written.display(), target.display())
        })?;
        bar.set_position(done + 1000);
    }
    bar.finish_and_clear();
    if !args.quiet {
        let secs = start.elapsed().as_secs_f64();
        let rendered = todo.len();
        let per = if rendered > 0 {
            secs / rendered as f64
        } else {
            0.0
        };
        let blur = if anim.has_motion_blur() && base.settings.renderer != Renderer::Raster {
            format!(", motion blur over {} instants", anim.time_samples)
        } else {
            String::new()
        };
        eprintln!(
            "{source}: frames {first}..{end}: {rendered} rendered, {skipped} skipped (their files \
             exist; --force renders them again), {}x{}, {} renderer{blur}, {secs:.3} s ({per:.3} s \
             per frame) -> {}",
            base.camera.width,
            base.camera.height,
            base.settings.renderer.name(),
            args.output.display()
        );
    }
    crate::movie::write_all(seq, &paths, &args.output, first, anim.fps, args.quiet)
}

/// Films of one size placed left to right in one film.
fn side_by_side(films: &[Film]) -> Film {
    let (w, h) = (films[0].width, films[0].height);
    let mut out = Film::new(w * films.len() as u32, h, [0.0; 3]);
    for (k, f) in films.iter().enumerate() {
        for y in 0..h {
            for x in 0..w {
                out.pixels[(y * out.width + k as u32 * w + x) as usize] =
                    f.pixels[(y * w + x) as usize];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_take_one_number() {
        let p = |s: &str, n| frame_path(Path::new(s), n).map(|p| p.display().to_string());
        assert_eq!(p("out/frame_%04d.png", 7).unwrap(), "out/frame_0007.png");
        assert_eq!(p("f%d.exr", 123).unwrap(), "f123.exr");
        assert_eq!(p("still.png", 3).unwrap(), "still.png");
        assert!(p("a%04d_%d.png", 1).is_err());
        assert!(p("a%s.png", 1).is_err());
        assert!(p("a%.png", 1).is_err());
    }

    #[test]
    fn ranges() {
        assert_eq!(parse_range("0..120"), Ok((0, Some(120))));
        assert_eq!(parse_range("5.."), Ok((5, None)));
        assert_eq!(parse_range("9"), Ok((9, Some(10))));
        assert!(parse_range("4..4").is_err());
        assert!(parse_range("a..3").is_err());
    }
}
