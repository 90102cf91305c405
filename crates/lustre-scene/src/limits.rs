//! The limits on every render setting, defined once: the scene loader checks a scene file's
//! `[camera]` and `[render]` values against them, and the CLI checks its flags against the
//! same functions, so a setting has one range whatever gives it. `docs/limits.md` lists
//! them with the file-size caps of [`lustre_core::io`].
//!
//! Each check returns the message without its prefix; the caller adds where the value came
//! from (`scene.toml:4:9: render field "spp": ` or `--spp: `).

/// Largest width or height, in pixels.
pub const MAX_RESOLUTION: i64 = 16384;
/// Largest image, in pixels (8192 x 8192).
pub const MAX_PIXELS: i64 = 1 << 26;
/// Most samples per pixel.
pub const MAX_SPP: i64 = 1 << 20;
/// Longest path of the path tracer, in bounces.
pub const MAX_DEPTH: i64 = 1024;
/// Largest exposure, in stops either way.
pub const MAX_EXPOSURE_STOPS: f64 = 64.0;
/// Most worker threads: far more than any machine's cores, few enough to start at once.
pub const MAX_THREADS: i64 = 1024;
/// Largest triangle count one generated shape may have: a 1024 x 1024 sphere, about 120 MiB
/// with its normals, so that one object of a scene file cannot take the memory of many.
pub const MAX_SHAPE_TRIANGLES: u64 = 1 << 21;
/// Longest name or word Lustre compares for a "did you mean" hint, and the most of it an
/// error message repeats; a longer one is shown cut, with its length.
pub const MAX_ECHOED_CHARS: usize = 64;

/// An integer in `[lo, hi]`.
pub fn int_in(x: i64, lo: i64, hi: i64) -> Result<i64, String> {
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(format!("{x} is out of range [{lo}, {hi}]"))
    }
}

/// A width or height.
pub fn resolution(x: i64) -> Result<u32, String> {
    int_in(x, 1, MAX_RESOLUTION).map(|x| x as u32)
}

/// Both sides of an image, and their product against [`MAX_PIXELS`].
pub fn image_size(width: i64, height: i64) -> Result<(u32, u32), String> {
    let (w, h) = (resolution(width)?, resolution(height)?);
    let pixels = width * height;
    if pixels > MAX_PIXELS {
        return Err(format!(
            "{width} x {height} = {pixels} pixels exceeds the limit of {MAX_PIXELS} pixels"
        ));
    }
    Ok((w, h))
}

/// Samples per pixel.
pub fn spp(x: i64) -> Result<u32, String> {
    int_in(x, 1, MAX_SPP).map(|x| x as u32)
}

/// The path tracer's longest path.
pub fn max_depth(x: i64) -> Result<u32, String> {
    int_in(x, 0, MAX_DEPTH).map(|x| x as u32)
}

/// Worker threads.
pub fn threads(x: i64) -> Result<usize, String> {
    int_in(x, 1, MAX_THREADS).map(|x| x as usize)
}

/// Exposure in stops: finite (in single precision too) and within [`MAX_EXPOSURE_STOPS`].
pub fn exposure(x: f64) -> Result<f32, String> {
    if !(x.is_finite() && (x as f32).is_finite()) {
        return Err(format!("must be a finite number, got {x}"));
    }
    if x.abs() > MAX_EXPOSURE_STOPS {
        return Err(format!(
            "{x} is out of range [-{MAX_EXPOSURE_STOPS}, {MAX_EXPOSURE_STOPS}] stops"
        ));
    }
    Ok(x as f32)
}

/// The ray tracer's per-sample clamp: a finite number > 0 (in single precision too).
pub fn sample_clamp(x: f64) -> Result<f32, String> {
    if !(x.is_finite() && (x as f32).is_finite() && x as f32 > 0.0) {
        return Err(format!("must be a finite number > 0, got {x}"));
    }
    Ok(x as f32)
}

/// A name from the input as an error message may repeat it: whole when short, else its
/// first [`MAX_ECHOED_CHARS`] characters and its length.
pub fn echo(name: &str) -> String {
    let mut chars = name.char_indices();
    match chars.nth(MAX_ECHOED_CHARS) {
        None => name.to_string(),
        Some((cut, _)) => format!("{}... ({} characters)", &name[..cut], name.chars().count()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_accept_their_bounds_and_refuse_one_past() {
        assert_eq!(spp(MAX_SPP), Ok(MAX_SPP as u32));
        assert!(spp(MAX_SPP + 1).is_err());
        assert!(spp(0).is_err());
        assert_eq!(max_depth(MAX_DEPTH), Ok(MAX_DEPTH as u32));
        assert!(max_depth(MAX_DEPTH + 1).is_err());
        assert!(threads(MAX_THREADS + 1).is_err());
        assert!(threads(0).is_err());
        assert_eq!(exposure(-64.0), Ok(-64.0));
        assert!(exposure(64.5).is_err());
        assert!(exposure(f64::NAN).is_err());
        assert_eq!(image_size(8192, 8192), Ok((8192, 8192)));
        assert!(image_size(16384, 16384).is_err());
        assert!(image_size(16385, 1).is_err());
    }

    #[test]
    fn long_names_are_echoed_cut_with_their_length() {
        assert_eq!(echo("phong"), "phong");
        let long = "x".repeat(1_000_000);
        let e = echo(&long);
        assert!(e.len() < 100, "{e}");
        assert!(e.ends_with("(1000000 characters)"), "{e}");
        // Cut on a character boundary.
        let wide = "é".repeat(100);
        assert!(echo(&wide).starts_with(&"é".repeat(MAX_ECHOED_CHARS)));
    }
}
