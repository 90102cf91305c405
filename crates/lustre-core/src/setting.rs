//! The names of the render settings, spelled once. Each enum gets `NAMES` (in the order the
//! CLI and the messages list them), `parse` and `name` from the one table below; the scene
//! loader, the CLI's value parsers and the editor all read these.

use crate::scene::{
    Interpolation, PixelFilter, Renderer, SamplerKind, ShadingMode, ToneMap, TraceSchedule,
};
use crate::shading::Convention;
use crate::spectrum::ColorMode;

/// Inherent `NAMES`, `parse` and `name` for a settings enum from one list of
/// `Variant => "name"` pairs.
macro_rules! named_setting {
    ($ty:ident { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $ty {
            /// Every value's name, in the listed order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The value of this name, or None.
            pub fn parse(s: &str) -> Option<$ty> {
                match s {
                    $($name => Some($ty::$variant),)+
                    _ => None,
                }
            }

            /// The name scene files and the CLI write.
            pub fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)+
                }
            }
        }
    };
}

named_setting!(ShadingMode {
    Flat => "flat",
    Gouraud => "gouraud",
    Phong => "phong",
    FastPhong => "fast-phong",
});

named_setting!(Renderer {
    Raster => "raster",
    Direct => "direct",
    Path => "path",
});

named_setting!(Interpolation {
    Perspective => "perspective",
    Screen => "screen",
});

named_setting!(ToneMap {
    Clamp => "clamp",
    Reinhard => "reinhard",
});

named_setting!(Convention {
    Classic => "classic",
    Radiometric => "radiometric",
});

named_setting!(ColorMode {
    Rgb => "rgb",
    Spectral => "spectral",
});

named_setting!(SamplerKind {
    Sobol => "sobol",
    Independent => "independent",
});

named_setting!(PixelFilter {
    Importance => "importance",
    Splat => "splat",
});

named_setting!(TraceSchedule {
    Batch => "batch",
    Wavefront => "wavefront",
});

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trips<T: Copy + PartialEq + std::fmt::Debug>(
        names: &[&str],
        parse: fn(&str) -> Option<T>,
        name: fn(T) -> &'static str,
    ) {
        for n in names {
            let v = parse(n).unwrap_or_else(|| panic!("{n}"));
            assert_eq!(name(v), *n);
        }
        assert_eq!(parse("no-such-setting"), None);
    }

    #[test]
    fn every_name_parses_to_a_value_with_that_name() {
        round_trips(ShadingMode::NAMES, ShadingMode::parse, ShadingMode::name);
        round_trips(Renderer::NAMES, Renderer::parse, Renderer::name);
        round_trips(
            Interpolation::NAMES,
            Interpolation::parse,
            Interpolation::name,
        );
        round_trips(ToneMap::NAMES, ToneMap::parse, ToneMap::name);
        round_trips(Convention::NAMES, Convention::parse, Convention::name);
        round_trips(ColorMode::NAMES, ColorMode::parse, ColorMode::name);
        round_trips(SamplerKind::NAMES, SamplerKind::parse, SamplerKind::name);
        round_trips(PixelFilter::NAMES, PixelFilter::parse, PixelFilter::name);
        round_trips(
            TraceSchedule::NAMES,
            TraceSchedule::parse,
            TraceSchedule::name,
        );
        assert_eq!(
            ShadingMode::NAMES,
            ["flat", "gouraud", "phong", "fast-phong"]
        );
    }
}
