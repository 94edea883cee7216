//! Validates every WGSL module under shaders/ with naga, as the renderer composes it (the common
//! part prepended). No GPU needed.

use std::path::PathBuf;

fn shader_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shaders")
}

fn validate(name: &str, source: &str) {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
}

#[test]
fn every_wgsl_file_validates() {
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(shader_dir()).expect("shaders/ exists") {
        let path = entry.expect("dir entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("utf-8 name")
            .to_owned();
        let text = std::fs::read_to_string(&path).expect("readable");
        if stem == "common" {
            validate(
                "common.wgsl",
                &format!("{}{text}", facade_render::shaders::range_constants()),
            );
        } else {
            // A pass's file as its module holds it: after the common part and the files it
            // includes.
            let pass = facade_render::PassKind::all()
                .find(|p| p.label() == stem)
                .unwrap_or_else(|| panic!("shaders/{stem}.wgsl is not used by any pass"));
            let source = facade_render::shaders::source(pass);
            assert!(source.ends_with(&text));
            validate(&stem, &source);
        }
        seen.push(stem);
    }
    assert!(
        seen.len() >= 7,
        "expected the common part and six passes, found {seen:?}"
    );
    for stem in seen.iter().filter(|s| *s != "common") {
        assert!(
            facade_render::shaders::pass_shaders().any(|(n, _)| n == stem),
            "shaders/{stem}.wgsl is not used by any pass"
        );
    }
}

#[test]
fn every_pass_has_a_shader_and_a_file_of_its_name() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src/passes");
    for pass in facade_render::PassKind::all() {
        let name = pass.label();
        assert!(
            shader_dir().join(format!("{name}.wgsl")).is_file(),
            "shaders/{name}.wgsl is missing"
        );
        assert!(
            src.join(format!("{name}.rs")).is_file(),
            "src/passes/{name}.rs is missing"
        );
        // The descriptor holds this very file, and the source the renderer compiles is the
        // common part plus it.
        let file = std::fs::read_to_string(shader_dir().join(format!("{name}.wgsl"))).unwrap();
        let d = facade_render::descriptor_of(pass).unwrap();
        assert_eq!(
            d.shader, file,
            "{name}'s descriptor holds another WGSL file"
        );
        let source = facade_render::shaders::source(pass);
        assert!(source.ends_with(&file));
        validate(name, &source);
    }
}
