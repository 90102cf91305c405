//! # lustre-editor
//!
//! The material editor: a small local web server and one page (HTML + plain JS + CSS,
//! embedded in the binary) with sample slots, a parameter panel generated from each model's
//! parameter list, a live preview rendered by `lustre-raster`, the polar lobe and albedo, a
//! TOML material library and "apply to scene".
//!
//! Key design decision: **the server owns no rendering or file-format logic and trusts no
//! input.** Every preview is a tiny `Scene` handed to the same raster pipeline the CLI uses;
//! every parameter is checked by the model's own `ParamInfo` list; the library is written in
//! the scene files' `[[material]]` syntax and scenes are loaded by `lustre_scene::load_str`.
//! The HTTP side serves a fixed set of embedded assets and JSON endpoints (nothing from the
//! disk but the library file and the `--scene` file named at start), binds loopback by
//! default, bounds request bodies and preview sizes, and runs a pool of workers so one slow
//! render never blocks the page. Each slot's previews carry a generation number: a request
//! older than the newest one seen for its slot is answered 409 without rendering, and a
//! newer request cancels the render still running for its slot (the raster pipeline's
//! cancel flag), which stops within a batch of 64 pixels per thread and is answered 409.
//!
//! ```no_run
//! lustre_editor::serve(lustre_editor::EditorOptions::default()).unwrap();
//! ```

pub mod apply;
pub mod http;
pub mod library;
pub mod params;
pub mod render;
pub mod scenes;

use anyhow::Context as _;
use params::BadRequest;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How to start the editor.
#[derive(Clone, Debug)]
pub struct EditorOptions {
    /// The material library file (TOML, `[[material]]` tables). The only file the editor
    /// reads or writes; without it, saving is refused.
    pub library: Option<PathBuf>,
    /// TCP port; 0 picks a free one.
    pub port: u16,
    /// Address to bind; loopback unless the user asks otherwise.
    pub bind: IpAddr,
    /// A scene file whose objects can be sample shapes and receive a material ("apply to
    /// scene"), besides the built-in examples. Read once at start.
    pub scene: Option<PathBuf>,
}

impl Default for EditorOptions {
    fn default() -> Self {
        EditorOptions {
            library: None,
            port: 7878,
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            scene: None,
        }
    }
}

/// Largest request body accepted, bytes (a library of 256 materials is far below this).
pub const MAX_BODY: usize = 1 << 20;

/// The embedded page.
const INDEX_HTML: &str = include_str!("../assets/index.html");
const EDITOR_JS: &str = include_str!("../assets/editor.js");
const EDITOR_CSS: &str = include_str!("../assets/editor.css");

/// A running editor (for tests and embedding): its address and a way to stop it.
pub struct RunningEditor {
    server: http::Server,
}

impl RunningEditor {
    /// The bound address (the real port when 0 was asked for).
    pub fn addr(&self) -> SocketAddr {
        self.server.addr
    }

    /// `http://ADDR/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.server.addr)
    }

    /// Stop accepting, finish the requests already taken, and join the threads.
    pub fn shutdown(mut self) {
        self.server.shutdown();
    }

    /// Block until the server stops (it does not stop by itself).
    pub fn wait(mut self) {
        self.server.wait();
    }
}

/// Start the editor and block, printing `Lustre editor at http://ADDR/` on stdout.
pub fn serve(opts: EditorOptions) -> anyhow::Result<()> {
    let running = start(opts)?;
    println!("Lustre editor at {}", running.url());
    running.wait();
    Ok(())
}

/// Start the editor on a pool of worker threads and return at once.
pub fn start(opts: EditorOptions) -> anyhow::Result<RunningEditor> {
    if !opts.bind.is_loopback() {
        eprintln!(
            "warning: the editor is bound to {}, reachable from other machines; it has no authentication",
            opts.bind
        );
    }
    if let Some(lib) = &opts.library {
        if lib.is_dir() {
            anyhow::bail!("library {} is a folder, not a TOML file", lib.display());
        }
    }
    let scenes = scenes::Scenes::new(opts.scene.as_deref())?;
    let addr = SocketAddr::new(opts.bind, opts.port);
    // Renders run on rayon's pool; these threads mostly wait on sockets. Enough of them
    // that a few idle browser connections and a slow scene render leave room for previews.
    let workers = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2)
        .clamp(2, 8)
        * 4;
    let state = Arc::new(State {
        library: opts.library.clone(),
        loopback: opts.bind.is_loopback(),
        port: std::sync::atomic::AtomicU16::new(opts.port),
        generations: Mutex::new(HashMap::new()),
        library_lock: Mutex::new(()),
        scenes,
    });
    let st = state.clone();
    let server = http::Server::start(addr, workers, MAX_BODY, move |req| handle(&st, req))
        .with_context(|| format!("cannot listen on {addr}"))?;
    state
        .port
        .store(server.addr.port(), std::sync::atomic::Ordering::SeqCst);
    Ok(RunningEditor { server })
}

