//! The platforms an `.fmu` carries binaries for, and how each is cross-built here.
//!
//! | FMI 2.0 folder | file | built with | needs at most |
//! |---|---|---|---|
//! | `linux64`  | `<id>.so`    | `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17` | glibc 2.17 (RHEL 7, Ubuntu 14.04) |
//! | `win64`    | `<id>.dll`   | `cargo build --target x86_64-pc-windows-gnu`, MinGW-w64 linker | Windows 10 |
//! | `darwin64` | `<id>.dylib` | `cargo zigbuild rustc` for x86_64- and aarch64-apple-darwin, joined into one universal Mach-O | macOS 10.12 (x86_64), 11 (arm64) |
//!
//! zig (PyPI `ziglang`) and `cargo-zigbuild` (PyPI) come into the project venv;
//! the MinGW-w64 linker is Debian's `gcc-mingw-w64-x86-64`; the Rust targets are
//! added with rustup. zig's Mach-O linker ignores rustc's exported-symbols list,
//! so the darwin build is linked with fat LTO, which leaves only the FMI
//! functions and four runtime symbols global (see `tests/test_platforms.py`).

use crate::env::{self, cargo, run, step};
use crate::env::{root, Result};
use fmu_codegen::discover::FmuCrate;
use std::path::PathBuf;
use std::process::Command;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    Linux64,
    Win64,
    Darwin64,
}

/// Which binaries `cargo xtask bundle` builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platforms {
    /// All three FMI platforms (the default).
    All,
    /// `binaries/linux64` from the host's plain release build, for quick development.
    HostOnly,
}

impl Platforms {
    pub fn from_args(args: &[String]) -> Result<Self> {
        let mut p = Platforms::All;
        for a in args {
            match a.as_str() {
                "--host-only" => p = Platforms::HostOnly,
                other => {
                    return Err(format!(
                        "bundle: unknown option {other:?} (try --host-only)"
                    ))
                }
            }
        }
        Ok(p)
    }
}

pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

/// Rust targets the cross builds need.
const RUST_TARGETS: [&str; 4] = [
    "x86_64-unknown-linux-gnu",
    "x86_64-pc-windows-gnu",
    "x86_64-apple-darwin",
    "aarch64-apple-darwin",
];

pub const WINDOWS_TARGET: &str = "x86_64-pc-windows-gnu";
pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

impl Platform {
    /// The folder under `binaries/` (FMI 2.0 standard, section 2.1).
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// Where cargo leaves a crate's cdylib for this platform.
    pub fn built_file(self, c: &FmuCrate, platforms: Platforms) -> PathBuf {
        let target = root().join("target");
        match (self, platforms) {
            (Platform::Linux64, Platforms::HostOnly) => {
                target.join(format!("release/lib{}.so", c.crate_name))
            }
            (Platform::Linux64, Platforms::All) => target.join(format!(
                "x86_64-unknown-linux-gnu/release/lib{}.so",
                c.crate_name
            )),
            (Platform::Win64, _) => {
                target.join(format!("{WINDOWS_TARGET}/release/{}.dll", c.crate_name))
            }
            (Platform::Darwin64, _) => target.join(format!("darwin64/lib{}.dylib", c.crate_name)),
        }
    }

