//! Renders in progress, held by a render hook so that the tests know they are running
//! (never a sleep that guesses): a newer request for the same slot cancels one, a request
//! for another slot cancels nothing, and other requests are answered meanwhile.

use super::{get, post, tuned_editor};
use lustre_editor::{RenderHook, RenderProbe, RunningEditor, Tuning};
use serde_json::{json, Value};
use std::sync::atomic::Ordering;
use std::sync::{mpsc, Arc, Mutex};
use std::time::Duration;

/// A render hook that holds the previews of the given generations until the test releases
/// them, says when it holds one, and reports whether its cancel flag was raised meanwhile.
struct Gate {
    held: Vec<u64>,
    entered: Mutex<mpsc::Sender<u64>>,
    release: Mutex<mpsc::Receiver<()>>,
    cancelled: Mutex<mpsc::Sender<(u64, bool)>>,
}

/// How long a test waits on a held render before it fails instead of hanging.
const GATE_WAIT: Duration = Duration::from_secs(60);

struct GateControl {
    entered: mpsc::Receiver<u64>,
    release: mpsc::Sender<()>,
    cancelled: mpsc::Receiver<(u64, bool)>,
}

impl GateControl {
    /// Wait until the render of `generation` is held.
    fn wait_held(&self, generation: u64) {
        let g = self
            .entered
            .recv_timeout(GATE_WAIT)
            .expect("the render reached the hook");
        assert_eq!(g, generation);
    }
    /// Let the held render go on; whether its cancel flag was raised while it was held.
    fn release(&self, generation: u64) -> bool {
        self.release.send(()).unwrap();
        let (g, raised) = self.cancelled.recv_timeout(GATE_WAIT).unwrap();
        assert_eq!(g, generation);
        raised
    }
}

fn gated_editor(held: &[u64]) -> (RunningEditor, GateControl) {
    let (entered_tx, entered) = mpsc::channel();
    let (release, release_rx) = mpsc::channel();
    let (cancelled_tx, cancelled) = mpsc::channel();
    let gate = Arc::new(Gate {
        held: held.to_vec(),
        entered: Mutex::new(entered_tx),
        release: Mutex::new(release_rx),
        cancelled: Mutex::new(cancelled_tx),
    });
    let hook: RenderHook = Arc::new(move |probe: RenderProbe<'_>| {
        if !gate.held.contains(&probe.generation) {
            return;
        }
        let _ = gate.entered.lock().unwrap().send(probe.generation);
        let _ = gate.release.lock().unwrap().recv_timeout(GATE_WAIT);
        let raised = probe.cancel.load(Ordering::SeqCst);
        let _ = gate
            .cancelled
            .lock()
            .unwrap()
            .send((probe.generation, raised));
    });
    let ed = tuned_editor(Tuning {
        render_hook: Some(hook),
        ..Tuning::default()
    });
    (
        ed,
        GateControl {
            entered,
            release,
            cancelled,
        },
    )
}

#[test]
fn a_render_in_progress_does_not_block_other_requests() {
    let (ed, gate) = gated_editor(&[30]);
    std::thread::scope(|s| {
        let held = s.spawn(|| {
            post(
                &ed,
                "/api/preview",
                &json!({ "slot": 5, "generation": 30, "model": "lambert", "size": 64 }),
            )
        });
        gate.wait_held(30);
        // While that render is held, the page, the models and another slot's preview are
        // answered.
        assert_eq!(get(&ed, "/").status, 200);
        assert_eq!(get(&ed, "/api/models").status, 200);
        let other = post(
            &ed,
            "/api/preview",
            &json!({ "slot": 6, "generation": 31, "model": "lambert", "size": 64 }),
        );
        assert_eq!(other.status, 200);
        assert!(
            !gate.release(30),
            "a request for another slot cancels nothing"
        );
        assert_eq!(held.join().unwrap().status, 200);
    });
    ed.shutdown();
}

/// The slowest preview the server allows: the largest size, per-pixel lighting with three
/// lights, a measured conductor (complex Fresnel per lane).
fn slow_preview(slot: u32, generation: u64) -> Value {
    json!({ "slot": slot, "generation": generation, "model": SLOW_MODEL, "size": 512,
            "shading": "phong", "backlight": true })
}
const SLOW_MODEL: &str = "conductor";

#[test]
fn a_newer_request_cancels_the_slow_render_of_its_slot() {
    let (ed, gate) = gated_editor(&[10, 20]);
    // Not held: the slow render runs to the end.
    let full = post(&ed, "/api/preview", &slow_preview(1, 1));
    assert_eq!(full.status, 200, "{}", String::from_utf8_lossy(&full.body));
    // The same render for another slot (as the page's refined 320 px image is), held at
    // the start of its render while a small request for the same slot and view (the next
    // slider value's first image) arrives.
    std::thread::scope(|s| {
        let slow = s.spawn(|| post(&ed, "/api/preview", &slow_preview(2, 10)));
        gate.wait_held(10);
        let quick = post(
            &ed,
            "/api/preview",
            &json!({ "slot": 2, "generation": 11, "model": "lambert", "size": 96 }),
        );
        assert_eq!(quick.status, 200, "the newer request is rendered");
        assert!(
            gate.release(10),
            "the newer request raised the running render's flag"
        );
        let slow = slow.join().unwrap();
        assert_eq!(slow.status, 409, "{}", String::from_utf8_lossy(&slow.body));
        let j = slow.json();
        assert_eq!(
            j["cancelled"], true,
            "stopped while rendering, not refused: {j}"
        );
        let (done, tiles) = (
            j["tiles_done"].as_u64().unwrap(),
            j["tiles"].as_u64().unwrap(),
        );
        assert_eq!(tiles, 64, "512 px in 64 px tiles");
        assert!(
            done < tiles,
            "the cancelled render stopped early: {done} of {tiles} tiles"
        );
    });
    // A request for another slot cancels nothing, and the render goes on to the same image.
    std::thread::scope(|s| {
        let a = s.spawn(|| post(&ed, "/api/preview", &slow_preview(3, 20)));
        gate.wait_held(20);
        let b = post(
            &ed,
            "/api/preview",
            &json!({ "slot": 4, "generation": 21, "model": "lambert", "size": 96 }),
        );
        assert_eq!(b.status, 200);
        assert!(!gate.release(20), "another slot's request raised no flag");
        let a = a.join().unwrap();
        assert_eq!(a.status, 200);
        assert_eq!(a.body, full.body, "an uncancelled render is the same image");
    });
    ed.shutdown();
}
