//! Server tests over real sockets: what the editor refuses, that concurrent slider updates
//! end with the preview of the last value, that scene meshes serve as sample shapes; held
//! renders and their cancellation in `server/renders.rs`, the defences in
//! `server/security.rs`.

use lustre_editor::{start, start_with, EditorOptions, RunningEditor, Tuning};
use serde_json::{json, Value};
use std::io::{Read, Write};
use std::net::{IpAddr, Ipv4Addr, TcpStream};
use std::path::PathBuf;
use std::time::Duration;

#[path = "server/inputs.rs"]
mod inputs;
#[path = "server/renders.rs"]
mod renders;
#[path = "server/security.rs"]
mod security;

/// The options of an editor on a free local port with the given library and no scene.
fn local(library: Option<PathBuf>) -> EditorOptions {
    EditorOptions {
        library,
        port: 0,
        bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
        scene: None,
    }
}

fn editor(library: Option<PathBuf>) -> RunningEditor {
    start(local(library)).expect("the editor starts on a free port")
}

/// An editor on a free local port with no library and no scene, tuned by `tuning`.
fn tuned_editor(tuning: Tuning) -> RunningEditor {
    start_with(local(None), tuning).expect("the editor starts on a free port")
}

/// A JSON array of numbers as numbers.
fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

struct Resp {
    status: u16,
    headers: String,
    body: Vec<u8>,
}

impl Resp {
    fn json(&self) -> Value {
        serde_json::from_slice(&self.body)
            .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&self.body)))
    }
    fn header(&self, name: &str) -> Option<String> {
        self.headers.lines().find_map(|l| {
            let (k, v) = l.split_once(':')?;
            k.trim()
                .eq_ignore_ascii_case(name)
                .then(|| v.trim().to_string())
        })
    }
}

/// Send raw bytes (so malformed targets reach the server as written) and read the reply.
fn raw(ed: &RunningEditor, request: &[u8]) -> Resp {
    let mut s = TcpStream::connect(ed.addr()).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    // A server that refuses a request may answer and close before it has read all of it
    // (an oversized body): the rest of the write then fails, and the answer is still there
    // to read.
    if let Err(e) = s.write_all(request) {
        assert!(
            matches!(
                e.kind(),
                std::io::ErrorKind::BrokenPipe | std::io::ErrorKind::ConnectionReset
            ),
            "{e}"
        );
    }
    let mut buf = Vec::new();
    let _ = s.read_to_end(&mut buf);
    let split = buf
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no HTTP reply: {:?}", String::from_utf8_lossy(&buf)));
    let head = String::from_utf8_lossy(&buf[..split]).to_string();
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap();
    let mut body = buf[split + 4..].to_vec();
    let resp = Resp {
        status,
        headers: head,
        body: Vec::new(),
    };
    if let Some(n) = resp
        .header("Content-Length")
        .and_then(|n| n.parse::<usize>().ok())
    {
        body.truncate(n);
    }
    Resp { body, ..resp }
}

/// The head of a request as the page itself sends it: the editor's own Host, and for a
/// POST the session token and the JSON content type (no blank line yet).
fn page_head(ed: &RunningEditor, method: &str, path: &str) -> String {
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n",
        ed.addr()
    );
    if method != "GET" && method != "HEAD" {
        head.push_str(&format!(
            "X-Lustre-Token: {}\r\nContent-Type: application/json\r\n",
            ed.token()
        ));
    }
    head
}

/// The page's own request head for `method path` followed by `rest` (more headers, the
/// blank line, a body), sent as raw bytes.
fn after_head(ed: &RunningEditor, method: &str, path: &str, rest: &str) -> Resp {
    raw(
        ed,
        format!("{}{rest}", page_head(ed, method, path)).as_bytes(),
    )
}

fn get(ed: &RunningEditor, path: &str) -> Resp {
    after_head(ed, "GET", path, "\r\n")
}