struct State {
    library: Option<PathBuf>,
    loopback: bool,
    port: std::sync::atomic::AtomicU16,
    /// Per (slot, view): the newest generation seen, and the render running for it.
    generations: Mutex<HashMap<(u32, String), SlotRenders>>,
    /// Serialises library writes.
    library_lock: Mutex<()>,
    /// The built-in examples and the scene file given at start.
    scenes: scenes::Scenes,
}

#[derive(Default)]
struct SlotRenders {
    latest: u64,
    /// The newest admitted render still running: its generation and its cancel flag.
    running: Option<(u64, Arc<AtomicBool>)>,
}

impl State {
    fn slots(&self) -> std::sync::MutexGuard<'_, HashMap<(u32, String), SlotRenders>> {
        let mut g = self.generations.lock().unwrap_or_else(|e| e.into_inner());
        // Bounded: a client inventing slot numbers cannot grow it without end (forgetting
        // only means an old request may be rendered once more, or not cancelled).
        if g.len() > 4096 {
            g.clear();
        }
        g
    }

    /// Record a request's generation; false when a newer one was already seen.
    fn admit(&self, slot: u32, view: &str, generation: u64) -> bool {
        let mut g = self.slots();
        let s = g.entry((slot, view.to_string())).or_default();
        if generation < s.latest {
            return false;
        }
        s.latest = generation;
        true
    }

    /// Admit a render: None when a newer request was already seen; else raise the cancel
    /// flag of the older render still running for this slot and view, and return the new
    /// render's own flag.
    fn begin_render(&self, slot: u32, view: &str, generation: u64) -> Option<Arc<AtomicBool>> {
        let mut g = self.slots();
        let s = g.entry((slot, view.to_string())).or_default();
        if generation < s.latest {
            return None;
        }
        s.latest = generation;
        let flag = Arc::new(AtomicBool::new(false));
        if let Some((older, cancel)) = s.running.replace((generation, flag.clone())) {
            if older < generation {
                cancel.store(true, Ordering::Relaxed);
            }
        }
        Some(flag)
    }

    /// The render with this flag is over: forget it unless a newer one took its place.
    fn end_render(&self, slot: u32, view: &str, flag: &Arc<AtomicBool>) {
        let mut g = self.slots();
        if let Some(s) = g.get_mut(&(slot, view.to_string())) {
            if s.running
                .as_ref()
                .is_some_and(|(_, f)| Arc::ptr_eq(f, flag))
            {
                s.running = None;
            }
        }
    }

    fn is_latest(&self, slot: u32, view: &str, generation: u64) -> bool {
        let g = self.generations.lock().unwrap_or_else(|e| e.into_inner());
        g.get(&(slot, view.to_string()))
            .is_none_or(|s| s.latest <= generation)
    }
}

type Reply = http::Response;

fn json_reply(status: u16, v: &Value) -> Reply {
    Reply {
        status,
        content_type: "application/json",
        body: v.to_string().into_bytes(),
        headers: Vec::new(),
    }
}

fn error(status: u16, message: impl Into<String>) -> Reply {
    json_reply(status, &json!({ "error": message.into() }))
}

fn bad(e: BadRequest) -> Reply {
    json_reply(400, &e.to_json())
}

fn asset(content_type: &'static str, text: &'static str) -> Reply {
    Reply {
        status: 200,
        content_type,
        body: text.as_bytes().to_vec(),
        headers: Vec::new(),
    }
}

fn png_reply(body: Vec<u8>) -> Reply {
    Reply {
        status: 200,
        content_type: "image/png",
        body,
        headers: Vec::new(),
    }
}

