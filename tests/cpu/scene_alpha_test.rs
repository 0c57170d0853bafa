//! The scene format's `alpha_test` key (GL_ALPHA_TEST + glAlphaFunc) reaches
//! `RasterState::alpha_test` / `alpha_func` as the GL calls it names would set them: GL's
//! initial state where the key is absent (written out here), a table enabling the test, objects
//! inheriting and overriding it key by key, `false` disabling it with the function kept (as
//! glDisable keeps it), and the errors of a bad function name or a reference outside [0, 1]
//! naming the key and the range. No GPU: only parsing.

use std::path::Path;

use ashlar::gpu::state::CompareFunc;
use ashlar::render::RasterState;
use ashlar::scene::{parse, Scene};

fn scene(toml: &str) -> Scene {
    parse(toml, Path::new("alpha.toml")).unwrap_or_else(|e| panic!("scene parses: {e}"))
}

fn error(toml: &str) -> String {
    match parse(toml, Path::new("alpha.toml")) {
        Ok(_) => panic!("the scene parsed:\n{toml}"),
        Err(e) => e.to_string(),
    }
}

/// One triangle object per entry of `extra`, each with that object-level TOML (e.g. a
/// `state = {..}` line).
fn objects(extra: &[&str]) -> String {
    extra
        .iter()
        .map(|extra| {
            format!(
                "[[object]]\nprimitive = \"triangles\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\n{extra}\n"
            )
        })
        .collect()
}

/// (enabled, function, reference) of object `index`.
fn alpha_of(scene: &Scene, index: usize) -> (bool, CompareFunc, f32) {
    let state: &RasterState = &scene.objects[index].state;
    (
        state.alpha_test,
        state.alpha_func.func,
        state.alpha_func.reference,
    )
}

#[test]
fn without_the_key_the_alpha_test_is_gls_initial_state() {
    // GL 2.1 table 6.20: GL_ALPHA_TEST disabled, GL_ALPHA_TEST_FUNC GL_ALWAYS, ref 0.
    let s = scene(&objects(&[""]));
    assert_eq!(alpha_of(&s, 0), (false, CompareFunc::Always, 0.0));
}

#[test]
fn a_table_enables_the_test_and_objects_override_it_key_by_key() {
    let text = format!(
        "[state]\nalpha_test = {{ func = \"greater\", ref = 0.5 }}\n{}",
        objects(&[
            "",
            "state = { alpha_test = { ref = 0.25 } }",
            "state = { alpha_test = { func = \"lequal\" } }",
            "state = { alpha_test = false }",
            "state = { alpha_test = { func = \"notequal\", ref = 1 } }",
        ])
    );
    let s = scene(&text);
    assert_eq!(alpha_of(&s, 0), (true, CompareFunc::Greater, 0.5));
    assert_eq!(alpha_of(&s, 1), (true, CompareFunc::Greater, 0.25));
    assert_eq!(alpha_of(&s, 2), (true, CompareFunc::Lequal, 0.5));
    // glDisable(GL_ALPHA_TEST) keeps glAlphaFunc's values.
    assert_eq!(alpha_of(&s, 3), (false, CompareFunc::Greater, 0.5));
    assert_eq!(alpha_of(&s, 4), (true, CompareFunc::Notequal, 1.0));
}

#[test]
fn true_enables_the_test_with_the_inherited_function() {
    let text = format!(
        "[state]\nalpha_test = {{ func = \"gequal\", ref = 0.75 }}\n{}",
        objects(&["state = { alpha_test = false }"])
    ) + &objects(&["state = { alpha_test = true }"]);
    let s = scene(&text);
    assert_eq!(alpha_of(&s, 0), (false, CompareFunc::Gequal, 0.75));
    assert_eq!(alpha_of(&s, 1), (true, CompareFunc::Gequal, 0.75));
    // Every function name the scene format shares with depth_func.
    for (name, func) in [
        ("never", CompareFunc::Never),
        ("less", CompareFunc::Less),
        ("equal", CompareFunc::Equal),
        ("lequal", CompareFunc::Lequal),
        ("greater", CompareFunc::Greater),
        ("notequal", CompareFunc::Notequal),
        ("gequal", CompareFunc::Gequal),
        ("always", CompareFunc::Always),
    ] {
        let s = scene(&format!(
            "[state]\nalpha_test = {{ func = \"{name}\" }}\n{}",
            objects(&[""])
        ));
        assert_eq!(alpha_of(&s, 0), (true, func, 0.0), "{name}");
    }
}

#[test]
fn bad_functions_and_references_name_the_key_and_the_range() {
    let e = error("[state]\nalpha_test = { func = \"grater\" }\n");
    assert!(
        e.contains(":2: state.alpha_test.func") && e.contains("unknown variant `grater`"),
        "{e}"
    );
    for bad in ["-0.01", "1.5", "255", "nan"] {
        let e = error(&objects(&[&format!(
            "state = {{ alpha_test = {{ func = \"less\", ref = {bad} }} }}"
        )]));
        assert!(
            e.contains("object[0].state.alpha_test.ref")
                && e.contains("expected a value in [0, 1]"),
            "ref = {bad}: {e}"
        );
    }
    let e = error("[state]\nalpha_test = { func = \"less\", reference = 0.5 }\n");
    assert!(e.contains("unknown field `reference`"), "{e}");
    let e = error("[state]\nalpha_test = 0.5\n");
    assert!(
        e.contains("state.alpha_test") && e.contains("a table of parameters, or true / false"),
        "{e}"
    );
    // The boundaries themselves are GL's range.
    for ok in ["0", "0.0", "1", "1.0"] {
        scene(&format!(
            "[state]\nalpha_test = {{ func = \"less\", ref = {ok} }}\n{}",
            objects(&[""])
        ));
    }
}
