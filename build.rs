//! Compiles the C shim that gives FMUs a printf-style (variadic) logger callback,
//! which stable Rust cannot define itself.

fn main() {
    println!("cargo::rerun-if-changed=src/fmi/logger.c");
    cc::Build::new()
        .file("src/fmi/logger.c")
        .warnings(true)
        .compile("mfde_fmi_logger");
}
