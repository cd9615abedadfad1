//! `include/taskilc.h` is what cbindgen generates from `src/lib.rs` with `cbindgen.toml`: the
//! test fails when the header is out of date; `TASKILC_BLESS=1` rewrites it.

#[test]
fn the_header_is_current() {
    let crate_dir = env!("CARGO_MANIFEST_DIR");
    let config = cbindgen::Config::from_file(format!("{crate_dir}/cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads src/lib.rs")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = format!("{crate_dir}/include/taskilc.h");
    if std::env::var_os("TASKILC_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/taskilc.h is out of date: TASKILC_BLESS=1 cargo test -p taskilc-ffi --test header"
    );
}
