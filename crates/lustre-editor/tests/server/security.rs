//! The editor's defences, over real sockets on 127.0.0.1: foreign origins, `text/plain`
//! posts and requests without the session token are refused; slow clients neither block
//! the editor nor hold a connection past its deadline; the library is written without
//! following a planted link, keeping its mode, and through a link that is the library.

use super::{after_head, editor, get, page_head, post, raw, temp_path, tuned_editor};
use lustre_editor::{Limits, RunningEditor, Tuning};
use serde_json::json;
use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::time::{Duration, Instant};

/// A request with exactly these header lines (each ending in CRLF) and a JSON body.
fn post_with(ed: &RunningEditor, path: &str, headers: &str, body: &str) -> u16 {
    raw(
        ed,
        format!(
            "POST {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n{headers}Content-Length: {}\r\n\r\n{body}",
            ed.addr(),
            body.len()
        )
        .as_bytes(),
    )
    .status
}

const SAVE: &str = r#"{"materials": [{"name": "x", "model": "lambert"}]}"#;

fn library_editor(name: &str) -> (RunningEditor, std::path::PathBuf) {
    let path = temp_path(name);
    std::fs::write(&path, "# untouched\n").unwrap();
    (editor(Some(path.clone())), path)
}

#[test]
fn origin_null_is_refused() {
    let (ed, lib) = library_editor("origin-null");
    let token = format!(
        "X-Lustre-Token: {}\r\nContent-Type: application/json\r\n",
        ed.token()
    );
    // A sandboxed iframe or a file:// page sends `Origin: null`: refused even with the
    // token and the right content type.
    let h = format!("{token}Origin: null\r\n");
    assert_eq!(post_with(&ed, "/api/library", &h, SAVE), 403);
    let r = after_head(&ed, "GET", "/api/library", "Origin: null\r\n\r\n");
    assert_eq!(r.status, 403);
    // Other origins, including this machine on another port or scheme.
    for origin in [
        "http://evil.example".to_string(),
        format!("http://evil.example:{}", ed.addr().port()),
        "http://127.0.0.1".to_string(),
        format!("http://127.0.0.1:{}", ed.addr().port() ^ 1),
        format!("https://127.0.0.1:{}", ed.addr().port()),
        format!("http://{}/", ed.addr()),
        format!("http://user@{}", ed.addr()),
    ] {
        let h = format!("{token}Origin: {origin}\r\n");
        assert_eq!(post_with(&ed, "/api/library", &h, SAVE), 403, "{origin}");
    }
    assert_eq!(std::fs::read_to_string(&lib).unwrap(), "# untouched\n");
    // The editor's own origin, by either loopback name, is accepted.
    for origin in [
        format!("http://{}", ed.addr()),
        format!("http://localhost:{}", ed.addr().port()),
    ] {
        let h = format!("{token}Origin: {origin}\r\n");
        assert_eq!(post_with(&ed, "/api/library", &h, SAVE), 200, "{origin}");
    }
    ed.shutdown();
    let _ = std::fs::remove_dir_all(lib.parent().unwrap());
}

#[test]
fn a_cross_origin_text_plain_post_is_refused() {
    let (ed, lib) = library_editor("text-plain");
    // What a page elsewhere can send without a preflight: a text/plain body, no custom
    // header.
    let h = "Origin: http://evil.example\r\nContent-Type: text/plain\r\n";
    assert_eq!(post_with(&ed, "/api/library", h, SAVE), 403);
    // The same without an Origin (a browser always sends one with a POST): no token.
    assert_eq!(
        post_with(&ed, "/api/library", "Content-Type: text/plain\r\n", SAVE),
        403
    );
    // Even with the token, only JSON is taken.
    let token = format!("X-Lustre-Token: {}\r\n", ed.token());
    for ct in [
        "text/plain",
        "text/plain; charset=utf-8",
        "application/x-www-form-urlencoded",
        "multipart/form-data; boundary=x",
        "application/jsonx",
        "",
    ] {
        let h = if ct.is_empty() {
            token.clone()
        } else {
            format!("{token}Content-Type: {ct}\r\n")
        };
        assert_eq!(post_with(&ed, "/api/library", &h, SAVE), 415, "{ct:?}");
    }
    assert_eq!(std::fs::read_to_string(&lib).unwrap(), "# untouched\n");
    let h = format!("{token}Content-Type: application/json; charset=utf-8\r\n");
    assert_eq!(post_with(&ed, "/api/library", &h, SAVE), 200);
    ed.shutdown();
    let _ = std::fs::remove_dir_all(lib.parent().unwrap());
}

