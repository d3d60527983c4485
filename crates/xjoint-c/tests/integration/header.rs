//! The checked-in header `include/xjoint.h` is the one cbindgen generates from
//! the crate now; refresh it with
//! `XJOINT_WRITE_HEADER=1 cargo test --release -p xjoint-c --test integration header::`.

use std::path::Path;

fn generate() -> String {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    // The release version, from the workspace Cargo.toml (cbindgen 0.29 does not emit string
    // constants, so it is written here rather than as a Rust `const`).
    config.after_includes = Some(format!(
        "\n/* Version of the xjoint release this header belongs to. */\n#define XJ_VERSION \"{}\"",
        env!("CARGO_PKG_VERSION")
    ));
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen could not generate the header");
    let mut out = Vec::new();
    bindings.write(&mut out);
    String::from_utf8(out).expect("UTF-8 header")
}

#[test]
fn header_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("include/xjoint.h");
    let fresh = generate();
    if std::env::var_os("XJOINT_WRITE_HEADER").is_some() {
        std::fs::write(&path, &fresh).expect("write include/xjoint.h");
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        current == fresh,
        "crates/xjoint-c/include/xjoint.h is stale (or missing): refresh it with\n  \
         XJOINT_WRITE_HEADER=1 cargo test --release -p xjoint-c --test integration header::"
    );
}

#[test]
fn header_has_every_function_and_says_how_it_may_be_called() {
    let header = generate();
    let src: String = ["lib", "robot", "controller", "sensors", "plant", "spatial", "trajectory", "analysis", "sim", "plan"]
        .iter()
        .map(|m| std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("src/{m}.rs"))).unwrap())
        .collect();
    let names: Vec<&str> = src.split("pub unsafe extern \"C\" fn ").skip(1).map(|rest| rest.split('(').next().unwrap()).collect();
    assert!(names.len() > 30, "found {} functions", names.len());
    for name in names {
        let at = header.find(&format!(" {name}(")).unwrap_or_else(|| panic!("{name} is not in the header"));
        // the comment block just above the declaration
        let before = &header[..at];
        let start = before.rfind(";\n").or_else(|| before.rfind("*/\n")).unwrap_or(0);
        let doc = &before[start..];
        assert!(doc.contains("Allocates:"), "{name}: the header does not say whether it allocates");
        assert!(doc.contains("Real-time:"), "{name}: the header does not say whether it is real-time safe");
    }
}
