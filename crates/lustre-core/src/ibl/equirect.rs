//! Arithmetic of the bilinear taps into the equirectangular levels and maps.
//!
//! The (u, v) of a direction is [`crate::environment::uv_of_direction`] (the one mapping of
//! both renderers, already free of the C library's inverse trigonometry); what is left per
//! tap is the texel's corner, a floor.

/// floor(x) for x > -2^31 by truncation: `f32::floor` is a library call on the baseline
/// x86-64 target (no SSE4.1 rounding instruction), a measurable share of every bilinear tap.
#[inline]
pub fn floor(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_matches_the_librarys() {
        for i in -4000..4000 {
            let x = i as f32 * 0.001_7;
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert_eq!(floor(-1.0), -1.0);
        assert_eq!(floor(2.0), 2.0);
    }
}