#[test]
fn a_missing_or_wrong_token_is_refused() {
    let (ed, lib) = library_editor("token");
    // The page carries the running editor's token.
    let page = String::from_utf8(get(&ed, "/").body).unwrap();
    assert!(
        page.contains(&format!(
            "<meta name=\"lustre-token\" content=\"{}\">",
            ed.token()
        )),
        "the page carries the token"
    );
    assert_eq!(ed.token().len(), 64);
    let other = editor(None);
    assert_ne!(ed.token(), other.token(), "each session has its own token");
    let json = "Content-Type: application/json\r\n";
    let mut wrong = ed.token().to_string();
    wrong.replace_range(..1, if wrong.starts_with('0') { "1" } else { "0" });
    let cases = [
        String::new(),
        "X-Lustre-Token: \r\n".to_string(),
        format!("X-Lustre-Token: {wrong}\r\n"),
        format!("X-Lustre-Token: {}\r\n", &ed.token()[..32]),
        format!("X-Lustre-Token: {}0\r\n", ed.token()),
        format!("X-Lustre-Token: {}\r\n", other.token()),
    ];
    let bodies = [
        ("/api/library", SAVE.to_string()),
        (
            "/api/preview",
            json!({ "model": "lambert", "size": 16 }).to_string(),
        ),
        ("/api/lobe", json!({ "model": "lambert" }).to_string()),
        (
            "/api/albedo",
            json!({ "model": "lambert", "steps": 2 }).to_string(),
        ),
        (
            "/api/slice",
            json!({ "model": "lambert", "resolution": 8 }).to_string(),
        ),
        ("/api/lobe3d", json!({ "model": "lambert" }).to_string()),
        (
            "/api/apply",
            json!({ "scene": "default", "object": "teapot", "size": 16,
                               "material": { "name": "m", "model": "lambert" } })
            .to_string(),
        ),
        ("/api/meshes", json!({ "scene": "default" }).to_string()),
    ];
    for (path, body) in &bodies {
        for case in &cases {
            let status = post_with(&ed, path, &format!("{json}{case}"), body);
            assert_eq!(status, 403, "{path} with {case:?}");
        }
        // Given twice, even right, it is refused as malformed.
        let twice = format!(
            "{json}X-Lustre-Token: {0}\r\nX-Lustre-Token: {0}\r\n",
            ed.token()
        );
        assert_eq!(
            post_with(&ed, path, &twice, body),
            400,
            "{path} token twice"
        );
        let right = format!("{json}X-Lustre-Token: {}\r\n", ed.token());
        assert_eq!(post_with(&ed, path, &right, body), 200, "{path}");
    }
    // Other state-changing methods need the token too.
    for method in ["PUT", "DELETE", "PATCH"] {
        let r = raw(
            &ed,
            format!(
                "{method} /api/library HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: 2\r\n\r\n{{}}",
                ed.addr()
            )
            .as_bytes(),
        );
        assert_eq!(r.status, 403, "{method}");
    }
    // The file holds what the one accepted save wrote.
    assert!(std::fs::read_to_string(&lib)
        .unwrap()
        .contains("name = \"x\""));
    other.shutdown();
    ed.shutdown();
    let _ = std::fs::remove_dir_all(lib.parent().unwrap());
}