/// `LUSTRE_EDITOR_LOG=1` logs every request and its status on stderr.
fn log_requests() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("LUSTRE_EDITOR_LOG").is_some_and(|v| v != "0"))
}

fn handle(state: &State, req: &http::Request) -> Reply {
    let t0 = Instant::now();
    let mut reply = match check_origin(state, req) {
        Err(r) => r,
        Ok(()) => route(state, &req.method, &req.target, &req.body),
    };
    reply.headers.push(("Cache-Control", "no-store".into()));
    reply
        .headers
        .push(("X-Content-Type-Options", "nosniff".into()));
    reply.headers.push((
        "Content-Security-Policy",
        "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'"
            .into(),
    ));
    if log_requests() {
        eprintln!(
            "editor: {} {} -> {} ({:.1} ms)",
            req.method,
            req.target,
            reply.status,
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
    reply
}

/// A loopback server answers only to its own names (which stops DNS-rebinding pages) and
/// refuses requests sent by pages of other origins.
fn check_origin(state: &State, req: &http::Request) -> Result<(), Reply> {
    if !state.loopback {
        return Ok(());
    }
    let ok_host = |h: &str| {
        let host = h.rsplit_once(':').map_or(h, |(a, p)| {
            if p.chars().all(|c| c.is_ascii_digit()) {
                a
            } else {
                h
            }
        });
        matches!(host, "127.0.0.1" | "localhost" | "[::1]")
    };
    if let Some(h) = req.header("Host") {
        if !ok_host(h) {
            return Err(error(403, "this editor answers only to localhost"));
        }
    }
    if let Some(o) = req.header("Origin") {
        let port = state.port.load(std::sync::atomic::Ordering::SeqCst);
        let rest = o.strip_prefix("http://").unwrap_or("");
        if o != "null" && !(ok_host(rest) && rest.ends_with(&format!(":{port}"))) {
            return Err(error(403, "cross-origin requests are refused"));
        }
    }
    Ok(())
}

fn route(state: &State, method: &str, url: &str, body: &[u8]) -> Reply {
    let path = url.split(['?', '#']).next().unwrap_or("");
    // Only these exact paths exist; anything else (`..`, `%2e%2e`, absolute paths,
    // absolute-form URLs) is not found. Nothing is ever read from the disk by path.
    let get = method == "GET" || method == "HEAD";
    let post = method == "POST";
    match path {
        "/" | "/index.html" if get => asset("text/html; charset=utf-8", INDEX_HTML),
        "/editor.js" if get => asset("text/javascript; charset=utf-8", EDITOR_JS),
        "/editor.css" if get => asset("text/css; charset=utf-8", EDITOR_CSS),
        "/api/models" if get => json_reply(200, &params::models_json()),
        "/api/scenes" if get => json_reply(200, &state.scenes.json()),
        "/api/meshes" if post => json_body(body).map_or_else(|r| r, |v| meshes(state, v)),
        "/api/library" if get => library_get(state),
        "/api/library" if post => json_body(body).map_or_else(|r| r, |v| library_post(state, v)),
        "/api/preview" if post => json_body(body).map_or_else(|r| r, |v| preview(state, v)),
        "/api/lobe" if post => json_body(body).map_or_else(|r| r, |v| lobe(state, v)),
        "/api/apply" if post => json_body(body).map_or_else(|r| r, |v| apply_scene(state, v)),
        "/" | "/index.html" | "/editor.js" | "/editor.css" | "/api/models" | "/api/scenes"
        | "/api/meshes" | "/api/library" | "/api/preview" | "/api/lobe" | "/api/apply" => {
            error(405, format!("{method} is not allowed on {path}"))
        }
        _ => error(404, "not found"),
    }
}

fn json_body(body: &[u8]) -> Result<Value, Reply> {
    serde_json::from_slice(body).map_err(|e| error(400, format!("bad JSON: {e}")))
}

fn parse<T: serde::de::DeserializeOwned>(v: Value) -> Result<T, Reply> {
    serde_json::from_value(v).map_err(|e| error(400, format!("bad request: {e}")))
}

fn superseded(generation: u64) -> Reply {
    json_reply(
        409,
        &json!({ "error": "superseded by a newer request for this slot", "generation": generation }),
    )
}

fn preview(state: &State, v: Value) -> Reply {
    let req: render::PreviewRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    let (stage, material) = match req.resolve(&state.scenes) {
        Ok(x) => x,
        Err(e) => return bad(e),
    };
    let Some(cancel) = state.begin_render(req.slot, &req.view, req.generation) else {
        return superseded(req.generation);
    };
    let t0 = Instant::now();
    let result = render::render(&stage, material, &cancel);
    state.end_render(req.slot, &req.view, &cancel);
    let render_ms = t0.elapsed().as_secs_f64() * 1e3;
    let film = match result {
        Ok(film) => film,
        Err(stopped) => {
            return json_reply(
                409,
                &json!({ "error": "cancelled by a newer request for this slot",
                         "generation": req.generation, "cancelled": true,
                         "tiles_done": stopped.tiles_done, "tiles": stopped.tiles,
                         "render_ms": render_ms }),
            )
        }
    };
    // Overtaken after the last tile: the flag may have come too late to stop it.
    if !state.is_latest(req.slot, &req.view, req.generation) {
        return superseded(req.generation);
    }
    let mut reply = png_reply(render::png(&film));
    let total_ms = t0.elapsed().as_secs_f64() * 1e3;
    reply
        .headers
        .push(("X-Render-Ms", format!("{render_ms:.2}")));
    reply
        .headers
        .push(("X-Server-Ms", format!("{total_ms:.2}")));
    reply
        .headers
        .push(("X-Generation", req.generation.to_string()));
    reply
}

fn lobe(state: &State, v: Value) -> Reply {
    let req: render::LobeRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    if !state.admit(req.slot, "lobe", req.generation) {
        return superseded(req.generation);
    }
    match render::lobe(&req) {
        Ok(v) => json_reply(200, &v),
        Err(e) => bad(e),
    }
}

fn library_get(state: &State) -> Reply {
    let Some(path) = &state.library else {
        return json_reply(
            200,
            &json!({ "path": null, "materials": [], "warnings": [],
                     "note": "no library file given: start the editor with a LIBRARY path to save" }),
        );
    };
    let _guard = state.library_lock.lock().unwrap_or_else(|e| e.into_inner());
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return error(500, format!("cannot read {}: {e}", path.display())),
    };
    match library::from_toml(&text) {
        Ok((materials, warnings)) => json_reply(
            200,
            &json!({ "path": path.display().to_string(), "materials": library::to_json(&materials),
                     "warnings": warnings, "toml": text }),
        ),
        Err(e) => error(
            422,
            format!("library {} is not valid TOML: {e}", path.display()),
        ),
    }
}

fn library_post(state: &State, v: Value) -> Reply {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Save {
        materials: Vec<library::LibMaterial>,
    }
    let req: Save = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    let Some(path) = &state.library else {
        return error(
            409,
            "no library file: start the editor as `lustre editor LIBRARY.toml` to save",
        );
    };
    let text = match library::to_toml(&req.materials) {
        Ok(t) => t,
        Err(e) => return bad(e),
    };
    let _guard = state.library_lock.lock().unwrap_or_else(|e| e.into_inner());
    match library::save(path, &text) {
        Ok(()) => json_reply(
            200,
            &json!({ "saved": req.materials.len(), "path": path.display().to_string(), "toml": text }),
        ),
        Err(e) => error(500, format!("cannot write {}: {e}", path.display())),
    }
}

fn meshes(state: &State, v: Value) -> Reply {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Meshes {
        scene: String,
    }
    let req: Meshes = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    match state.scenes.meshes_json(&req.scene) {
        Ok(v) => json_reply(200, &v),
        Err(e) => bad(e),
    }
}

fn apply_scene(state: &State, v: Value) -> Reply {
    let req: apply::ApplyRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    let t0 = Instant::now();
    match apply::render(&req, &state.scenes) {
        Ok((png, warnings)) => {
            let mut r = png_reply(png);
            r.headers.push((
                "X-Render-Ms",
                format!("{:.1}", t0.elapsed().as_secs_f64() * 1e3),
            ));
            let w: String = warnings
                .join(" | ")
                .chars()
                .filter(|c| c.is_ascii() && !c.is_ascii_control())
                .take(1000)
                .collect();
            r.headers.push(("X-Warnings", w));
            r
        }
        Err(e) => bad(e),
    }
}