fn post(ed: &RunningEditor, path: &str, body: &Value) -> Resp {
    let b = body.to_string();
    after_head(
        ed,
        "POST",
        path,
        &format!("Content-Length: {}\r\n\r\n{b}", b.len()),
    )
}

#[test]
fn serves_the_page_and_the_models_from_the_registry() {
    let ed = editor(None);
    let page = get(&ed, "/");
    assert_eq!(page.status, 200);
    assert!(String::from_utf8_lossy(&page.body).contains("Lustre Material Editor"));
    assert_eq!(get(&ed, "/editor.css").status, 200);
    // Every script the page names is served, as JavaScript.
    let html = String::from_utf8_lossy(&page.body).to_string();
    let scripts: Vec<&str> = html
        .split("<script src=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    assert_eq!(
        scripts,
        ["/slots.js", "/lab.js", "/inputs.js", "/editor.js"]
    );
    for path in scripts {
        let js = get(&ed, path);
        assert_eq!(js.status, 200, "{path}");
        assert_eq!(
            js.header("Content-Type").as_deref(),
            Some("text/javascript; charset=utf-8"),
            "{path}"
        );
    }
    let models = get(&ed, "/api/models").json();
    let list = models["models"].as_array().unwrap();
    // Every registered model but those that read a data file (`measured`), in order.
    let offered: Vec<_> = lustre_models::REGISTRY
        .iter()
        .filter(|info| !lustre_models::measured::needs_file(info))
        .collect();
    assert_eq!(offered.len() + 1, lustre_models::REGISTRY.len());
    assert_eq!(list.len(), offered.len());
    for (m, info) in list.iter().zip(offered) {
        assert_eq!(m["key"], info.key);
        assert_eq!(m["params"].as_array().unwrap().len(), info.params.len());
    }
    ed.shutdown();
}

#[test]
fn path_traversal_and_unknown_paths_are_refused() {
    let ed = editor(None);
    for path in [
        "/../Cargo.toml",
        "/%2e%2e/Cargo.toml",
        "/%2E%2E%2FCargo.toml",
        "/..%2f..%2fetc%2fpasswd",
        "/assets/../../Cargo.toml",
        "//etc/passwd",
        "/etc/passwd",
        "/C:/Windows/win.ini",
        "/editor.js/../../Cargo.toml",
        "/src/lib.rs",
        "/assets/index.html",
        "http://127.0.0.1/etc/passwd",
        "/index.html%00.png",
    ] {
        let r = get(&ed, path);
        assert_eq!(r.status, 404, "{path}");
        let text = String::from_utf8_lossy(&r.body);
        assert!(
            !text.contains("[workspace]") && !text.contains("root:"),
            "{path}"
        );
    }
    // Known paths with the wrong method.
    assert_eq!(post(&ed, "/editor.js", &json!({})).status, 405);
    assert_eq!(get(&ed, "/api/preview").status, 405);
    ed.shutdown();
}