#[test]
fn foreign_host_names_are_refused() {
    let ed = editor(None);
    let port = ed.addr().port();
    let host = |h: &str| {
        raw(
            &ed,
            format!("GET /api/models HTTP/1.1\r\nHost: {h}\r\nConnection: close\r\n\r\n")
                .as_bytes(),
        )
        .status
    };
    // A DNS-rebinding page sends its own name.
    assert_eq!(host(&format!("evil.example:{port}")), 403);
    assert_eq!(host(&format!("localhost.evil.example:{port}")), 403);
    assert_eq!(host(&format!("127.0.0.1.nip.io:{port}")), 403);
    assert_eq!(host(&format!("192.168.1.20:{port}")), 403);
    assert_eq!(host(&format!("127.0.0.1:{}", port ^ 1)), 403);
    assert_eq!(host("127.0.0.1:x"), 403);
    assert_eq!(host(&format!("localhost:{port}")), 200);
    assert_eq!(host(&format!("127.0.0.1:{port}")), 200);
    // No Host at all.
    let r = raw(&ed, b"GET /api/models HTTP/1.0\r\n\r\n");
    assert_eq!(r.status, 400);
    ed.shutdown();
}

#[test]
fn duplicate_json_keys_are_refused() {
    let ed = editor(None);
    let token = format!(
        "X-Lustre-Token: {}\r\nContent-Type: application/json\r\n",
        ed.token()
    );
    for body in [
        r#"{"model": "lambert", "model": "phong"}"#,
        r#"{"model": "phong", "params": {"ks": 0.1, "ks": 0.9}}"#,
        r#"{"model": "lambert", "shape": {"scene": "default", "object": "teapot", "object": "x"}}"#,
    ] {
        let r = raw(
            &ed,
            format!(
                "POST /api/preview HTTP/1.1\r\nHost: {}\r\n{token}Content-Length: {}\r\n\r\n{body}",
                ed.addr(),
                body.len()
            )
            .as_bytes(),
        );
        assert_eq!(r.status, 400, "{body}");
        assert!(
            r.json()["error"]
                .as_str()
                .unwrap()
                .contains("appears twice"),
            "{body}"
        );
    }
    ed.shutdown();
}

/// A connection that sends `head` then `trickle`, one byte at a time, a byte every
/// `every`, until the server closes it or everything is sent.
struct Trickler {
    stream: TcpStream,
    rest: Vec<u8>,
    every: Duration,
}

#[derive(Debug, PartialEq)]
enum Ended {
    /// The server closed the connection (or answered: the text of its status line).
    Closed(Option<String>),
    /// Everything was sent and the connection was still open.
    StillOpen,
}

impl Trickler {
    fn open(ed: &RunningEditor, head: &[u8], trickle: &[u8], every: Duration) -> Trickler {
        let mut stream = TcpStream::connect(ed.addr()).unwrap();
        stream.write_all(head).unwrap();
        Trickler {
            stream,
            rest: trickle.to_vec(),
            every,
        }
    }

