//! The committed C header is the one cbindgen generates from the crate now: a
//! change of the C API that is not regenerated into `include/invariance_control.h`
//! fails here. `IC_UPDATE_HEADER=1 cargo test -p invariance-capi --test header`
//! rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_the_generated_one() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml"))
        .unwrap_or_else(|e| panic!("cbindgen.toml: {e}"));
    let bindings = cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .unwrap_or_else(|e| panic!("cbindgen: {e}"));
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let header = crate_dir.join("../../include/invariance_control.h");
    if std::env::var_os("IC_UPDATE_HEADER").is_some() {
        std::fs::write(&header, &generated).unwrap_or_else(|e| panic!("{}: {e}", header.display()));
        return;
    }
    let committed = std::fs::read(&header).unwrap_or_default();
    assert!(
        committed == generated,
        "{} is stale (or missing): regenerate it with \
         IC_UPDATE_HEADER=1 cargo test -p invariance-capi --test header",
        header.display()
    );
}
