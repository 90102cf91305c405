//! Moving pictures from a rendered sequence of PNG frames: an animated PNG and an animated
//! GIF written in-process (the `png` and `image` crates' encoders), a video through the
//! `ffmpeg` program when it is on PATH, and a contact sheet of the frames.

use crate::sequence::SequenceArgs;
use anyhow::{bail, Context, Result};
use image::RgbImage;
use std::path::{Path, PathBuf};

/// The widest contact sheet, in pixels.
const SHEET_MAX_WIDTH: u32 = 2048;

/// Write every movie output the command asked for, from the sequence's frame files.
pub(crate) fn write_all(
    seq: &SequenceArgs,
    frames: &[PathBuf],
    pattern: &Path,
    first: u64,
    fps: f64,
    quiet: bool,
) -> Result<()> {
    let wanted = [&seq.apng, &seq.gif, &seq.contact_sheet];
    if wanted.iter().any(|w| w.is_some()) {
        let images = read_frames(frames)?;
        let mut done = Vec::new();
        if let Some(p) = &seq.apng {
            write_apng(p, &images, fps)?;
            done.push(p);
        }
        if let Some(p) = &seq.gif {
            write_gif(p, &images, fps)?;
            done.push(p);
        }
        if let Some(p) = &seq.contact_sheet {
            contact_sheet(&images)
                .save(p)
                .with_context(|| format!("cannot write the contact sheet {}", p.display()))?;
            done.push(p);
        }
        if !quiet {
            for p in done {
                eprintln!("{} frames -> {}", images.len(), p.display());
            }
        }
    }
    if let Some(p) = &seq.video {
        write_video(p, pattern, first, fps)?;
        if !quiet {
            eprintln!("{} frames -> {} (ffmpeg)", frames.len(), p.display());
        }
    }
    Ok(())
}

/// Read the frames back (8-bit sRGB PNG), all of one size.
fn read_frames(frames: &[PathBuf]) -> Result<Vec<RgbImage>> {
    let mut out: Vec<RgbImage> = Vec::with_capacity(frames.len());
    for p in frames {
        if !p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
        {
            bail!("the movie outputs are made from PNG frames: render with -o NAME_%04d.png");
        }
        let img = image::open(p)
            .with_context(|| format!("cannot read the frame {}", p.display()))?
            .to_rgb8();
        if let Some(first) = out.first() {
            if first.dimensions() != img.dimensions() {
                bail!(
                    "{} is {}x{} but the first frame is {}x{}: a movie needs frames of one size \
                     (render them again with --force)",
                    p.display(),
                    img.width(),
                    img.height(),
                    first.width(),
                    first.height()
                );
            }
        }
        out.push(img);
    }
    Ok(out)
}

/// The frame delay as a fraction of a second that APNG and GIF can hold (milliseconds,
/// at least 10 ms: browsers slow down faster GIFs).
fn delay_ms(fps: f64) -> u16 {
    (1000.0 / fps).round().clamp(10.0, 60_000.0) as u16
}

/// An animated PNG that loops forever.
pub(crate) fn write_apng(path: &Path, frames: &[RgbImage], fps: f64) -> Result<()> {
    let (w, h) = frames[0].dimensions();
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_compression(png::Compression::High);
    let apng = |e: png::EncodingError| {
        anyhow::anyhow!("{}: cannot write the animated PNG: {e}", path.display())
    };
    enc.set_animated(frames.len() as u32, 0).map_err(apng)?;
    enc.set_frame_delay(delay_ms(fps), 1000).map_err(apng)?;
    let mut writer = enc.write_header().map_err(apng)?;
    for f in frames {
        writer.write_image_data(f.as_raw()).map_err(apng)?;
    }
    writer.finish().map_err(apng)
}

/// An animated GIF that loops forever; each frame gets its own 256-colour palette.
pub(crate) fn write_gif(path: &Path, frames: &[RgbImage], fps: f64) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    let gif =
        |e: image::ImageError| anyhow::anyhow!("{}: cannot write the GIF: {e}", path.display());
    enc.set_repeat(Repeat::Infinite).map_err(gif)?;
    let delay = Delay::from_numer_denom_ms(delay_ms(fps) as u32, 1);
    for f in frames {
        let rgba = image::DynamicImage::ImageRgb8(f.clone()).to_rgba8();
        enc.encode_frame(Frame::from_parts(rgba, 0, 0, delay))
            .map_err(gif)?;
    }
    Ok(())
}

/// The frames on a grid, left to right and top to bottom, scaled down so the sheet is at
/// most [`SHEET_MAX_WIDTH`] wide.
pub(crate) fn contact_sheet(frames: &[RgbImage]) -> RgbImage {
    let n = frames.len() as u32;
    let cols = (n as f64).sqrt().ceil().max(1.0) as u32;
    let rows = n.div_ceil(cols);
    let (w, h) = frames[0].dimensions();
    let tw = w.min(SHEET_MAX_WIDTH / cols).max(1);
    let th = ((h as u64 * tw as u64) / w as u64).max(1) as u32;
    let gap = 2;
    let mut sheet = RgbImage::new(cols * (tw + gap) + gap, rows * (th + gap) + gap);
    for (i, f) in frames.iter().enumerate() {
        let thumb = if tw == w {
            f.clone()
        } else {
            image::imageops::resize(f, tw, th, image::imageops::FilterType::Triangle)
        };
        let (c, r) = (i as u32 % cols, i as u32 / cols);
        image::imageops::replace(
            &mut sheet,
            &thumb,
            (gap + c * (tw + gap)) as i64,
            (gap + r * (th + gap)) as i64,
        );
    }
    sheet
}

/// Encode the frames with `ffmpeg` (H.264 for .mp4, VP9 for .webm), reading them through
/// the same numbered pattern they were written with.
pub(crate) fn write_video(path: &Path, pattern: &Path, first: u64, fps: f64) -> Result<()> {
    let codec: &[&str] = match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("mp4") => &["-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18"],
        Some("webm") => &["-c:v", "libvpx-vp9", "-b:v", "0", "-crf", "30"],
        _ => bail!(
            "--video {}: the file must end in .mp4 or .webm",
            path.display()
        ),
    };
    let out = std::process::Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-framerate",
            &format!("{fps}"),
            "-start_number",
            &first.to_string(),
            "-i",
        ])
        .arg(pattern)
        // Even sizes for yuv420p.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args(codec)
        .arg(path)
        .output();
    match out {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => bail!(
            "--video {}: the ffmpeg program is not on PATH, so no video can be encoded; install \
             ffmpeg, or use --apng or --gif, which need nothing else",
            path.display()
        ),
        Err(e) => bail!("--video {}: cannot run ffmpeg: {e}", path.display()),
        Ok(o) if !o.status.success() => bail!(
            "--video {}: ffmpeg failed ({}): {}",
            path.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Ok(_) => Ok(()),
    }
}