    /// Whether the server has closed the connection; waits at most `every`.
    fn probe(&mut self) -> Option<Ended> {
        self.stream.set_read_timeout(Some(self.every)).unwrap();
        let mut buf = [0u8; 512];
        match self.stream.read(&mut buf) {
            Ok(0) => Some(Ended::Closed(None)),
            Ok(n) => {
                let text = String::from_utf8_lossy(&buf[..n]);
                Some(Ended::Closed(text.lines().next().map(str::to_string)))
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => None,
            Err(_) => Some(Ended::Closed(None)),
        }
    }

    /// Send one more byte; `Some` once the connection is over.
    fn step(&mut self) -> Option<Ended> {
        if let Some(end) = self.probe() {
            return Some(end);
        }
        if self.rest.is_empty() {
            return Some(Ended::StillOpen);
        }
        let byte = self.rest.remove(0);
        if self.stream.write_all(&[byte]).is_err() {
            return Some(Ended::Closed(None));
        }
        None
    }
}

fn limited_editor(limits: Limits) -> RunningEditor {
    tuned_editor(Tuning {
        limits,
        ..Tuning::default()
    })
}

/// Ten slow-loris connections (five trickling their headers, five their body) are all
/// still open when a normal request is answered: the editor answers beside them, not
/// after cutting them off.
#[test]
fn ten_slow_loris_connections_leave_the_editor_answering() {
    // Deadlines far beyond the test, so that the trickling connections stay open.
    let ed = limited_editor(Limits {
        head_deadline: Duration::from_secs(120),
        body_deadline: Duration::from_secs(120),
        ..Limits::default()
    });
    let body = json!({ "model": "lambert", "size": 16 }).to_string();
    let mut lorises: Vec<Trickler> = (0..10)
        .map(|i| {
            let every = Duration::from_millis(50);
            if i % 2 == 0 {
                let head = format!("GET /api/models HTTP/1.1\r\nHost: {}\r\n", ed.addr());
                Trickler::open(&ed, head.as_bytes(), &[b'X'; 10_000], every)
            } else {
                let head = format!(
                    "{}Content-Length: {}\r\n\r\n",
                    page_head(&ed, "POST", "/api/preview"),
                    body.len()
                );
                Trickler::open(&ed, head.as_bytes(), body.as_bytes(), every)
            }
        })
        .collect();
    // Each has sent a few bytes after its head.
    for _ in 0..3 {
        for l in &mut lorises {
            assert_eq!(l.step(), None);
        }
    }
    let t = Instant::now();
    let r = get(&ed, "/api/models");
    let answered = t.elapsed();
    assert_eq!(r.status, 200);
    let r = post(
        &ed,
        "/api/preview",
        &json!({ "model": "lambert", "size": 16 }),
    );
    assert_eq!(r.status, 200);
    eprintln!("answered beside ten slow clients in {answered:?}");
    for (i, l) in lorises.iter_mut().enumerate() {
        assert_eq!(l.step(), None, "slow connection {i} is still open");
    }
    ed.shutdown();
}

/// With short deadlines, connections that trickle a byte every 100 ms (each read well
/// within any per-read timeout) are cut off on the request's deadline, long before they
/// would have finished.
#[test]
fn a_trickling_client_is_cut_off_at_the_request_deadline() {
    let limits = Limits {
        head_deadline: Duration::from_millis(1500),
        body_deadline: Duration::from_millis(1500),
        ..Limits::default()
    };
    let ed = limited_editor(limits);
    let every = Duration::from_millis(100);
    // 600 bytes at 10 a second would take a minute.
    let header_filler =
        b"X-Filler: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n".repeat(10);
    let head_only = format!("GET / HTTP/1.1\r\nHost: {}\r\n", ed.addr());
    let body = format!(
        "{{\"model\": \"lambert\", \"pad\": \"{}\"}}",
        "a".repeat(600)
    );
    let body_head = format!(
        "{}Content-Length: {}\r\n\r\n",
        page_head(&ed, "POST", "/api/lobe"),
        body.len()
    );
    let mut slow_head = Trickler::open(&ed, head_only.as_bytes(), &header_filler, every);
    let mut slow_body = Trickler::open(&ed, body_head.as_bytes(), body.as_bytes(), every);
    // A client that keeps sending after its 413.
    let big = format!(
        "{}Content-Length: {}\r\n\r\n",
        page_head(&ed, "POST", "/api/library"),
        lustre_editor::MAX_BODY + 1
    );
    let mut after_413 = Trickler::open(&ed, big.as_bytes(), &[b' '; 600], every);
    let t = Instant::now();
    let mut ends = [None, None, None];
    // Bounded: at most 600 steps of 100 ms each, and every connection ends much sooner.
    for _ in 0..600 {
        for (end, t) in ends
            .iter_mut()
            .zip([&mut slow_head, &mut slow_body, &mut after_413])
        {
            if end.is_none() {
                *end = t.step();
            }
        }
        if ends.iter().all(Option::is_some) {
            break;
        }
    }
    let took = t.elapsed();
    eprintln!("trickling clients ended after {took:?}: {ends:?}");
    let [head_end, body_end, big_end] = ends;
    assert!(
        matches!(head_end, Some(Ended::Closed(_))),
        "slow head: {head_end:?}"
    );
    match body_end {
        Some(Ended::Closed(Some(line))) => assert!(line.contains(" 408"), "{line}"),
        other => panic!("slow body: {other:?}"),
    }
    match big_end {
        Some(Ended::Closed(Some(line))) => assert!(line.contains(" 413"), "{line}"),
        other => panic!("after 413: {other:?}"),
    }
    // The 413 client's answer came at once, and its connection closed: a further read
    // sees the end, never more waiting.
    let mut rest = Vec::new();
    after_413
        .stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let _ = after_413.stream.read_to_end(&mut rest);
    ed.shutdown();
}

#[cfg(unix)]
fn mode(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).unwrap().permissions().mode() & 0o7777
}

