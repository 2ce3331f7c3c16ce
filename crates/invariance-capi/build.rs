//! Gives the shared library its soname on Linux, so that a program linked against
//! it records `libinvariance_capi.so` (not the path it was linked from) and finds
//! it through its rpath or the loader's path when installed elsewhere.

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libinvariance_capi.so");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
