//! Scenes that both renderers' tests render, as scene text: what a test varies is a field,
//! the rest is written here once.

use crate::text::{camera_up, sun};

/// A sphere of radius 0.8 resting on a 6 x 6 plane (the sphere's centre at z = 0.8), seen
/// from (0, -4, 2) toward (0, 0, 0.5) with z up, under a point light of intensity `key` at
/// (2, -3, 4) and, with `panel`, a 2 x 2 quad light of radiance 2 at z = 3.
#[derive(Clone, Debug)]
pub struct BallOnFloor<'a> {
    /// Top-level lines before the camera: background, ambient, an `[environment]` table.
    pub top: &'a str,
    pub width: u32,
    pub height: u32,
    /// The body of the `[render]` table.
    pub render: &'a str,
    /// The sphere's material after its name: the model and its parameters.
    pub ball: &'a str,
    /// The plane's material after its name.
    pub floor: &'a str,
    pub key: f32,
    pub panel: bool,
}

impl Default for BallOnFloor<'_> {
    fn default() -> Self {
        Self {
            top: "",
            width: 48,
            height: 36,
            render: "",
            ball: "model = \"lambert\"",
            floor: "model = \"lambert\"",
            key: 30.0,
            panel: false,
        }
    }
}

impl BallOnFloor<'_> {
    pub fn text(&self) -> String {
        let panel = if self.panel {
            "[[light]]\nname = \"panel\"\ntype = \"quad\"\ncorner = [-1, -1, 3]\n\
             edge_u = [2, 0, 0]\nedge_v = [0, 2, 0]\nradiance = 2\n"
        } else {
            ""
        };
        let camera = camera_up(
            [0.0, -4.0, 2.0],
            [0.0, 0.0, 0.5],
            [0.0, 0.0, 1.0],
            45.0,
            self.width,
            self.height,
        );
        format!(
            r#"
{top}
{camera}
[render]
{render}
[[material]]
name = "ball"
{ball}
[[material]]
name = "floor"
{floor}
[[light]]
name = "key"
type = "point"
position = [2, -3, 4]
intensity = {key}
{panel}
[[object]]
name = "ball"
shape = "sphere"
radius = 0.8
material = "ball"
transform = [{{ translate = [0, 0, 0.8] }}]
[[object]]
name = "floor"
shape = "plane"
size = [6, 6]
material = "floor"
"#,
            top = self.top,
            render = self.render,
            ball = self.ball,
            floor = self.floor,
            key = self.key,
        )
    }
}

/// A unit square (the `quad` shape, [-0.5, 0.5]^2 at z = 0, white Lambert under a light
/// along -z) under an orthographic camera `distance` away on +z, 4 world units high over 40
/// rows of 80 columns: 10 pixels per unit, the square on columns 35..45 and rows 15..25.
/// `render` is the body of the `[render]` table.
pub fn orthographic_square(distance: f32, render: &str) -> String {
    let sun = sun([0.0, 0.0, -1.0], 1.0);
    format!(
        r#"background = [0, 0, 0]
[camera]
eye = [0, 0, {distance}]
look_at = [0, 0, 0]
projection = "orthographic"
view_height = 4
width = 80
height = 40
near = 0.1
far = 1000
[render]
{render}
[[material]]
name = "white"
model = "lambert"
color = [0.8, 0.8, 0.8]
{sun}
[[object]]
name = "square"
shape = "quad"
material = "white"
"#
    )
}

/// Two unit spheres side by side (centres at x = -0.8 and 0.8, 0.6 up) on an 8 x 8 floor of
/// Lambertian albedo 0.5, seen from (0, 1.5, 5) toward (0, 0.5, 0) with y up.
#[derive(Clone, Debug)]
pub struct TwoSpheres<'a> {
    pub width: u32,
    pub height: u32,
    /// The body of the `[render]` table.
    pub render: &'a str,
    /// The left sphere's material after its name: the model and its parameters.
    pub left: &'a str,
    /// The right sphere's material after its name.
    pub right: &'a str,
    /// The `[[light]]` tables, whole.
    pub lights: &'a str,
}

impl TwoSpheres<'_> {
    pub fn text(&self) -> String {
        format!(
            r#"
[camera]
eye = [0, 1.5, 5]
look_at = [0, 0.5, 0]
width = {width}
height = {height}
[render]
{render}
[[material]]
name = "left"
{left}
[[material]]
name = "right"
{right}
[[material]]
name = "floor"
model = "lambert"
color = 0.5
{lights}
[[object]]
shape = "sphere"
material = "left"
transform = [{{ translate = [-0.8, 0.6, 0] }}]
[[object]]
shape = "sphere"
material = "right"
transform = [{{ translate = [0.8, 0.6, 0] }}]
[[object]]
shape = "plane"
size = 8
material = "floor"
"#,
            width = self.width,
            height = self.height,
            render = self.render,
            left = self.left,
            right = self.right,
            lights = self.lights,
        )
    }
}

/// A 400 x 400 plane (z = 0) stretching to the horizon, seen from 0.5 above it toward
/// (0, 20, 0.3) with z up and a 40 degree field of view, lit straight down by a directional
/// light of intensity 1 (classic convention): the scene where an unfiltered texture aliases
/// into moire. `color` is the floor's colour value (a texture table), `background` the
/// sky's colour.
pub fn checker_horizon(color: &str, background: [f32; 3], width: u32, height: u32) -> String {
    let [r, g, b] = background;
    let sun = sun([0.0, 0.0, -1.0], 1.0);
    let camera = camera_up(
        [0.0, 0.0, 0.5],
        [0.0, 20.0, 0.3],
        [0.0, 0.0, 1.0],
        40.0,
        width,
        height,
    );
    format!(
        r#"background = [{r}, {g}, {b}]
{camera}
far = 1000
[render]
convention = "classic"
[[material]]
name = "floor"
model = "lambert"
color = {color}
{sun}
[[object]]
name = "floor"
shape = "plane"
size = [400, 400]
material = "floor"
"#
    )
}

/// The white furnace: a unit sphere (`segments` around and pole to pole) of material "m",
/// whose body after its name is `material`, inside a constant environment of radiance 1,
/// seen through `camera` (a `[camera]` table); `render` is the body of the `[render]` table,
/// to which the radiometric convention and a path depth of 6 are added.
pub fn furnace_sphere(camera: &str, render: &str, material: &str, segments: [u32; 2]) -> String {
    let [around, down] = segments;
    format!(
        r#"
{camera}
[render]
{render}
convention = "radiometric"
max_depth = 6
[environment]
radiance = [1, 1, 1]
[[material]]
name = "m"
{material}
[[object]]
shape = "sphere"
radius = 1
segments = [{around}, {down}]
material = "m"
"#
    )
}
