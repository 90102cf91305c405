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
//! The HTTP side (axum over hyper, [`server`]) serves a fixed set of embedded assets and
//! JSON endpoints ([`routes`]; nothing from the disk but the library file and the `--scene`
//! file named at start), binds loopback by default, and puts every request through
//! [`guard`]: its own Host and Origin only, a per-session token and a JSON content type on
//! every state-changing request, bounded bodies within a deadline. Each slot's previews
//! carry a generation number: a request older than the newest one seen for its slot is
//! answered 409 without rendering, and a newer request cancels the render still running for
//! its slot (the raster pipeline's cancel flag), which stops within a batch of 64 pixels per
//! thread and is answered 409.
//!
//! ```no_run
//! lustre_editor::serve(lustre_editor::EditorOptions::default()).unwrap();
//! ```

pub mod apply;
pub mod guard;
pub mod lab;
pub mod library;
pub mod params;
pub mod render;
pub mod routes;
pub mod scenes;
pub mod server;
pub mod spectrum;
pub mod strict_json;
pub mod textures;

use anyhow::Context as _;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub use server::Limits;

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

/// What a [`RenderHook`] is told about a preview about to be rendered.
pub struct RenderProbe<'a> {
    pub slot: u32,
    pub view: &'a str,
    pub generation: u64,
    /// The render's cancel flag, raised by a newer request for the same slot and view.
    pub cancel: &'a AtomicBool,
}

/// Called on the render's own thread after a preview is admitted and before it is
/// rendered: tests hold a render there to know it is running when they send the next
/// request (see `tests/server.rs`), instead of guessing with a sleep.
pub type RenderHook = Arc<dyn Fn(RenderProbe<'_>) + Send + Sync>;

/// What [`start_with`] takes besides the options: the transport's limits and a render hook.
#[derive(Clone, Default)]
pub struct Tuning {
    pub limits: Limits,
    pub render_hook: Option<RenderHook>,
}

/// A running editor (for tests and embedding): its address, its token and a way to stop it.
pub struct RunningEditor {
    server: server::Server,
    token: String,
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

    /// The server's random token (made at start), which every state-changing request must carry in
    /// `X-Lustre-Token` (the page has it in its HTML).
    pub fn token(&self) -> &str {
        &self.token
    }

    /// Stop accepting, close the open connections, and join the server's thread.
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

/// Start the editor with the default limits and return at once.
pub fn start(opts: EditorOptions) -> anyhow::Result<RunningEditor> {
    start_with(opts, Tuning::default())
}

/// Start the editor with these limits (and, for tests, a render hook) and return at once.
pub fn start_with(opts: EditorOptions, tuning: Tuning) -> anyhow::Result<RunningEditor> {
    if !opts.bind.is_loopback() {
        eprintln!(
            "warning: the editor is bound to {}, reachable from other machines. Anyone who \
             can open its page can change the library; requests from other web sites are \
             refused (session token, Origin, Host and Content-Type checks).",
            opts.bind
        );
    }
    if let Some(lib) = &opts.library {
        if lib.is_dir() {
            anyhow::bail!("library {} is a folder, not a TOML file", lib.display());
        }
    }
    let scenes = scenes::Scenes::new(opts.scene.as_deref())?;
    let token = guard::new_token().context("cannot make the session token")?;
    // Bind first: the guard needs the real port when 0 was asked for.
    let addr = SocketAddr::new(opts.bind, opts.port);
    let listener =
        std::net::TcpListener::bind(addr).with_context(|| format!("cannot listen on {addr}"))?;
    let bound = listener.local_addr()?;
    let guard = Arc::new(guard::Guard {
        bind: opts.bind,
        port: bound.port(),
        token: token.clone(),
        max_body: MAX_BODY,
        body_deadline: tuning.limits.body_deadline,
    });
    let state = Arc::new(routes::State::new(
        opts.library.clone(),
        token.clone(),
        tuning.render_hook,
        scenes,
    ));
    let server = server::Server::start(listener, tuning.limits, routes::router(state, guard))
        .with_context(|| format!("cannot serve on {bound}"))?;
    Ok(RunningEditor { server, token })
}
