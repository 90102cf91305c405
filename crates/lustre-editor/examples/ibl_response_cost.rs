//! What a preview under an environment pays before its first pixel: the raster fits the
//! material's split-sum response (`lustre_core::ibl::split_sum::Response::of_material`)
//! once per render, so once per slider value in the editor. Prints the median and the
//! minimum of 15 fits for the editor's gold slot, RGB mode.
//!
//!   cargo run -p lustre-editor --example ibl_response_cost

use lustre_core::brdf::EvalContext;
use lustre_core::ibl::split_sum::Response;

fn main() -> anyhow::Result<()> {
    let params: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(r#"{"alpha": 0.18, "kd": 0, "ks": 1, "f0": [1.0, 0.76, 0.33]}"#)?;
    let (gold, _) = lustre_editor::params::material("gold", "cook_torrance", &params)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut ms: Vec<f64> = (0..15)
        .map(|_| {
            let t = std::time::Instant::now();
            std::hint::black_box(Response::of_material(&gold, &[EvalContext::RGB]));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "split-sum response of the gold slot: median {:.1} ms, minimum {:.1} ms (15 fits)",
        ms[ms.len() / 2],
        ms[0]
    );
    Ok(())
}
