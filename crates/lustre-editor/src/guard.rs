//! What every request passes before a handler sees it, whatever address the editor is
//! bound to.
//!
//! - **Host**: an IP address the editor listens on, or `localhost`, and the editor's port.
//!   A page that rebinds its own DNS name to this machine sends its name as the Host and is
//!   refused, so a web page elsewhere cannot read the editor's page (or its token) through
//!   DNS rebinding.
//! - **Origin**, when the browser sends one: exactly the editor's own (`http://` + an
//!   accepted host + the editor's port). `Origin: null` (a sandboxed iframe, a `file://`
//!   page) and every other origin are refused.
//! - **State-changing requests** (every method but GET and HEAD) need the session token
//!   (`X-Lustre-Token`, handed to the page inside its HTML) and `Content-Type:
//!   application/json`. A form or a `text/plain` `fetch` from another site sends neither;
//!   the custom header alone would make the browser ask first (a CORS preflight), which
//!   the editor never grants.
//! - **Bodies**: a `Content-Length` at most [`crate::MAX_BODY`] (413, then the connection
//!   is closed without reading it), no `Transfer-Encoding` (411), and the whole body
//!   within [`crate::server::Limits::body_deadline`] (408).
//!
//! Refusals are JSON `{"error": ...}` like every other error of the editor.

use axum::body::{Body, Bytes};
use axum::http::{header, HeaderMap, HeaderValue, Method, Request, StatusCode};
use axum::response::{IntoResponse, Response};
use std::net::IpAddr;
use std::time::Duration;

/// The request header that carries the session token.
pub const TOKEN_HEADER: &str = "x-lustre-token";

/// Who the editor answers to.
#[derive(Clone, Debug)]
pub struct Guard {
    /// The address it is bound to (unspecified: every address of the machine).
    pub bind: IpAddr,
    /// The port it listens on (the real one when 0 was asked for).
    pub port: u16,
    /// The running editor's token, 64 hex digits.
    pub token: String,
    pub max_body: usize,
    pub body_deadline: Duration,
}

