//! Compiles the variadic FMI logger callback (csrc/logger.c), see Cargo.toml.
fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .compile("cosim_fmi2_logger");
}