    /// The path inside the archive.
    pub fn archive_name(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.folder(),
            self.extension()
        )
    }

    /// The binaries of this platform in an FMI 3.0 archive: `(platform tuple,
    /// built file)` (FMI 3.0, section 2.5.1: one folder per architecture, so
    /// darwin's two thin dylibs rather than the universal one).
    pub fn fmi3_binaries(self, c: &FmuCrate, platforms: Platforms) -> Vec<(&'static str, PathBuf)> {
        match self {
            Platform::Linux64 => vec![("x86_64-linux", self.built_file(c, platforms))],
            Platform::Win64 => vec![("x86_64-windows", self.built_file(c, platforms))],
            Platform::Darwin64 => [
                ("x86_64-darwin", DARWIN_TARGETS[0]),
                ("aarch64-darwin", DARWIN_TARGETS[1]),
            ]
            .into_iter()
            .map(|(tuple, target)| {
                let file =
                    root().join(format!("target/{target}/release/lib{}.dylib", c.crate_name));
                (tuple, file)
            })
            .collect(),
        }
    }

    /// One line for the FMI 3.0 documentation's platform table, per tuple.
    pub fn fmi3_how_built(tuple: &str) -> &'static str {
        match tuple {
            "x86_64-linux" => Platform::Linux64.how_built(),
            "x86_64-windows" => Platform::Win64.how_built(),
            "x86_64-darwin" => {
                "x86_64 Mach-O for macOS 10.12+, linked by zig; checked structurally, not run"
            }
            "aarch64-darwin" => {
                "arm64 Mach-O for macOS 11+, linked by zig; checked structurally, not run"
            }
            _ => "",
        }
    }

    /// One line for the documentation's platform table.
    pub fn how_built(self) -> &'static str {
        match self {
            Platform::Linux64 => {
                "x86_64 ELF, linked by zig against glibc 2.17 symbol versions (RHEL 7, Ubuntu 14.04 and newer)"
            }
            Platform::Win64 => {
                "x86_64 PE DLL, MinGW-w64 linker (Windows 10 and newer); tested under wine against linux64"
            }
            Platform::Darwin64 => {
                "universal Mach-O (x86_64 for macOS 10.12+, arm64 for macOS 11+), linked by zig; checked structurally, not run"
            }
        }
    }
}

/// PATH with the venv's `bin` first: `cargo zigbuild` finds `cargo-zigbuild` there, and
/// cargo-zigbuild finds zig through the venv's `python3 -m ziglang`.
pub fn venv_path() -> String {
    let bin = root().join(".venv/bin");
    match std::env::var("PATH") {
        Ok(p) => format!("{}:{p}", bin.display()),
        Err(_) => bin.display().to_string(),
    }
}

/// Everything the cross builds need: Rust targets, MinGW-w64 (apt), zig and cargo-zigbuild (venv).
pub fn ensure_cross_tools() -> Result<()> {
    env::ensure_rust_targets(&RUST_TARGETS)?;
    env::ensure_debian_packages(&[("gcc-mingw-w64-x86-64", &|| env::on_path(MINGW_GCC))])?;
    env::ensure_venv_requirements(&root().join("xtask/requirements-build.txt"))?;
    Ok(())
}

/// Paths of the build machine (the checkout, cargo's registry, the toolchain) replaced in
/// the binaries' panic locations and debug info, so that no shipped file names them.
pub fn remap_path_flags() -> String {
    let cargo_home = std::env::var("CARGO_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            PathBuf::from(std::env::var("HOME").unwrap_or_default()).join(".cargo")
        });
    format!(
        "--remap-path-prefix={}=. --remap-path-prefix={}=cargo",
        root().display(),
        cargo_home.display()
    )
}

fn fmu_package_args(cmd: &mut Command, crates: &[FmuCrate]) {
    for c in crates {
        cmd.args(["-p", &c.crate_name]);
    }
}

/// Release builds of the FMU crates for linux64 (glibc 2.17), win64 and darwin64.
pub fn build_cross(crates: &[FmuCrate]) -> Result<()> {
    ensure_cross_tools()?;
    step("linux64: cargo zigbuild --target x86_64-unknown-linux-gnu.2.17 (glibc 2.17)");
    let mut cmd = Command::new(cargo());
    cmd.args([
        "zigbuild",
        "--release",
        "--target",
        "x86_64-unknown-linux-gnu.2.17",
    ])
    .env("PATH", venv_path())
    .env("RUSTFLAGS", remap_path_flags())
    .current_dir(root());
    fmu_package_args(&mut cmd, crates);
    run(&mut cmd)?;

    step("win64: cargo build --target x86_64-pc-windows-gnu (MinGW-w64 linker)");
    build_windows(
        &crates
            .iter()
            .map(|c| c.crate_name.as_str())
            .collect::<Vec<_>>(),
    )?;

    step("darwin64: cargo zigbuild rustc for x86_64- and aarch64-apple-darwin (fat LTO), joined into one universal Mach-O");
    for c in crates {
        build_darwin_universal(c)?;
    }
    Ok(())
}

