//! Tables of scene text that most test scenes write alike. Each comes without its closing
//! newline, so that `{camera}` on a line of its own in a scene's text stands for exactly the
//! table's lines and the line numbers that error tests check stay where they were.

/// A vector as scene text: `[x, y, z]`, each number with its decimal point (1.0), so that a
/// test can find and replace the line it writes.
pub fn vec3(v: [f64; 3]) -> String {
    format!("{v:?}")
}

/// A `[camera]` table: a perspective camera at `eye` looking at `look_at` with a vertical
/// field of view of `fov` degrees, `width` x `height` pixels, and no `up` line (the loader's
/// default).
pub fn camera(eye: [f64; 3], look_at: [f64; 3], fov: f64, width: u32, height: u32) -> String {
    let (eye, look_at) = (vec3(eye), vec3(look_at));
    format!("[camera]\neye = {eye}\nlook_at = {look_at}\nfov = {fov}\nwidth = {width}\nheight = {height}")
}

/// [`camera`] with the up direction `up`, written after `look_at`.
pub fn camera_up(
    eye: [f64; 3],
    look_at: [f64; 3],
    up: [f64; 3],
    fov: f64,
    width: u32,
    height: u32,
) -> String {
    let (eye, look_at, up) = (vec3(eye), vec3(look_at), vec3(up));
    format!("[camera]\neye = {eye}\nlook_at = {look_at}\nup = {up}\nfov = {fov}\nwidth = {width}\nheight = {height}")
}

/// A `[[light]]` table: the directional light "sun" travelling along `direction` with
/// intensity `intensity`.
pub fn sun(direction: [f64; 3], intensity: f64) -> String {
    let direction = vec3(direction);
    format!("[[light]]\nname = \"sun\"\ntype = \"directional\"\ndirection = {direction}\nintensity = {intensity}")
}