#[test]
fn foreign_hosts_and_origins_are_refused() {
    let ed = editor(None);
    let r = raw(
        &ed,
        b"GET /api/models HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n",
    );
    assert_eq!(r.status, 403);
    let body = json!({ "model": "lambert", "size": 32 }).to_string();
    let rest = format!(
        "Origin: http://evil.example\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    let r = after_head(&ed, "POST", "/api/preview", &rest);
    assert_eq!(r.status, 403);
    ed.shutdown();
}

#[test]
fn oversized_requests_are_refused() {
    let ed = editor(None);
    // Declared too large: refused before the body is read.
    let rest = format!("Content-Length: {}\r\n\r\n", lustre_editor::MAX_BODY + 1);
    let r = after_head(&ed, "POST", "/api/preview", &rest);
    assert_eq!(r.status, 413);
    // A chunked body has no length to check first: refused (411), never read unbounded.
    let chunk = vec![b' '; 64 * 1024];
    let mut req = format!(
        "{}Transfer-Encoding: chunked\r\n\r\n",
        page_head(&ed, "POST", "/api/library")
    )
    .into_bytes();
    for _ in 0..(lustre_editor::MAX_BODY / chunk.len() + 2) {
        req.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
        req.extend_from_slice(&chunk);
        req.extend_from_slice(b"\r\n");
    }
    req.extend_from_slice(b"0\r\n\r\n");
    assert_eq!(raw(&ed, &req).status, 411);
    // A head without an end is cut off at 16 KiB.
    let mut req = page_head(&ed, "GET", "/").into_bytes();
    req.extend(
        std::iter::repeat_n(b"X-Filler: aaaaaaaaaaaaaaaaaaaaaaaa\r\n".to_vec(), 1000).flatten(),
    );
    assert_eq!(raw(&ed, &req).status, 431);
    // Bad JSON is a 400, not a crash; the server still answers afterwards.
    let r = after_head(
        &ed,
        "POST",
        "/api/preview",
        "Content-Length: 5\r\n\r\n{{{{{",
    );
    assert_eq!(r.status, 400);
    assert_eq!(get(&ed, "/api/models").status, 200);
    ed.shutdown();
}

#[test]
fn out_of_range_size_and_parameters_are_refused_with_the_range() {
    let ed = editor(None);
    for size in [0, 8, 513, 100_000] {
        let r = post(
            &ed,
            "/api/preview",
            &json!({ "model": "phong", "size": size }),
        );
        assert_eq!(r.status, 400, "size {size}");
        let j = r.json();
        assert_eq!(j["param"], "size");
        assert_eq!(j["min"], 16.0);
        assert_eq!(j["max"], 512.0);
        assert!(j["error"].as_str().unwrap().contains("[16, 512]"));
    }
    let r = post(
        &ed,
        "/api/preview",
        &json!({ "model": "phong", "size": 32, "params": { "ks": 1.5 } }),
    );
    assert_eq!(r.status, 400);
    let j = r.json();
    assert_eq!(j["param"], "ks");
    assert_eq!(
        (j["min"].as_f64(), j["max"].as_f64()),
        (Some(0.0), Some(1.0))
    );
    assert!(j["error"].as_str().unwrap().contains("[0, 1]"), "{j}");
    // NaN cannot be written in JSON; a colour channel out of range, an unknown model and an
    // unknown parameter are refused too.
    let r = post(
        &ed,
        "/api/preview",
        &json!({ "model": "lambert", "params": { "color": [0.5, 2.0, 0.5] } }),
    );
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["param"], "color");
    let r = post(&ed, "/api/preview", &json!({ "model": "no_such_model" }));
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("lambert"));
    let r = post(
        &ed,
        "/api/preview",
        &json!({ "model": "lambert", "params": { "shininess": 3 } }),
    );
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["param"], "shininess");
    let r = post(
        &ed,
        "/api/lobe",
        &json!({ "model": "phong", "params": { "n": -1 } }),
    );
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["param"], "n");
    ed.shutdown();
}

#[test]
fn preview_and_lobe_answer() {
    let ed = editor(None);
    for shape in ["sphere", "cube", "cylinder", "teapot"] {
        let r = post(
            &ed,
            "/api/preview",
            &json!({ "model": "phong", "shape": shape, "size": 64, "background": "checker",
                     "backlight": true, "shading": "gouraud", "convention": "radiometric" }),
        );
        assert_eq!(
            r.status,
            200,
            "{shape}: {}",
            String::from_utf8_lossy(&r.body)
        );
        assert_eq!(r.header("Content-Type").as_deref(), Some("image/png"));
        let img = image::load_from_memory(&r.body).unwrap();
        assert_eq!((img.width(), img.height()), (64, 64));
    }
    let j = post(
        &ed,
        "/api/lobe",
        &json!({ "model": "lambert", "theta_i_deg": 30 }),
    )
    .json();
    let f = j["f_r"].as_array().unwrap();
    assert_eq!(f.len(), j["theta_o_deg"].as_array().unwrap().len());
    // Lambert: f_r = C / pi everywhere, albedo = C.
    let c = 0.8 / std::f64::consts::PI;
    assert!(f.iter().all(|v| (v[0].as_f64().unwrap() - c).abs() < 1e-4));
    assert!((j["albedo"][0].as_f64().unwrap() - 0.8).abs() < 0.02, "{j}");
    ed.shutdown();
}

