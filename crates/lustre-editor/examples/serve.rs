//! Start the editor from the command line (what `lustre editor` does), for the browser tests:
//! `cargo run -p lustre-editor --example serve -- [--port N] [--bind ADDR] [--scene FILE]
//! [LIBRARY.toml]`.

fn main() -> anyhow::Result<()> {
    let mut opts = lustre_editor::EditorOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--port" => {
                let v = args
                    .next()
                    .ok_or_else(|| anyhow::anyhow!("--port needs a number"))?;
                opts.port = v.parse()?;
            }
            "--bind" => {
                let v = args
                    .next()
                    .ok_or_else(|| anyhow::anyhow!("--bind needs an address"))?;
                opts.bind = v.parse()?;
            }
            "--scene" => {
                let v = args
                    .next()
                    .ok_or_else(|| anyhow::anyhow!("--scene needs a scene file"))?;
                opts.scene = Some(v.into());
            }
            _ => opts.library = Some(a.into()),
        }
    }
    lustre_editor::serve(opts)
}
