//! The editor's endpoints: an axum router over a fixed set of paths (nothing is ever looked
//! up on the disk by path), with the checks of [`crate::guard`] in front of every one and
//! the same security headers on every answer. Handlers are plain functions of the state
//! and the request's JSON; they run on tokio's blocking pool, so a render never holds up
//! the transport.

use crate::guard::{self, Guard};
use crate::params::BadRequest;
use crate::{
    apply, lab, library, params, render, scenes, spectrum, textures, RenderHook, RenderProbe,
};
use axum::body::Bytes;
use axum::extract::State as Extract;
use axum::http::{header, HeaderName, HeaderValue, Method, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde_json::{json, Value};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The embedded page.
const INDEX_HTML: &str = include_str!("../assets/index.html");
const EDITOR_JS: &str = include_str!("../assets/editor.js");
const EDITOR_CSS: &str = include_str!("../assets/editor.css");
const SLOTS_JS: &str = include_str!("../assets/slots.js");
const LAB_JS: &str = include_str!("../assets/lab.js");
const INPUTS_JS: &str = include_str!("../assets/inputs.js");

/// Where the page's HTML takes the session token.
const TOKEN_SLOT: &str = "{{LUSTRE_TOKEN}}";

type Shared = Arc<State>;

/// Every path the editor answers, with its methods.
pub fn router(state: Shared, guard: Arc<Guard>) -> axum::Router {
    use axum::routing::post;
    let json = |f: fn(&State, Value) -> Reply| {
        move |Extract(st): Extract<Shared>, body: Bytes| json_route(st, body, f)
    };
    axum::Router::new()
        .route("/", get(index))
        .route("/index.html", get(index))
        .route(
            "/editor.js",
            get(|| async { asset("text/javascript; charset=utf-8", EDITOR_JS) }),
        )
        .route(
            "/slots.js",
            get(|| async { asset("text/javascript; charset=utf-8", SLOTS_JS) }),
        )
        .route(
            "/lab.js",
            get(|| async { asset("text/javascript; charset=utf-8", LAB_JS) }),
        )
        .route(
            "/inputs.js",
            get(|| async { asset("text/javascript; charset=utf-8", INPUTS_JS) }),
        )
        .route(
            "/editor.css",
            get(|| async { asset("text/css; charset=utf-8", EDITOR_CSS) }),
        )
        .route(
            "/api/models",
            get(|| blocking(|| json_reply(200, &params::models_json()))),
        )
        .route(
            "/api/scenes",
            get(|Extract(st): Extract<Shared>| async move { json_reply(200, &st.scenes.json()) }),
        )
        .route(
            "/api/examples",
            get(|| blocking(|| json_reply(200, &library::examples_json()))),
        )
        .route("/api/meshes", post(json(meshes)))
        .route("/api/spectrum", post(json(spectrum_route)))
        .route(
            "/api/textures",
            get(|Extract(st): Extract<Shared>| blocking(move || textures_get(&st))),
        )
        .route(
            "/api/library",
            get(|Extract(st): Extract<Shared>| blocking(move || library_get(&st)))
                .post(json(library_post)),
        )
        .route("/api/preview", post(json(preview)))
        .route("/api/lobe", post(json(lobe)))
        .route("/api/albedo", post(json(albedo)))
        .route("/api/slice", post(json(slice)))
        .route("/api/lobe3d", post(json(lobe3d)))
        .route("/api/apply", post(json(apply_scene)))
        .method_not_allowed_fallback(|method: Method, uri: Uri| async move {
            error(405, format!("{method} is not allowed on {}", uri.path()))
        })
        .fallback(|| async { error(404, "not found") })
        .layer(axum::middleware::from_fn_with_state(
            guard,
            guard::middleware,
        ))
        .layer(axum::middleware::from_fn(security_headers))
        .with_state(state)
}

/// What every answer carries, refusals included; with `LUSTRE_EDITOR_LOG=1`, a log line.
async fn security_headers(
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> Response {
    let t0 = Instant::now();
    let (method, uri) = (request.method().clone(), request.uri().clone());
    let mut response = next.run(request).await;
    let h = response.headers_mut();
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    // The page loads nothing from elsewhere and is never framed (no clickjacking).
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(
            "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; \
             script-src 'self'; frame-ancestors 'none'",
        ),
    );
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    if log_requests() {
        eprintln!(
            "editor: {method} {uri} -> {} ({:.1} ms)",
            response.status().as_u16(),
            t0.elapsed().as_secs_f64() * 1e3
        );
    }
    response
}

/// `LUSTRE_EDITOR_LOG=1` logs every request and its status on stderr.
fn log_requests() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("LUSTRE_EDITOR_LOG").is_some_and(|v| v != "0"))
}

/// The page, with this server's token in it (made at start, random).
async fn index(Extract(st): Extract<Shared>) -> Reply {
    Reply {
        status: 200,
        content_type: "text/html; charset=utf-8",
        body: INDEX_HTML.replace(TOKEN_SLOT, &st.token).into_bytes(),
        headers: Vec::new(),
    }
}

/// Parse the body (duplicate keys refused) and run `f` on the blocking pool.
async fn json_route(st: Shared, body: Bytes, f: fn(&State, Value) -> Reply) -> Reply {
    match crate::strict_json::parse(&body) {
        Ok(v) => blocking(move || f(&st, v)).await,
        Err(e) => error(400, format!("bad JSON: {e}")),
    }
}

/// Run `f` where it may block (render, read or write a file); a panic answers 500.
async fn blocking(f: impl FnOnce() -> Reply + Send + 'static) -> Reply {
    tokio::task::spawn_blocking(f)
        .await
        .unwrap_or_else(|_| error(500, "internal error"))
}

