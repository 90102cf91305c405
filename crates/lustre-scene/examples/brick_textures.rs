//! Writes the brick example's textures (examples/bricks_*.png), made here by code and
//! released with the project under its licence:
//!
//! - `bricks_albedo.png` (sRGB): running-bond bricks, each its own shade of red, in grey
//!   mortar;
//! - `bricks_roughness.png` (linear): the GGX alpha, 0.35-0.5 on the bricks, 0.9 in the mortar;
//! - `bricks_height.png` (linear, 16-bit): 1 on the brick faces, bevelled to 0 in the mortar
//!   joints, with a faint pitting.
//!
//! One tile is 2 bricks across and 4 courses down; it repeats seamlessly.
//!
//! ```text
//! cargo run -p lustre-scene --example brick_textures -- examples
//! ```

use std::path::PathBuf;

const W: u32 = 256;
const H: u32 = 256;
const COURSES: u32 = 4;
const BRICKS: u32 = 2;
/// Mortar joint and bevel widths, in texels.
const JOINT: f32 = 5.0;
const BEVEL: f32 = 6.0;

/// A deterministic hash to [0, 1).
fn hash(mut x: u32) -> f32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

/// Which brick a texel is in, and its distance to the nearest joint centre line (texels).
fn brick_at(x: u32, y: u32) -> (u32, f32) {
    let course_h = (H / COURSES) as f32;
    let brick_w = (W / BRICKS) as f32;
    let course = y / (H / COURSES);
    let shift = if course % 2 == 1 { 0.5 * brick_w } else { 0.0 };
    let fx = (x as f32 + 0.5 + shift).rem_euclid(W as f32);
    let column = (fx / brick_w) as u32 % BRICKS;
    let dx = {
        let r = fx.rem_euclid(brick_w);
        r.min(brick_w - r)
    };
    let dy = {
        let r = (y as f32 + 0.5).rem_euclid(course_h);
        r.min(course_h - r)
    };
    (course * BRICKS + column, dx.min(dy))
}

fn main() {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "examples".into()));
    let mut albedo = image::RgbImage::new(W, H);
    let mut rough = image::GrayImage::new(W, H);
    let mut height = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::new(W, H);
    for y in 0..H {
        for x in 0..W {
            let (brick, d) = brick_at(x, y);
            let grain = hash(x * 7919 + y * 104_729);
            // 0 in the joint, 1 on the face, a smoothstep across the bevel.
            let t = ((d - 0.5 * JOINT) / BEVEL).clamp(0.0, 1.0);
            let face = t * t * (3.0 - 2.0 * t);
            let shade = 0.75 + 0.35 * hash(brick * 31 + 7);
            let brick_rgb =
                [0.55 * shade, 0.20 * shade, 0.13 * shade].map(|c| c * (0.9 + 0.2 * grain));
            let mortar = 0.55 + 0.1 * grain;
            let m = if d < 0.5 * JOINT { 0.0 } else { face.max(0.35) };
            let rgb: [f32; 3] = std::array::from_fn(|k| mortar + m * (brick_rgb[k] - mortar));
            let srgb = rgb.map(|c| {
                let c = c.clamp(0.0, 1.0);
                let s = if c <= 0.003_130_8 {
                    12.92 * c
                } else {
                    1.055 * c.powf(1.0 / 2.4) - 0.055
                };
                (s * 255.0).round() as u8
            });
            albedo.put_pixel(x, y, image::Rgb(srgb));
            let alpha = if d < 0.5 * JOINT {
                0.9
            } else {
                0.35 + 0.15 * hash(brick * 13 + 3)
            };
            rough.put_pixel(x, y, image::Luma([(alpha * 255.0f32).round() as u8]));
            let pits = if hash(x * 31 + y * 17 + 5) > 0.97 {
                0.08
            } else {
                0.0
            };
            let h = (face - pits * face).clamp(0.0, 1.0);
            height.put_pixel(x, y, image::Luma([(h * 65535.0).round() as u16]));
        }
    }
    albedo
        .save(dir.join("bricks_albedo.png"))
        .expect("write bricks_albedo.png");
    rough
        .save(dir.join("bricks_roughness.png"))
        .expect("write bricks_roughness.png");
    height
        .save(dir.join("bricks_height.png"))
        .expect("write bricks_height.png");
    println!(
        "wrote {}/bricks_{{albedo,roughness,height}}.png",
        dir.display()
    );
}