/// A fresh random token: 32 bytes from the operating system, in hex.
pub fn new_token() -> std::io::Result<String> {
    let mut bytes = [0u8; 32];
    getrandom::fill(&mut bytes)
        .map_err(|e| std::io::Error::other(format!("no randomness: {e}")))?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// `{"error": message}` with a status.
pub fn refusal(status: StatusCode, message: &str) -> Response {
    let body = serde_json::json!({ "error": message }).to_string();
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

impl Guard {
    /// Split `HOST[:PORT]` (HOST an IPv6 literal in brackets, an IPv4 literal or a name);
    /// `None` when malformed.
    fn split_authority(authority: &str) -> Option<(&str, Option<u16>)> {
        let (host, port) = if let Some(rest) = authority.strip_prefix('[') {
            let (inside, after) = rest.split_once(']')?;
            let port = match after {
                "" => None,
                p => Some(p.strip_prefix(':')?),
            };
            (inside, port)
        } else {
            match authority.split_once(':') {
                Some((h, p)) => (h, Some(p)),
                None => (authority, None),
            }
        };
        let port = match port {
            None => None,
            Some(p) if !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()) => {
                Some(p.parse().ok()?)
            }
            Some(_) => return None,
        };
        Some((host, port))
    }

    /// Whether `host` (no port, IPv6 without brackets) names this editor: `localhost` or an
    /// IP address it listens on. DNS names other than `localhost` are never accepted.
    fn accepts_host(&self, host: &str) -> bool {
        if host.eq_ignore_ascii_case("localhost") {
            return true;
        }
        let Ok(ip) = host.parse::<IpAddr>() else {
            return false;
        };
        if self.bind.is_unspecified() {
            // Bound to every address: any literal address of the machine may reach it.
            true
        } else if self.bind.is_loopback() {
            ip.is_loopback()
        } else {
            ip == self.bind
        }
    }

    /// `HOST[:PORT]` is this editor: an accepted host and this port (80 when left out).
    fn accepts_authority(&self, authority: &str) -> bool {
        Self::split_authority(authority)
            .is_some_and(|(h, p)| self.accepts_host(h) && p.unwrap_or(80) == self.port)
    }

    /// Check the head of a request: Host, Origin, and for a state-changing request the
    /// token, the content type and the declared length.
    pub fn check_head(&self, method: &Method, headers: &HeaderMap) -> Result<(), Response> {
        let one = |name: header::HeaderName| -> Result<Option<&str>, Response> {
            let mut all = headers.get_all(&name).iter();
            match (all.next(), all.next()) {
                (None, _) => Ok(None),
                (Some(v), None) => v
                    .to_str()
                    .map(Some)
                    .map_err(|_| refusal(StatusCode::BAD_REQUEST, &format!("{name}: not ASCII"))),
                (Some(_), Some(_)) => Err(refusal(
                    StatusCode::BAD_REQUEST,
                    &format!("{name} given more than once"),
                )),
            }
        };
        match one(header::HOST)? {
            Some(host) if self.accepts_authority(host) => {}
            Some(_) => {
                return Err(refusal(
                    StatusCode::FORBIDDEN,
                    "this editor answers only to its own address (Host)",
                ))
            }
            None => return Err(refusal(StatusCode::BAD_REQUEST, "no Host header")),
        }
        if let Some(origin) = one(header::ORIGIN)? {
            let own = origin
                .strip_prefix("http://")
                .is_some_and(|authority| self.accepts_authority(authority));
            if !own {
                return Err(refusal(
                    StatusCode::FORBIDDEN,
                    "requests from other origins are refused",
                ));
            }
        }
        if method == Method::GET || method == Method::HEAD {
            return Ok(());
        }
        let token = one(header::HeaderName::from_static(TOKEN_HEADER))?;
        if !token.is_some_and(|t| same_secret(t.as_bytes(), self.token.as_bytes())) {
            return Err(refusal(
                StatusCode::FORBIDDEN,
                "missing or wrong X-Lustre-Token: reload the editor's page",
            ));
        }
        let json = one(header::CONTENT_TYPE)?.is_some_and(|ct| {
            ct.split(';')
                .next()
                .is_some_and(|essence| essence.trim().eq_ignore_ascii_case("application/json"))
        });
        if !json {
            return Err(refusal(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "send the body as Content-Type: application/json",
            ));
        }
        if headers.contains_key(header::TRANSFER_ENCODING) {
            return Err(refusal(
                StatusCode::LENGTH_REQUIRED,
                "send the body with a Content-Length (no Transfer-Encoding)",
            ));
        }
        if let Some(length) = one(header::CONTENT_LENGTH)? {
            let length: u64 = length
                .parse()
                .map_err(|_| refusal(StatusCode::BAD_REQUEST, "malformed Content-Length"))?;
            if length > self.max_body as u64 {
                return Err(too_large(self.max_body));
            }
        }
        Ok(())
    }

    /// Read the whole body within the deadline and the size limit.
    pub async fn read_body(&self, body: Body) -> Result<Bytes, Response> {
        match tokio::time::timeout(
            self.body_deadline,
            axum::body::to_bytes(body, self.max_body),
        )
        .await
        {
            Err(_) => Err(refusal(
                StatusCode::REQUEST_TIMEOUT,
                "request body not received in time",
            )),
            Ok(Err(e)) if is_length_limit(&e) => Err(too_large(self.max_body)),
            Ok(Err(_)) => Err(refusal(
                StatusCode::BAD_REQUEST,
                "request body shorter than its Content-Length",
            )),
            Ok(Ok(bytes)) => Ok(bytes),
        }
    }
}

fn too_large(max_body: usize) -> Response {
    let mut r = refusal(
        StatusCode::PAYLOAD_TOO_LARGE,
        &format!("request body over {max_body} bytes"),
    );
    r.headers_mut()
        .insert(header::CONNECTION, HeaderValue::from_static("close"));
    r
}

fn is_length_limit(e: &axum::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(s) = source {
        if s.is::<http_body_util::LengthLimitError>() {
            return true;
        }
        source = s.source();
    }
    false
}

/// Compare two secrets in time that does not depend on where they first differ.
fn same_secret(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Pass the request on: only after its head has been checked and its body read.
pub async fn middleware(
    axum::extract::State(guard): axum::extract::State<std::sync::Arc<Guard>>,
    request: Request<Body>,
    next: axum::middleware::Next,
) -> Response {
    if let Err(r) = guard.check_head(request.method(), request.headers()) {
        return r;
    }
    let (parts, body) = request.into_parts();
    let body = if parts.method == Method::GET || parts.method == Method::HEAD {
        Body::empty()
    } else {
        match guard.read_body(body).await {
            Ok(bytes) => Body::from(bytes),
            Err(r) => return r,
        }
    };
    next.run(Request::from_parts(parts, body)).await
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guard(bind: &str) -> Guard {
        Guard {
            bind: bind.parse().unwrap(),
            port: 7878,
            token: "t".repeat(64),
            max_body: 100,
            body_deadline: Duration::from_secs(1),
        }
    }

    fn status(g: &Guard, method: Method, lines: &[(&str, &str)]) -> u16 {
        let mut headers = HeaderMap::new();
        for (k, v) in lines {
            headers.append(
                header::HeaderName::from_bytes(k.as_bytes()).unwrap(),
                HeaderValue::from_str(v).unwrap(),
            );
        }
        g.check_head(&method, &headers)
            .map_or_else(|r| r.status().as_u16(), |()| 0)
    }

    const TOKEN: (&str, &str) = (
        "X-Lustre-Token",
        "tttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttttt",
    );
    const JSON: (&str, &str) = ("Content-Type", "application/json");

    #[test]
    fn host_names_never_pass_only_addresses_the_editor_listens_on() {
        let loopback = guard("127.0.0.1");
        let every = guard("0.0.0.0");
        let one = guard("192.168.1.5");
        let host = |g: &Guard, h: &str| status(g, Method::GET, &[("Host", h)]);
        for g in [&loopback, &every, &one] {
            assert_eq!(host(g, "evil.example:7878"), 403);
            assert_eq!(host(g, "lan-box:7878"), 403);
            assert_eq!(host(g, "localhost:7878"), 0);
            assert_eq!(host(g, "127.0.0.1:7879"), 403);
        }
        assert_eq!(host(&loopback, "127.0.0.1:7878"), 0);
        assert_eq!(host(&loopback, "[::1]:7878"), 0);
        assert_eq!(host(&loopback, "192.168.1.5:7878"), 403);
        assert_eq!(host(&every, "192.168.1.5:7878"), 0);
        assert_eq!(host(&every, "[fe80::1]:7878"), 0);
        assert_eq!(host(&one, "192.168.1.5:7878"), 0);
        assert_eq!(host(&one, "192.168.1.6:7878"), 403);
        // Port 80 may be left out, and only then.
        assert_eq!(host(&guard("127.0.0.1"), "127.0.0.1"), 403);
        let on_80 = Guard {
            port: 80,
            ..guard("127.0.0.1")
        };
        assert_eq!(host(&on_80, "127.0.0.1"), 0);
        for malformed in [
            "",
            ":7878",
            "[::1",
            "[::1]7878",
            "127.0.0.1:",
            "127.0.0.1:99999",
        ] {
            assert_eq!(host(&loopback, malformed), 403, "{malformed:?}");
        }
    }

    #[test]
    fn every_bind_address_needs_the_token_origin_and_json() {
        for (bind, host) in [
            ("127.0.0.1", "127.0.0.1:7878"),
            ("0.0.0.0", "10.0.0.2:7878"),
            ("192.168.1.5", "192.168.1.5:7878"),
        ] {
            let g = guard(bind);
            let origin = format!("http://{host}");
            let base = [("Host", host), TOKEN, JSON];
            assert_eq!(status(&g, Method::POST, &base), 0, "{bind}");
            assert_eq!(
                status(
                    &g,
                    Method::POST,
                    &[base[0], base[1], base[2], ("Origin", &origin)]
                ),
                0
            );
            assert_eq!(
                status(
                    &g,
                    Method::POST,
                    &[base[0], base[1], base[2], ("Origin", "null")]
                ),
                403
            );
            assert_eq!(status(&g, Method::POST, &[base[0], JSON]), 403, "{bind}");
            assert_eq!(
                status(
                    &g,
                    Method::POST,
                    &[base[0], TOKEN, ("Content-Type", "text/plain")]
                ),
                415
            );
            assert_eq!(
                status(
                    &g,
                    Method::POST,
                    &[base[0], TOKEN, JSON, ("Content-Length", "101")]
                ),
                413
            );
            assert_eq!(
                status(
                    &g,
                    Method::POST,
                    &[base[0], TOKEN, JSON, ("Transfer-Encoding", "chunked")]
                ),
                411
            );
            // Reading needs no token, but still the right Host and Origin.
            assert_eq!(status(&g, Method::GET, &[base[0]]), 0);
            assert_eq!(status(&g, Method::GET, &[base[0], ("Origin", "null")]), 403);
        }
    }

    #[test]
    fn tokens_are_random_and_compared_whole() {
        let (a, b) = (new_token().unwrap(), new_token().unwrap());
        assert_eq!(a.len(), 64);
        assert!(a.bytes().all(|c| c.is_ascii_hexdigit()));
        assert_ne!(a, b);
        assert!(same_secret(a.as_bytes(), a.as_bytes()));
        assert!(!same_secret(a.as_bytes(), b.as_bytes()));
        assert!(!same_secret(a.as_bytes(), &a.as_bytes()[..63]));
        assert!(!same_secret(b"", a.as_bytes()));
    }
}