/// One answer of a handler.
pub struct Reply {
    pub status: u16,
    pub content_type: &'static str,
    pub body: Vec<u8>,
    pub headers: Vec<(&'static str, String)>,
}

impl IntoResponse for Reply {
    fn into_response(self) -> Response {
        let status = StatusCode::from_u16(self.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
        let mut r = (status, self.body).into_response();
        let h = r.headers_mut();
        h.insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static(self.content_type),
        );
        for (k, v) in self.headers {
            // Values come from the server itself; a value a header cannot carry is dropped.
            if let Ok(v) = HeaderValue::from_str(&v) {
                if let Ok(k) = HeaderName::from_bytes(k.as_bytes()) {
                    h.insert(k, v);
                }
            }
        }
        r
    }
}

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

/// The server's state shared by the handlers.
pub struct State {
    library: Option<PathBuf>,
    token: String,
    render_hook: Option<RenderHook>,
    /// Per (slot, view): the newest generation seen, and the render running for it.
    generations: Mutex<HashMap<(u32, String), SlotRenders>>,
    /// Serialises library writes.
    library_lock: Mutex<()>,
    /// The built-in examples and the scene file given at start.
    scenes: scenes::Scenes,
    /// Where texture images come from: the library's folder.
    textures: textures::TextureFolder,
}

impl State {
    pub fn new(
        library: Option<PathBuf>,
        token: String,
        render_hook: Option<RenderHook>,
        scenes: scenes::Scenes,
    ) -> State {
        State {
            textures: textures::TextureFolder::for_library(library.as_deref()),
            library,
            token,
            render_hook,
            generations: Mutex::new(HashMap::new()),
            library_lock: Mutex::new(()),
            scenes,
        }
    }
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
    let (stage, material) = match req.resolve_with(&state.scenes, &state.textures) {
        Ok(x) => x,
        Err(e) => return bad(e),
    };
    let Some(cancel) = state.begin_render(req.slot, &req.view, req.generation) else {
        return superseded(req.generation);
    };
    if let Some(hook) = &state.render_hook {
        hook(RenderProbe {
            slot: req.slot,
            view: &req.view,
            generation: req.generation,
            cancel: &cancel,
        });
    }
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
    let v = match at_centre(state, v) {
        Ok(v) => v,
        Err(e) => return bad(e),
    };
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

fn albedo(state: &State, v: Value) -> Reply {
    let v = match at_centre(state, v) {
        Ok(v) => v,
        Err(e) => return bad(e),
    };
    let req: lab::AlbedoRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    if !state.admit(req.slot, "albedo", req.generation) {
        return superseded(req.generation);
    }
    // A newer request for the same slot stops this one between two angles.
    let keep_going = || state.is_latest(req.slot, "albedo", req.generation);
    match lab::albedo(&req, &keep_going) {
        Ok(Some(v)) => json_reply(200, &v),
        Ok(None) => superseded(req.generation),
        Err(e) => bad(e),
    }
}

fn slice(state: &State, v: Value) -> Reply {
    let v = match at_centre(state, v) {
        Ok(v) => v,
        Err(e) => return bad(e),
    };
    let req: lab::SliceRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    if !state.admit(req.slot, "slice", req.generation) {
        return superseded(req.generation);
    }
    match lab::slice(&req) {
        Ok(v) => json_reply(200, &v),
        Err(e) => bad(e),
    }
}

fn lobe3d(state: &State, v: Value) -> Reply {
    let v = match at_centre(state, v) {
        Ok(v) => v,
        Err(e) => return bad(e),
    };
    let req: lab::Lobe3dRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    if !state.admit(req.slot, "lobe3d", req.generation) {
        return superseded(req.generation);
    }
    match lab::lobe3d(&req) {
        Ok(v) => json_reply(200, &v),
        Err(e) => bad(e),
    }
}

/// A reflectance view evaluates one point of the surface: each texture of the request's
/// `params` is replaced by its value at UV (0.5, 0.5), as the scene loader's listings do.
fn at_centre(state: &State, mut v: Value) -> Result<Value, BadRequest> {
    let model = v.get("model").and_then(Value::as_str).map(str::to_string);
    if let (Some(model), Some(Value::Object(p))) = (model, v.get("params")) {
        if textures::any_texture(p) {
            let flat = state.textures.at_centre(&model, p)?;
            v["params"] = Value::Object(flat);
        }
    }
    Ok(v)
}

fn spectrum_route(_state: &State, v: Value) -> Reply {
    let req: spectrum::SpectrumRequest = match parse(v) {
        Ok(r) => r,
        Err(r) => return r,
    };
    match spectrum::spectrum(&req) {
        Ok(v) => json_reply(200, &v),
        Err(e) => bad(e),
    }
}

/// `GET /api/textures`: the images a texture may name (the library folder's PNG and EXR).
fn textures_get(state: &State) -> Reply {
    json_reply(
        200,
        &json!({
            "folder": state.textures.dir().map(|d| d.display().to_string()),
            "images": state.textures.images(),
            "kinds": ["checker", "grid", "image"],
        }),
    )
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
    // A library that does not exist yet is empty; an existing one is read bounded (a
    // regular file of at most the scene-file cap).
    let text = if !path.exists() {
        String::new()
    } else {
        match lustre_core::io::read_text_bounded(path, lustre_core::io::MAX_SCENE_FILE_BYTES) {
            Ok(t) => t,
            Err(e) => return error(500, format!("cannot read {e}")),
        }
    };
    match library::from_toml_with(&text, &state.textures) {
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
    let text = match library::to_toml_with(&req.materials, &state.textures) {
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
    match apply::render_with(&req, &state.scenes, &state.textures) {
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
