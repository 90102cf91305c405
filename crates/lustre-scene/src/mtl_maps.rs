//! The texture maps of an MTL material (`map_Kd`, `map_Ks`, `map_Ns`, `map_d`,
//! `bump` / `map_Bump`, `norm`), read from the statement's text: its options, then the
//! file, named relative to the MTL file (Wavefront's MTL specification, "Texture map
//! statements"). What the loader makes of them is in `resolve/mtl_maps.rs`.

use std::path::{Path, PathBuf};

/// One map statement: the file and the options the loader applies.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MtlMap {
    /// The image, resolved against the MTL file's folder.
    pub file: PathBuf,
    /// `-s u v`: the UV scale.
    pub scale: [f64; 2],
    /// `-o u v`: the UV offset.
    pub offset: [f64; 2],
    /// `-clamp on`.
    pub clamp: bool,
    /// `-bm x`: the bump multiplier.
    pub bump_multiplier: f64,
    /// Options given that the loader does not apply (for a warning).
    pub ignored: Vec<String>,
}

/// The maps of one MTL material.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MtlMaps {
    pub kd: Option<MtlMap>,
    pub ks: Option<MtlMap>,
    pub ns: Option<MtlMap>,
    pub d: Option<MtlMap>,
    pub bump: Option<MtlMap>,
    pub norm: Option<MtlMap>,
}

impl MtlMaps {
    /// The maps of a material tobj read, with files relative to `dir` (None for an
    /// embedded MTL, whose maps have no folder: they are dropped).
    pub fn from_tobj(m: &tobj::Material, dir: Option<&Path>) -> MtlMaps {
        let Some(dir) = dir else {
            return MtlMaps::default();
        };
        let read = |s: &Option<String>| s.as_deref().and_then(|s| parse(s, dir));
        MtlMaps {
            kd: read(&m.diffuse_texture),
            ks: read(&m.specular_texture),
            ns: read(&m.shininess_texture),
            d: read(&m.dissolve_texture),
            // tobj files both `bump` and `map_Bump` here.
            bump: read(&m.normal_texture),
            norm: m.unknown_param.get("norm").and_then(|s| parse(s, dir)),
        }
    }
}

/// How many numbers an option takes at most (the specification's list).
fn arity(option: &str) -> Option<usize> {
    Some(match option {
        "-o" | "-s" | "-t" => 3,
        "-mm" => 2,
        "-bm" | "-blendu" | "-blendv" | "-boost" | "-texres" | "-clamp" | "-imfchan" | "-type"
        | "-cc" => 1,
        _ => return None,
    })
}

/// A statement's text `[-option args ...] file`; None when it names no file.
pub fn parse(text: &str, dir: &Path) -> Option<MtlMap> {
    let words: Vec<&str> = text.split_whitespace().collect();
    let mut map = MtlMap {
        scale: [1.0, 1.0],
        bump_multiplier: 1.0,
        ..MtlMap::default()
    };
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        let Some(n) = arity(w) else {
            break;
        };
        // Numeric options take up to n numbers; the others exactly one word.
        let mut args = Vec::new();
        let mut j = i + 1;
        while j < words.len() && args.len() < n {
            let numeric = !matches!(
                w,
                "-clamp" | "-imfchan" | "-type" | "-blendu" | "-blendv" | "-cc"
            );
            if numeric && words[j].parse::<f64>().is_err() {
                break;
            }
            args.push(words[j]);
            j += 1;
        }
        let nums: Vec<f64> = args.iter().filter_map(|a| a.parse().ok()).collect();
        let finite = nums.iter().all(|x| x.is_finite());
        match w {
            "-s" if finite && nums.len() >= 2 && nums[0] != 0.0 && nums[1] != 0.0 => {
                map.scale = [nums[0], nums[1]]
            }
            "-o" if finite && nums.len() >= 2 => map.offset = [nums[0], nums[1]],
            "-bm" if finite && nums.len() == 1 => map.bump_multiplier = nums[0],
            "-clamp" => map.clamp = args.first() == Some(&"on"),
            _ => map
                .ignored
                .push(format!("{w} {}", args.join(" ")).trim().to_string()),
        }
        i = j;
    }
    let file = words[i..].join(" ");
    if file.is_empty() {
        return None;
    }
    map.file = dir.join(file);
    Some(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_come_before_the_file_and_unknown_ones_are_named() {
        let m = parse(
            "-bm 0.25 -s 2 3 1 -o 0.5 0 -clamp on -mm 0 1 tex/bricks h.png",
            Path::new("/m"),
        )
        .unwrap();
        assert_eq!(m.file, Path::new("/m/tex/bricks h.png"));
        assert_eq!(m.bump_multiplier, 0.25);
        assert_eq!(m.scale, [2.0, 3.0]);
        assert_eq!(m.offset, [0.5, 0.0]);
        assert!(m.clamp);
        assert_eq!(m.ignored, vec!["-mm 0 1".to_string()]);
        let plain = parse("albedo.png", Path::new("d")).unwrap();
        assert_eq!(plain.file, Path::new("d/albedo.png"));
        assert_eq!(
            (plain.scale, plain.bump_multiplier, plain.clamp),
            ([1.0, 1.0], 1.0, false)
        );
        assert!(parse("-bm 2", Path::new(".")).is_none());
    }
}