#[cfg(unix)]
fn set_mode(path: &Path, mode: u32) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).unwrap();
}

#[cfg(unix)]
#[test]
fn saving_keeps_the_library_mode() {
    let (ed, lib) = library_editor("mode");
    for m in [0o600, 0o640, 0o604] {
        set_mode(&lib, m);
        let r = post(&ed, "/api/library", &serde_json::from_str(SAVE).unwrap());
        assert_eq!(r.status, 200);
        assert_eq!(mode(&lib), m, "mode {m:o} kept");
        assert!(std::fs::read_to_string(&lib)
            .unwrap()
            .contains("name = \"x\""));
    }
    ed.shutdown();
    let _ = std::fs::remove_dir_all(lib.parent().unwrap());
}

#[cfg(unix)]
#[test]
fn a_symlinked_library_is_written_through() {
    let dir = temp_path("symlinked").parent().unwrap().to_path_buf();
    let real_dir = dir.join("real");
    std::fs::create_dir_all(&real_dir).unwrap();
    let real = real_dir.join("materials.toml");
    std::fs::write(&real, "# before\n").unwrap();
    set_mode(&real, 0o600);
    // A chain: lib.toml -> hop.toml -> real/materials.toml (relative links).
    let hop = dir.join("hop.toml");
    let lib = dir.join("lib.toml");
    let _ = std::fs::remove_file(&hop);
    let _ = std::fs::remove_file(&lib);
    std::os::unix::fs::symlink("real/materials.toml", &hop).unwrap();
    std::os::unix::fs::symlink("hop.toml", &lib).unwrap();
    let ed = editor(Some(lib.clone()));
    let r = post(&ed, "/api/library", &serde_json::from_str(SAVE).unwrap());
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    for link in [&lib, &hop] {
        assert!(
            std::fs::symlink_metadata(link)
                .unwrap()
                .file_type()
                .is_symlink(),
            "{} is still a link",
            link.display()
        );
    }
    assert!(std::fs::read_to_string(&real)
        .unwrap()
        .contains("name = \"x\""));
    assert_eq!(mode(&real), 0o600);
    // Nothing is left beside the target but the target.
    let names: Vec<_> = std::fs::read_dir(&real_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["materials.toml"]);
    ed.shutdown();
    let _ = std::fs::remove_dir_all(&dir);
}