const DARWIN_TARGETS: [&str; 2] = ["x86_64-apple-darwin", "aarch64-apple-darwin"];

/// One crate's cdylib for both macOS architectures, joined into `target/darwin64/`.
///
/// zig's Mach-O linker ignores the exported-symbols list rustc passes, so the link
/// is fat LTO, with which rustc itself internalizes every symbol it does not export.
/// rustc skips LTO for a crate that is also built as an rlib, hence `cargo rustc
/// --crate-type cdylib` per crate rather than one `cargo zigbuild` of all of them.
fn build_darwin_universal(c: &FmuCrate) -> Result<()> {
    let mut fat = fat_macho::FatWriter::new();
    for target in DARWIN_TARGETS {
        let mut cmd = Command::new(root().join(".venv/bin/cargo-zigbuild"));
        cmd.args([
            "rustc",
            "--release",
            "--target",
            target,
            "-p",
            &c.crate_name,
        ])
        .args(["--lib", "--crate-type", "cdylib"])
        .env("PATH", venv_path())
        .env("CARGO_PROFILE_RELEASE_LTO", "fat")
        .env("RUSTFLAGS", remap_path_flags())
        .current_dir(root());
        run(&mut cmd)?;
        let thin = root().join(format!("target/{target}/release/lib{}.dylib", c.crate_name));
        let bytes = std::fs::read(&thin).map_err(|e| format!("{}: {e}", thin.display()))?;
        fat.add(bytes).map_err(|e| {
            format!(
                "{}: not a Mach-O file fat-macho can join: {e}",
                thin.display()
            )
        })?;
    }
    let out = Platform::Darwin64.built_file(c, Platforms::All);
    std::fs::create_dir_all(out.parent().unwrap()).map_err(|e| e.to_string())?;
    let mut file = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    fat.write_to(&mut file)
        .map_err(|e| format!("{}: {e}", out.display()))
}

/// Release build of the given packages for x86_64-pc-windows-gnu.
pub fn build_windows(packages: &[&str]) -> Result<()> {
    let mut cmd = Command::new(cargo());
    cmd.args(["build", "--release", "--target", WINDOWS_TARGET])
        .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", MINGW_GCC)
        .env("RUSTFLAGS", remap_path_flags())
        .current_dir(root());
    for p in packages {
        cmd.args(["-p", p]);
    }
    run(&mut cmd)
}

/// Where the wine tests find the Windows master and the test-only DLL beside it.
pub fn wine_dir() -> PathBuf {
    root().join("target/wine")
}

/// The wine binary: Debian's wine64 package installs it outside PATH.
pub fn wine_binary() -> Option<PathBuf> {
    ["/usr/lib/wine/wine64", "/usr/bin/wine64", "/usr/bin/wine"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// The Windows build of the cosim master in `target/wine/`, with the test-only
/// `bcryptprimitives.dll` of `tests/wine/` that wine 8 lacks, for `tests/test_windows.py`.
pub fn windows_master() -> Result<()> {
    env::ensure_rust_targets(&[WINDOWS_TARGET])?;
    env::ensure_debian_packages(&[
        ("gcc-mingw-w64-x86-64", &|| env::on_path(MINGW_GCC)),
        ("wine64", &|| wine_binary().is_some()),
    ])?;
    step("win64: the cosim master for the wine tests (target/wine/cosim.exe)");
    build_windows(&["cosim"])?;
    let dir = wine_dir();
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let exe = root().join(format!("target/{WINDOWS_TARGET}/release/cosim.exe"));
    std::fs::copy(&exe, dir.join("cosim.exe")).map_err(|e| format!("{}: {e}", exe.display()))?;
    run(Command::new(MINGW_GCC)
        .args(["-shared", "-O2", "-o"])
        .arg(dir.join("bcryptprimitives.dll"))
        .arg(root().join("tests/wine/bcryptprimitives.c"))
        .arg("-ladvapi32"))
}