#[test]
fn the_example_scenes_lend_their_materials_to_the_library_panel() {
    let ed = editor(None);
    let r = get(&ed, "/api/examples");
    assert_eq!(r.status, 200);
    let j = r.json();
    let scenes = j["scenes"].as_array().unwrap();
    assert!(!scenes.is_empty(), "{j}");
    for s in scenes {
        let name = s["scene"].as_str().unwrap();
        assert!(lustre_scene::example(name).is_some(), "{name}");
        for m in s["materials"].as_array().unwrap() {
            // Every entry is a material the editor takes: it renders.
            let body = json!({ "model": m["model"], "params": m["params"], "size": 16 });
            let p = post(&ed, "/api/preview", &body);
            assert_eq!(
                p.status,
                200,
                "{name}/{}: {}",
                m["name"],
                String::from_utf8_lossy(&p.body)
            );
        }
    }
    ed.shutdown();
}

#[test]
fn albedo_and_slice_answer_from_the_analysis_library() {
    let ed = editor(None);
    let a = post(
        &ed,
        "/api/albedo",
        &json!({ "model": "lambert", "params": { "color": [0.3, 0.5, 0.7] }, "steps": 4 }),
    );
    assert_eq!(a.status, 200, "{}", String::from_utf8_lossy(&a.body));
    let a = a.json();
    assert_eq!(a["theta_deg"].as_array().unwrap().len(), 5);
    for rgb in a["albedo"].as_array().unwrap() {
        for (c, want) in rgb.as_array().unwrap().iter().zip([0.3, 0.5, 0.7]) {
            assert!((c.as_f64().unwrap() - want).abs() < 2e-3, "{a}");
        }
    }
    let s = post(
        &ed,
        "/api/slice",
        &json!({ "model": "cook_torrance", "resolution": 16 }),
    );
    assert_eq!(s.status, 200, "{}", String::from_utf8_lossy(&s.body));
    let s = s.json();
    assert_eq!(s["value"].as_array().unwrap().len(), 256);
    // A glossy lobe peaks at theta_h = 0: the slice's maximum is in its first column.
    let v: Vec<f64> = s["value"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect();
    let max = s["max"].as_f64().unwrap();
    let at = v.iter().position(|x| *x == max).unwrap();
    assert_eq!(at % 16, 0, "peak at cell {at}");
    // Bounds: a request for more work than the views need is refused with the range.
    let big = post(
        &ed,
        "/api/slice",
        &json!({ "model": "lambert", "resolution": 100000 }),
    );
    assert_eq!(big.status, 400);
    assert_eq!(big.json()["param"], "resolution");
    let big = post(
        &ed,
        "/api/albedo",
        &json!({ "model": "lambert", "steps": 46 }),
    );
    assert_eq!(big.status, 400);
    assert_eq!(big.json()["max"], 45.0);
    // A request older than the newest seen for its slot is refused unanswered.
    let newer = json!({ "model": "lambert", "steps": 2, "slot": 3, "generation": 10 });
    assert_eq!(post(&ed, "/api/albedo", &newer).status, 200);
    let older = json!({ "model": "lambert", "steps": 2, "slot": 3, "generation": 9 });
    assert_eq!(post(&ed, "/api/albedo", &older).status, 409);
    ed.shutdown();
}

fn preview_body(slot: u32, generation: u64, ks: f64) -> Value {
    json!({ "slot": slot, "generation": generation, "model": "phong", "size": 160,
            "params": { "ks": ks, "kd": 0.5, "n": 20 }, "shape": "teapot" })
}

#[test]
fn concurrent_slider_updates_end_with_the_last_value() {
    let ed = editor(None);
    let n = 24u64;
    let base = 1_000u64;
    let value = |i: u64| i as f64 / (n - 1) as f64 * 0.5;
    let results: Vec<(u64, Resp)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|i| {
                let ed = &ed;
                s.spawn(move || {
                    // Stagger a little so requests overlap the way a dragged slider does.
                    std::thread::sleep(Duration::from_millis(i * 3));
                    (
                        i,
                        post(ed, "/api/preview", &preview_body(7, base + i, value(i))),
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, r) in &results {
        assert!(
            r.status == 200 || r.status == 409,
            "request {i}: {}",
            r.status
        );
    }
    let (_, last) = results.iter().find(|(i, _)| *i == n - 1).unwrap();
    assert_eq!(last.status, 200, "the newest request is always rendered");
    assert_eq!(
        last.header("X-Generation"),
        Some((base + n - 1).to_string())
    );
    // Some older requests were superseded (dropped or refused), not all rendered and sent.
    let superseded = results.iter().filter(|(_, r)| r.status == 409).count();
    eprintln!("{superseded} of {n} superseded");
    // The shown image is exactly a render of the last value.
    let fresh = editor(None);
    let reference = post(&fresh, "/api/preview", &preview_body(7, 1, value(n - 1)));
    assert_eq!(reference.status, 200);
    let a = image::load_from_memory(&last.body).unwrap().to_rgb8();
    let b = image::load_from_memory(&reference.body).unwrap().to_rgb8();
    assert_eq!(a.as_raw(), b.as_raw());
    // And differs from a render of an earlier value (the test can tell them apart).
    let early = post(&fresh, "/api/preview", &preview_body(8, 1, value(0)));
    let c = image::load_from_memory(&early.body).unwrap().to_rgb8();
    assert_ne!(a.as_raw(), c.as_raw());
    // A request older than the newest one seen is refused without rendering.
    let stale = post(&ed, "/api/preview", &preview_body(7, base, 0.1));
    assert_eq!(stale.status, 409);
    fresh.shutdown();
    ed.shutdown();
}

fn temp_path(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("lustre-editor-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("library.toml")
}

#[test]
fn library_save_and_load_round_trip_in_scene_syntax() {
    let path = temp_path("roundtrip");
    let _ = std::fs::remove_file(&path);
    let ed = editor(Some(path.clone()));
    let empty = get(&ed, "/api/library").json();
    assert_eq!(empty["materials"], json!([]));
    let materials = json!([
        { "name": "red \"plastic\"", "model": "phong",
          "params": { "color": [0.7, 0.1, 0.05], "ks": 0.4, "n": 64.0, "normalized": true } },
        { "name": "gold", "model": "cook_torrance",
          "params": { "f0": [1.0, 0.76, 0.33], "alpha": 0.2, "fresnel": "schlick" } },
        { "name": "clay", "model": "lambert", "params": {} },
    ]);
    let r = post(&ed, "/api/library", &json!({ "materials": materials }));
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("[[material]]\nname = 'red \"plastic\"'\nmodel = \"phong\"\ncolor = [0.7, 0.1, 0.05]\nks = 0.4\n"), "{text}");
    let back = get(&ed, "/api/library").json();
    assert_eq!(back["materials"], materials, "{back}");
    // The file is a valid scene material list: the scene loader takes it with a camera and an object.
    let scene = format!(
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nwidth = 8\nheight = 8\n{text}\n[[object]]\nshape = \"sphere\"\nmaterial = \"gold\"\n"
    );
    let loaded = lustre_scene::load_str(&scene, "lib.toml", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}\n{scene}"));
    let names: Vec<&str> = loaded
        .scene
        .materials
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    for n in ["red \"plastic\"", "gold", "clay"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    // Invalid materials are refused, and the file is left as it was.
    let r = post(
        &ed,
        "/api/library",
        &json!({ "materials": [{ "name": "x", "model": "phong", "params": { "ks": 7 } }] }),
    );
    assert_eq!(r.status, 400);
    assert_eq!(r.json()["param"], "ks");
    let r = post(
        &ed,
        "/api/library",
        &json!({ "materials": [{ "name": "a", "model": "lambert" }, { "name": "a", "model": "lambert" }] }),
    );
    assert_eq!(r.status, 400);
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    ed.shutdown();
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}

#[test]
fn saving_without_a_library_file_is_refused() {
    let ed = editor(None);
    let r = post(&ed, "/api/library", &json!({ "materials": [] }));
    assert_eq!(r.status, 409);
    ed.shutdown();
}

#[test]
fn apply_renders_a_scene_with_the_material() {
    let ed = editor(None);
    let scenes = get(&ed, "/api/scenes").json();
    let default = scenes["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "default")
        .unwrap();
    assert!(default["objects"]
        .as_array()
        .unwrap()
        .iter()
        .any(|o| o == "teapot"));
    let apply = |params: Value| {
        post(
            &ed,
            "/api/apply",
            &json!({ "scene": "default", "object": "teapot", "size": 200,
                     "material": { "name": "m", "model": "lambert", "params": params } }),
        )
    };
    let red = apply(json!({ "color": [0.9, 0.05, 0.05] }));
    assert_eq!(red.status, 200, "{}", String::from_utf8_lossy(&red.body));
    let blue = apply(json!({ "color": [0.05, 0.05, 0.9] }));
    let (a, b) = (
        image::load_from_memory(&red.body).unwrap().to_rgb8(),
        image::load_from_memory(&blue.body).unwrap().to_rgb8(),
    );
    assert_eq!(a.width(), 200);
    let redder = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p[0] as i32 > q[0] as i32 + 40)
        .count();
    assert!(redder > 500, "the teapot changed colour ({redder} pixels)");
    // Unknown scene or object: 400 with what exists.
    let r = post(
        &ed,
        "/api/apply",
        &json!({ "scene": "default", "object": "nope",
                 "material": { "name": "m", "model": "lambert" } }),
    );
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("teapot"));
    // An OBJ group of the Cornell box.
    let r = post(
        &ed,
        "/api/apply",
        &json!({ "scene": "cornell_box", "object": "cornell_box/tall_block", "size": 64,
                 "material": { "name": "m", "model": "lambert" } }),
    );
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    ed.shutdown();
}

fn covered_columns(png: &[u8]) -> (u32, u32) {
    // Columns with any pixel brighter than the black background: the object's width.
    let img = image::load_from_memory(png).unwrap().to_rgb8();
    let cols = (0..img.width())
        .filter(|&x| (0..img.height()).any(|y| img.get_pixel(x, y).0.iter().any(|&c| c > 8)))
        .count() as u32;
    (cols, img.width())
}

#[test]
fn scene_meshes_are_sample_shapes() {
    let ed = editor(None);
    let meshes = post(&ed, "/api/meshes", &json!({ "scene": "cornell_box" }));
    assert_eq!(meshes.status, 200);
    let list = meshes.json()["meshes"].as_array().unwrap().clone();
    let block = list
        .iter()
        .find(|m| m["name"] == "cornell_box/tall_block")
        .unwrap_or_else(|| panic!("{list:?}"));
    assert_eq!(block["usable"], true);
    assert!(block["triangles"].as_u64().unwrap() >= 10);
    let preview = |shape: Value| {
        post(
            &ed,
            "/api/preview",
            &json!({ "model": "lambert", "size": 96, "shape": shape }),
        )
    };
    let sphere = preview(json!("sphere"));
    let tall = preview(json!({ "scene": "cornell_box", "object": "cornell_box/tall_block" }));
    assert_eq!(tall.status, 200, "{}", String::from_utf8_lossy(&tall.body));
    assert_ne!(sphere.body, tall.body, "the block is not the sphere");
    // Fitted to the framing: the block (in millimetres in its scene) fills a good part of
    // the 96 px preview, as the sphere does.
    let (cols, width) = covered_columns(&tall.body);
    assert!(
        cols > width / 4 && cols < width,
        "{cols} of {width} columns covered"
    );
    // The default scene's teapot is turned z-up already; a y-up scene's object is turned.
    let teapot = preview(json!({ "scene": "default", "object": "teapot" }));
    assert_eq!(teapot.status, 200);
    // Refused with what exists.
    let r = preview(json!({ "scene": "cornell_box", "object": "nope" }));
    assert_eq!(r.status, 400);
    assert!(r.json()["error"]
        .as_str()
        .unwrap()
        .contains("cornell_box/tall_block"));
    let r = preview(json!({ "scene": "no_such_scene", "object": "x" }));
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("cornell_box"));
    for bad in [
        json!("torus"),
        json!(3),
        json!({ "scene": "default" }),
        json!({ "scene": "default", "object": "teapot", "extra": 1 }),
    ] {
        let r = preview(bad.clone());
        assert_eq!(r.status, 400, "{bad}");
        assert!(
            r.json()["error"].as_str().unwrap().starts_with("shape"),
            "{bad}"
        );
    }
    let r = post(&ed, "/api/meshes", &json!({ "scene": "nope" }));
    assert_eq!(r.status, 400);
    ed.shutdown();
}

#[test]
fn a_scene_file_given_at_start_lends_its_meshes_and_takes_materials() {
    let dir = std::env::temp_dir().join(format!("lustre-editor-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("room.toml");
    std::fs::write(
        &path,
        "[camera]\neye = [0, -6, 2]\nlook_at = [0, 0, 0.5]\nup = [0, 0, 1]\nwidth = 64\nheight = 48\n\n\
         [[material]]\nname = \"grey\"\nmodel = \"lambert\"\n\n\
         [[light]]\ntype = \"directional\"\ndirection = [0.3, 1, -1]\n\n\
         [[object]]\nname = \"slab\"\nshape = \"box\"\nsize = [3, 0.4, 1]\nmaterial = \"grey\"\n",
    )
    .unwrap();
    let ed = start(EditorOptions {
        library: None,
        port: 0,
        bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
        scene: Some(path.clone()),
    })
    .unwrap();
    let name = path.display().to_string();
    let scenes = get(&ed, "/api/scenes").json();
    let mine = scenes["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name.as_str())
        .unwrap_or_else(|| panic!("{scenes}"));
    assert_eq!(mine["objects"], json!(["slab"]));
    let slab = post(
        &ed,
        "/api/preview",
        &json!({ "model": "lambert", "size": 64, "shape": { "scene": name, "object": "slab" } }),
    );
    assert_eq!(slab.status, 200, "{}", String::from_utf8_lossy(&slab.body));
    // A slab 3 wide, 1 high: fitted, it spans most of the width.
    let (cols, width) = covered_columns(&slab.body);
    assert!(cols > width / 2, "{cols} of {width}");
    let r = post(
        &ed,
        "/api/apply",
        &json!({ "scene": name, "object": "slab", "size": 64,
                 "material": { "name": "m", "model": "lambert", "params": { "color": [0.9, 0.1, 0.1] } } }),
    );
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    ed.shutdown();

    // A broken scene file is refused at start, with its name and line.
    std::fs::write(&path, "[camera]\neye = [0, 0\n").unwrap();
    let err = start(EditorOptions {
        library: None,
        port: 0,
        bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
        scene: Some(path.clone()),
    })
    .err()
    .expect("a broken scene file is refused");
    let msg = format!("{err:#}");
    // `PATH:LINE:COLUMN: [camera]: ...`
    let after = msg.split("room.toml:").nth(1).unwrap_or("");
    assert!(
        after.starts_with(|c: char| c.is_ascii_digit()) && msg.contains("[camera]"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
