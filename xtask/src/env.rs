//! Installs what the commands need: Debian packages (as root) and a Python venv in the repo.

use std::path::PathBuf;
use std::process::Command;

/// The workspace root (the parent of `xtask/`).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Every task's result: an error is a message for the user.
pub type Result<T> = std::result::Result<T, String>;

pub fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

/// Prints the start of a step, with the wall time since the first step of this task.
pub fn step(what: &str) {
    static STARTED: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    let t = STARTED.get_or_init(std::time::Instant::now).elapsed();
    println!("\n==> [{:>4.0} s] {what}", t.as_secs_f64());
}

pub fn run(cmd: &mut Command) -> Result<()> {
    let status = cmd
        .status()
        .map_err(|e| format!("cannot start {cmd:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{cmd:?} failed with {status}"))
    }
}

fn has_libtbb() -> bool {
    Command::new("ldconfig")
        .arg("-p")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("libtbb.so.12"))
        .unwrap_or(false)
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

/// libtbb12 (the ecospy master).
pub fn ensure_system_packages() -> Result<()> {
    ensure_debian_packages(&[("libtbb12", &has_libtbb)])
}

/// Whether `program` runs from PATH.
pub fn on_path(program: &str) -> bool {
    Command::new(program)
        .arg("--version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok()
}

/// Installs the Debian packages whose check fails: through apt when run as root,
/// otherwise an error with the one `apt-get` line to run.
pub fn ensure_debian_packages(packages: &[(&str, &dyn Fn() -> bool)]) -> Result<()> {
    let missing: Vec<&str> = packages
        .iter()
        .filter(|(_, present)| !present())
        .map(|(name, _)| *name)
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    if !is_root() {
        return Err(format!(
            "missing Debian packages {missing:?}; install them with\n    sudo apt-get update && sudo apt-get install -y {}",
            missing.join(" ")
        ));
    }
    step(&format!("installing Debian packages {}", missing.join(" ")));
    run(Command::new("apt-get").args(["update", "-qq"]))?;
    run(Command::new("apt-get")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(&missing)
        .env("DEBIAN_FRONTEND", "noninteractive"))
}

/// Adds the Rust targets rustup does not have yet.
pub fn ensure_rust_targets(targets: &[&str]) -> Result<()> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map_err(|e| {
            format!("cannot run rustup (needed to add the cross targets {targets:?}): {e}")
        })?;
    let installed = String::from_utf8_lossy(&installed.stdout);
    let missing: Vec<&str> = targets
        .iter()
        .copied()
        .filter(|t| !installed.lines().any(|l| l.trim() == *t))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    step(&format!("rustup target add {}", missing.join(" ")));
    run(Command::new("rustup")
        .args(["target", "add"])
        .args(&missing))
}

/// The venv's Python with one requirements file installed; reinstalls only when it changes.
pub fn ensure_venv_requirements(requirements: &std::path::Path) -> Result<PathBuf> {
    let py = ensure_bare_venv()?;
    let wanted = std::fs::read_to_string(requirements)
        .map_err(|e| format!("{}: {e}", requirements.display()))?;
    let name = requirements
        .strip_prefix(root())
        .unwrap_or(requirements)
        .to_string_lossy()
        .replace(['/', '\\'], "_");
    let stamp = root().join(".venv").join(format!(".installed.{name}"));
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(wanted.as_str()) {
        return Ok(py);
    }
    step(&format!(
        "Python packages of {} into .venv",
        requirements.display()
    ));
    run(Command::new(&py)
        .args(["-m", "pip", "install", "-q", "-r"])
        .arg(requirements))?;
    std::fs::write(&stamp, wanted).map_err(|e| e.to_string())?;
    Ok(py)
}

/// `.venv` in the repository (created with an up-to-date pip if missing).
fn ensure_bare_venv() -> Result<PathBuf> {
    let venv = root().join(".venv");
    let py = venv.join("bin/python");
    if py.exists() {
        return Ok(py);
    }
    step("Python venv .venv");
    let python = ["python3", "python"]
        .into_iter()
        .find(|p| Command::new(p).arg("--version").output().is_ok())
        .ok_or("no python3 on PATH: install Python 3.9 or newer (Debian: apt-get install python3 python3-venv)")?;
    run(Command::new(python).args(["-m", "venv"]).arg(&venv))
        .map_err(|e| format!("{e}\n(Debian: apt-get install python3-venv)"))?;
    run(Command::new(&py).args(["-m", "pip", "install", "-q", "--upgrade", "pip"]))?;
    Ok(py)
}

/// `.venv` with `tests/requirements.txt` (the test side and the study's figures).
pub fn ensure_venv() -> Result<PathBuf> {
    ensure_venv_requirements(&root().join("tests/requirements.txt"))
}
