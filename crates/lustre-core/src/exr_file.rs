//! Reading the RGB texels of an OpenEXR file for a loader with its own size cap: the one
//! reader behind environment maps ([`crate::env_file`]) and texture images
//! ([`crate::texture::image_file`]).
//!
//! The header is read first and its first layer's size given to the caller's check, so a
//! hostile header is refused before any pixel is decoded; the pixels are then read with the
//! film's bounded reader ([`crate::film::Film::read_exr`]) and the size checked again (the
//! largest resolution level may differ from the header's layer size). Every failure goes
//! through the caller's own error, which names the file.

use std::path::Path;

/// An image's size and its row-major RGB texels (top row first), as stored (the caller
/// decides what to do with non-finite or negative values).
pub type RgbTexels = (u32, u32, Vec<[f32; 3]>);

/// Read `path`'s texels, refusing a size that `check_size` refuses; `unreadable` makes the
/// caller's error for a file the exr crate cannot read.
pub fn read_rgb<E>(
    path: &Path,
    check_size: impl Fn(u32, u32) -> Result<(), E>,
    unreadable: impl Fn(String) -> E,
) -> Result<RgbTexels, E> {
    let header =
        exr::meta::MetaData::read_from_file(path, false).map_err(|e| unreadable(e.to_string()))?;
    let first = header
        .headers
        .first()
        .ok_or_else(|| unreadable("the file has no image".into()))?;
    let size = first.layer_size;
    check_size(size.width() as u32, size.height() as u32)?;
    let film = crate::film::Film::read_exr(path).map_err(|e| unreadable(e.to_string()))?;
    check_size(film.width, film.height)?;
    Ok((film.width, film.height, film.pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_size_check_sees_the_header_and_refuses_before_the_pixels() {
        let d = std::env::temp_dir().join(format!("lustre-exrfile-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("six_by_two.exr");
        let mut film = crate::film::Film::new(6, 2, [0.5, 0.25, 1.0]);
        film.set(5, 1, [2.0, -1.0, 0.0]);
        film.write_exr(&p).unwrap();
        let seen = std::cell::RefCell::new(Vec::new());
        let (w, h, texels) = read_rgb(
            &p,
            |w, h| {
                seen.borrow_mut().push((w, h));
                Ok::<(), String>(())
            },
            |m| m,
        )
        .unwrap();
        assert_eq!((w, h), (6, 2));
        assert_eq!(texels[11], [2.0, -1.0, 0.0]);
        assert_eq!(*seen.borrow(), vec![(6, 2), (6, 2)]);
        let refused = read_rgb(&p, |w, _| Err(w), |_| 0);
        assert_eq!(refused, Err(6));
        let garbage = d.join("garbage.exr");
        std::fs::write(&garbage, b"not an exr").unwrap();
        let e = read_rgb(&garbage, |_, _| Ok(()), |m| format!("unreadable: {m}"));
        assert!(e.unwrap_err().starts_with("unreadable"));
    }
}
