//! docs/tutorial.md is run: each ```sh block, in order, in one empty folder, with the
//! `lustre` under test first on PATH. The ```sh setup block (clone and build) is the one not
//! run: this test's own build stands for it.

use std::path::Path;
use std::process::Command;

/// The bodies of the ```sh blocks (not ```sh setup), in order.
fn sh_blocks(doc: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in doc.lines() {
        match &mut current {
            None if line.trim_end() == "```sh" => current = Some(String::new()),
            None => {}
            Some(_) if line.trim_end() == "```" => blocks.extend(current.take()),
            Some(body) => {
                body.push_str(line);
                body.push('\n');
            }
        }
    }
    assert!(
        current.is_none(),
        "docs/tutorial.md has an unclosed ```sh block"
    );
    blocks
}

#[test]
fn tutorial_commands_run() {
    let doc_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/tutorial.md");
    let doc = std::fs::read_to_string(doc_path).expect("docs/tutorial.md");
    let blocks = sh_blocks(&doc);
    assert!(blocks.len() >= 5, "{} blocks", blocks.len());
    let dir = crate::common::scratch("tutorial");
    let bin = Path::new(env!("CARGO_BIN_EXE_lustre")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for block in &blocks {
        let out = Command::new("sh")
            .arg("-e")
            .arg("-c")
            .arg(block)
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .expect("run sh");
        assert!(
            out.status.success(),
            "docs/tutorial.md block failed:\n{block}\nstdout:\n{}\nstderr:\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("warning"), "{block}\n{stderr}");
    }
    for image in [
        "my_scene.png",
        "my_scene_traced.png",
        "my_scene_rough.png",
        "copper_polar.png",
    ] {
        let img = image::open(dir.join(image)).unwrap_or_else(|e| panic!("{image}: {e}"));
        assert!(img.width() > 0 && img.height() > 0, "{image}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