/// The names the editor writes are the library (a link there is the user's and is written
/// through, above) and its temporary files. A link planted at a temporary name, pointing at
/// a file or at a name that does not exist, is never opened: the exclusive create skips it.
#[cfg(unix)]
#[test]
fn a_planted_symlink_at_every_name_the_editor_writes_is_harmless() {
    use lustre_editor::library::{create_new_in, save};
    let dir = temp_path("planted").parent().unwrap().to_path_buf();
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, "precious\n").unwrap();
    let absent = dir.join("absent.txt");
    let lib = dir.join("lib.toml");
    std::fs::write(&lib, "# library\n").unwrap();
    // Predictable temporary names, the kind a fixed-name scheme uses.
    let planted = [
        "lib.toml.tmp-lustre-editor",
        ".lib.toml.tmp",
        "lib.toml.tmp",
        "lib.toml~",
    ];
    for (i, name) in planted.iter().enumerate() {
        let to = if i % 2 == 0 { &victim } else { &absent };
        std::os::unix::fs::symlink(to, dir.join(name)).unwrap();
    }
    // Exclusive creation refuses every planted name, to a file or to nothing.
    for name in planted {
        let err = create_new_in(&dir, [name.to_string()]).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::AlreadyExists, "{name}");
    }
    // Given a planted name first, it takes the next free one.
    let (path, _file) =
        create_new_in(&dir, [planted[0].to_string(), "fresh.tmp".to_string()]).unwrap();
    assert_eq!(path, dir.join("fresh.tmp"));
    std::fs::remove_file(&path).unwrap();
    // A save through the server, and one directly.
    let ed = editor(Some(lib.clone()));
    let r = post(&ed, "/api/library", &serde_json::from_str(SAVE).unwrap());
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    ed.shutdown();
    save(&lib, "# saved again\n").unwrap();
    assert_eq!(std::fs::read_to_string(&lib).unwrap(), "# saved again\n");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious\n");
    assert!(!absent.exists(), "nothing created through a dangling link");
    for name in planted {
        let meta = std::fs::symlink_metadata(dir.join(name)).unwrap();
        assert!(meta.file_type().is_symlink(), "{name} untouched");
    }
    // And no temporary file is left behind.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<String> = planted.iter().map(|s| s.to_string()).collect();
    expected.extend(["lib.toml".to_string(), "victim.txt".to_string()]);
    expected.sort();
    assert_eq!(names, expected);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A library that is a link to something other than a regular file is refused, and that
/// thing is not written.
#[cfg(unix)]
#[test]
fn a_library_linked_to_a_device_is_refused() {
    let dir = temp_path("device").parent().unwrap().to_path_buf();
    let lib = dir.join("lib.toml");
    let _ = std::fs::remove_file(&lib);
    std::os::unix::fs::symlink("/dev/null", &lib).unwrap();
    let err = lustre_editor::library::save(&lib, "# x\n").unwrap_err();
    assert!(err.to_string().contains("not a regular file"), "{err}");
    assert!(std::fs::symlink_metadata(&lib)
        .unwrap()
        .file_type()
        .is_symlink());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Past the connection limit a new connection is closed at once; a place freed by a
/// connection that ends is taken by the next one.
#[test]
fn connections_past_the_limit_are_closed_at_once() {
    let ed = limited_editor(Limits {
        head_deadline: Duration::from_secs(120),
        max_connections: 3,
        ..Limits::default()
    });
    let partial = format!("GET /api/models HTTP/1.1\r\nHost: {}\r\n", ed.addr());
    let mut open: Vec<TcpStream> = (0..3)
        .map(|_| {
            let mut s = TcpStream::connect(ed.addr()).unwrap();
            s.write_all(partial.as_bytes()).unwrap();
            s
        })
        .collect();
    // The fourth is accepted after the three (the listen queue is first in, first out)
    // and closed without an answer.
    let mut fourth = TcpStream::connect(ed.addr()).unwrap();
    fourth
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let _ = fourth.write_all(partial.as_bytes());
    let mut buf = [0u8; 64];
    let n = fourth.read(&mut buf).unwrap_or(0);
    assert_eq!(n, 0, "closed: {:?}", String::from_utf8_lossy(&buf[..n]));
    // The three held ones are still open, and one of them completes its request.
    let mut first = open.remove(0);
    first.write_all(b"\r\n").unwrap();
    first
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let mut answer = Vec::new();
    let _ = first.read_to_end(&mut answer);
    assert!(
        answer.starts_with(b"HTTP/1.1 200"),
        "{:?}",
        &answer[..answer.len().min(64)]
    );
    // Its place is free again once its connection has ended (bounded wait).
    let mut answered = false;
    for _ in 0..300 {
        let mut s = TcpStream::connect(ed.addr()).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
        s.write_all(format!("{partial}Connection: close\r\n\r\n").as_bytes())
            .unwrap();
        let mut reply = Vec::new();
        let _ = s.read_to_end(&mut reply);
        if reply.starts_with(b"HTTP/1.1 200") {
            answered = true;
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(answered, "a freed place is taken again");
    drop(open);
    ed.shutdown();
}
