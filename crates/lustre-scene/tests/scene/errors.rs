//! Bad scenes give messages that name the file, the line and column, and the field.

use lustre_scene::{load_str, SceneError};
use std::path::Path;

const CAMERA: &str = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

/// Load `text`, expect an error, and check its line and that it mentions every `needle`.
fn expect_error(text: &str, line: usize, needles: &[&str]) -> SceneError {
    let err = match load_str(text, "scene.toml", Path::new(".")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(msg.starts_with("scene.toml:"), "{msg}");
    assert_eq!(err.line(), Some(line), "wrong line in: {msg}");
    assert!(
        msg.starts_with(&format!("scene.toml:{line}:")),
        "line not in the prefix: {msg}"
    );
    for n in needles {
        assert!(msg.contains(n), "'{n}' not in: {msg}");
    }
    err
}

#[test]
fn syntax_error_has_line_and_column() {
    let text = format!("{CAMERA}[render\nshading = \"flat\"\n");
    let err = expect_error(&text, 4, &[]);
    match err {
        SceneError::At { column, .. } => assert!(column >= 1),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_field_is_named() {
    let text = format!("{CAMERA}fovv = 30\n");
    expect_error(&text, 4, &["[camera]", "unknown field \"fovv\"", "\"fov\""]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"sphere\"\nradiuss = 2\n");
    expect_error(&text, 7, &["radiuss"]);
}

#[test]
fn wrong_value_types_name_the_table_and_field() {
    let text = format!("{CAMERA}width = \"big\"\n");
    expect_error(
        &text,
        4,
        &["[camera] field \"width\"", "expected an integer"],
    );
    let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0]\n";
    expect_error(text, 3, &["[camera] field \"look_at\"", "length 3"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ rotate = {{ axis = [0, 0, 1], angle = \"ninety\" }} }}]\n");
    expect_error(
        &text,
        7,
        &["[[object]] field \"angle\"", "expected a number"],
    );
}

#[test]
fn unknown_model_lists_known_ones_and_suggests() {
    let text = format!("{CAMERA}\n[[material]]\nname = \"red\"\nmodel = \"phnog\"\n");
    expect_error(
        &text,
        7,
        &[
            "material \"red\"",
            "field \"model\"",
            "phnog",
            "did you mean \"phong\"",
            "lambert",
        ],
    );
}

#[test]
fn out_of_range_parameter_names_field_and_range() {
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"red\"\nmodel = \"phong\"\nkd = 0.5\n   ks = 1.5\n"
    );
    let err = expect_error(
        &text,
        9,
        &["material \"red\" field \"ks\"", "1.5", "[0, 1]"],
    );
    // The column points at the key.
    match err {
        SceneError::At { column, .. } => assert_eq!(column, 4),
        other => panic!("{other:?}"),
    }
    assert!(err
        .to_string()
        .starts_with("scene.toml:9:4: material \"red\" field \"ks\": 1.5 is out of range [0, 1]"));
}

#[test]
fn unknown_model_parameter_is_named() {
    let text =
        format!("{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"lambert\"\nroughness = 0.5\n");
    expect_error(&text, 8, &["roughness"]);
}

/// A misspelt parameter is refused at load with the file, line, column and field, and the
/// message lists the model's real parameters.
#[test]
fn misspelt_parameter_is_located_by_file_line_column_and_field() {
    let text =
        format!("{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"cook_torrance\"\n  alpah = 0.2\n");
    let err = expect_error(&text, 8, &["alpah", "alpha", "cook_torrance"]);
    match &err {
        SceneError::At { column, .. } => assert_eq!(*column, 3),
        other => panic!("{other:?}"),
    }
    assert!(
        err.to_string()
            .starts_with("scene.toml:8:3: material \"m\" field \"alpah\""),
        "{err}"
    );
}

#[test]
fn lobe_parameters_are_checked_in_their_lobe() {
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"coat\"\nlobes = [\n  {{ model = \"lambert\", weight = 0.5 }},\n  {{ model = \"phong\", weight = 0.5, n = -3 }},\n]\n"
    );
    expect_error(&text, 9, &["material \"coat\" lobe 2 field \"n\"", "-3"]);
}

#[test]
fn nan_is_refused() {
    let text = "[camera]\neye = [0, nan, 5]\nlook_at = [0, 0, 0]\n";
    expect_error(text, 2, &["camera field \"eye\"", "finite"]);
    let text =
        format!("{CAMERA}\n[[light]]\ntype = \"point\"\nposition = [1, 1, 1]\nintensity = inf\n");
    expect_error(&text, 8, &["field \"intensity\"", "finite"]);
    let text = format!("{CAMERA}\n[[material]]\nname = \"m\"\nmodel = \"phong\"\nks = nan\n");
    expect_error(&text, 8, &["field \"ks\""]);
}

#[test]
fn negative_values_are_refused_where_not_allowed() {
    let text =
        format!("{CAMERA}\n[[light]]\ntype = \"point\"\nposition = [1, 1, 1]\nintensity = -2\n");
    expect_error(&text, 8, &["field \"intensity\"", "negative"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"sphere\"\nradius = -1\n");
    expect_error(&text, 7, &["field \"radius\""]);
    let text = format!("background = [0, -1, 0]\n{CAMERA}");
    expect_error(&text, 1, &["field \"background\""]);
}

#[test]
fn zero_or_parallel_up_vector() {
    let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nup = [0, 0, 0]\n";
    expect_error(text, 4, &["camera field \"up\"", "zero"]);
    let text = "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nup = [0, 0, 2]\n";
    expect_error(text, 4, &["camera field \"up\"", "parallel"]);
}

#[test]
fn field_of_view_must_be_inside_0_180() {
    for fov in ["0", "180", "-10", "200"] {
        let text = format!("{CAMERA}fov = {fov}\n");
        expect_error(&text, 4, &["camera field \"fov\"", "(0, 180)"]);
    }
    let text = format!("{CAMERA}fov = 179.5\n");
    assert!(load_str(&text, "scene.toml", Path::new(".")).is_ok());
}

#[test]
fn huge_resolution_is_refused() {
    let text = format!("{CAMERA}width = 100000\nheight = 100\n");
    expect_error(&text, 4, &["camera field \"width\"", "16384"]);
    let text = format!("{CAMERA}width = 16000\nheight = 16000\n");
    expect_error(&text, 5, &["pixels", "limit"]);
    let text = format!("{CAMERA}width = 0\n");
    expect_error(&text, 4, &["camera field \"width\""]);
}

#[test]
fn near_and_far_are_ordered() {
    let text = format!("{CAMERA}near = 10\nfar = 5\n");
    expect_error(&text, 5, &["near", "far"]);
    let text = format!("{CAMERA}near = 0\n");
    expect_error(&text, 4, &["camera field \"near\""]);
}

#[test]
fn missing_obj_file_names_the_path() {
    let text = format!(
        "{CAMERA}\n[[object]]\nname = \"bunny\"\nshape = \"obj\"\nfile = \"meshes/bunny.obj\"\n"
    );
    let err = load_str(&text, "scene.toml", Path::new("/some/dir")).unwrap_err();
    let msg = err.to_string();
    assert_eq!(err.line(), Some(8), "{msg}");
    assert!(msg.contains("/some/dir/meshes/bunny.obj"), "{msg}");
    assert!(msg.contains("object \"bunny\" field \"file\""), "{msg}");
}

#[test]
fn missing_material_reference() {
    let text = format!("{CAMERA}\n[[material]]\nname = \"red\"\nmodel = \"lambert\"\n\n[[object]]\nname = \"ball\"\nshape = \"sphere\"\nmaterial = \"rde\"\n");
    expect_error(
        &text,
        12,
        &[
            "object \"ball\" field \"material\"",
            "\"rde\"",
            "did you mean \"red\"",
        ],
    );
}

#[test]
fn missing_camera_and_missing_required_fields() {
    let err = load_str("background = [0, 0, 0]\n", "scene.toml", Path::new(".")).unwrap_err();
    assert!(err.to_string().contains("[camera]"));
    let text = "[camera]\neye = [0, 0, 5]\n";
    let err = load_str(text, "scene.toml", Path::new(".")).unwrap_err();
    assert!(err.to_string().contains("look_at"), "{err}");
}

#[test]
fn bad_choices_list_the_options() {
    let text = format!("{CAMERA}\n[render]\nshading = \"gourand\"\n");
    expect_error(
        &text,
        6,
        &["render field \"shading\"", "did you mean \"gouraud\""],
    );
    let text = format!("{CAMERA}\n[[object]]\nshape = \"spere\"\n");
    expect_error(&text, 6, &["field \"shape\"", "did you mean \"sphere\""]);
    let text = format!("{CAMERA}\n[[light]]\ntype = \"omni\"\nposition = [0, 0, 0]\n");
    expect_error(&text, 6, &["field \"type\"", "point"]);
}

#[test]
fn a_sample_clamp_must_be_positive_and_finite() {
    for bad in ["0", "-2.5", "1e39", "nan"] {
        let text = format!("{CAMERA}\n[render]\nsample_clamp = {bad}\n");
        expect_error(
            &text,
            6,
            &[
                "render field \"sample_clamp\"",
                "must be a finite number > 0",
            ],
        );
    }
}

#[test]
fn fields_that_do_not_apply_are_refused() {
    let text = format!("{CAMERA}\n[[light]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nposition = [0, 0, 3]\n");
    expect_error(&text, 8, &["field \"position\"", "does not apply"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\nradius = 1\n");
    expect_error(
        &text,
        7,
        &["field \"radius\"", "does not apply to shape \"box\""],
    );
    let text = format!("{CAMERA}\n[[light]]\ntype = \"quad\"\ncorner = [0, 0, 0]\nedge_u = [1, 0, 0]\nedge_v = [0, 1, 0]\nintensity = 3\n");
    expect_error(&text, 10, &["radiance"]);
}

#[test]
fn transform_steps_are_checked() {
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ translate = [1, 0, 0], scale = 2 }}]\n");
    expect_error(&text, 7, &["exactly one"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ scale = 0 }}]\n");
    expect_error(&text, 7, &["field \"scale\"", "non-zero"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ rotate = {{ axis = [0, 0, 0], angle = 3 }} }}]\n");
    expect_error(&text, 7, &["field \"axis\"", "zero"]);
    let text = format!("{CAMERA}\n[[object]]\nshape = \"box\"\ntransform = [{{ matrix = [[1, 0, 0], [0, 1, 0]] }}]\n");
    expect_error(&text, 7, &["field \"matrix\""]);
}

#[test]
fn duplicate_material_names_are_refused() {
    let text = format!("{CAMERA}\n[[material]]\nname = \"a\"\nmodel = \"lambert\"\n\n[[material]]\nname = \"a\"\nmodel = \"phong\"\n");
    expect_error(&text, 10, &["already defined"]);
}

#[test]
fn huge_tessellation_is_refused() {
    let text = format!("{CAMERA}\n[[object]]\nshape = \"sphere\"\nsegments = [100000, 100000]\n");
    expect_error(&text, 7, &["limit"]);
}

#[test]
fn garbage_never_panics() {
    let inputs = [
        "",
        "\u{0}\u{1}",
        "[[camera]]\n",
        "camera = 3",
        "[camera]\neye = \"x\"\nlook_at = [0,0,0]",
        "[camera]\neye = [1e300, 0, 0]\nlook_at = [0,0,0]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"box\"\nsize = 1e300",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"box\"\ntransform = [{ scale = 1e-300 }]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"revolution\"\nprofile = [[1e300, 0], [1, 1]]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"revolution\"\nprofile = [[0, 0]]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"teapot\"\nlevel = 100000",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[material]]\nname = \"x\"\nlobes = []",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[material]]\nname = 3\nmodel = \"phong\"",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[material]]\nname = \"x\"\nmodel = \"phong\"\ncolor = [1, 2]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[light]]\ntype = \"spot\"\nposition = [0,0,0]\nlook_at = [0,0,0]",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[light]]\ntype = \"point\"\nposition = [0,0,0]\nfalloff = { constant = 0 }",
        "[camera]\neye = [0,0,1]\nlook_at = [0,0,0]\n[[object]]\nshape = \"obj\"\nfile = \"/\"",
    ];
    for text in inputs {
        let result = std::panic::catch_unwind(|| load_str(text, "scene.toml", Path::new(".")));
        let result = result.unwrap_or_else(|_| panic!("panicked on {text:?}"));
        assert!(result.is_err(), "accepted {text:?}");
    }
}

#[test]
fn warnings_carry_place_and_name() {
    let text = format!(
        "{CAMERA}\n[[material]]\nname = \"hot\"\nmodel = \"phong\"\nka = 0.5\nkd = 0.5\nks = 0.5\n"
    );
    let loaded = load_str(&text, "scene.toml", Path::new(".")).unwrap();
    let w = loaded
        .warnings
        .iter()
        .find(|w| w.contains("material \"hot\""))
        .expect("a ka + kd + ks warning");
    assert!(w.starts_with("scene.toml:5:"), "{w}");
    // A radiometric scene with a non-physical falloff.
    let text = format!("{CAMERA}\n[render]\nconvention = \"radiometric\"\n\n[[light]]\nname = \"bulb\"\ntype = \"point\"\nposition = [0, 0, 3]\nfalloff = \"none\"\n");
    let loaded = load_str(&text, "scene.toml", Path::new(".")).unwrap();
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.starts_with("scene.toml:12:")
                && w.contains("light \"bulb\"")
                && w.contains("falloff")),
        "{:?}",
        loaded.warnings
    );
}
