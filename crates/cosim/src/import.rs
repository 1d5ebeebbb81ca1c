//! The master's own FMI 2.0 and FMI 3.0 Co-Simulation importer: the archive checks, a
//! bounded extraction, the shared library with its functions, and instances. The model
//! description's `fmiVersion` decides which standard's functions are resolved and called;
//! everything else (the archive, the checks, [`Instance`]'s methods) is the same.
//!
//! - [`Archive::open`] reads an `.fmu` without extracting it: every entry is checked (no
//!   symlink, no `..`, no absolute path, at most [`MAX_ARCHIVE_ENTRIES`]), and
//!   `modelDescription.xml` is read through a limit of [`MAX_MODEL_DESCRIPTION_BYTES`] and
//!   parsed by [`ModelDescription::from_bytes`]. [`Archive::check_loadable`] adds what loading
//!   needs (Co-Simulation, a `modelIdentifier` that is a C identifier, this platform's binary,
//!   at most [`MAX_EXTRACTED_BYTES`] to extract). `cosim check` runs both, so it refuses
//!   exactly the archives `run` would refuse short of loading the library.
//! - [`Library::load`] extracts only `modelDescription.xml`, `binaries/<platform>/` and
//!   `resources/` into a temporary folder (removed when the last user is dropped), loads the
//!   library and resolves all 34 FMI 2.0 functions, or the FMI 3.0 functions a
//!   Co-Simulation master calls, naming the missing ones.
//! - [`Library::instantiate`] makes an [`Instance`]; the FMU gets the extracted `resources`
//!   folder as a percent-encoded `file:` URI (FMI 2.0) or a path ending in a separator
//!   (FMI 3.0), and a logger that forwards to the `log` crate (see [`logger`]).
//!
//! An FMI 3.0 instance is driven as an FMI 2.0 one: [`Instance::setup_experiment`] keeps
//! the experiment for `fmi3EnterInitializationMode`, Float64/Int32/Boolean/String are
//! Real/Integer/Boolean/String, event mode is not used (`eventModeUsed = false`), and an
//! FMU that asks to terminate or returns early from `fmi3DoStep` fails the step.

mod api;
mod api3;
pub mod logger;

use std::{
    ffi::{c_char, c_void, CString},
    fmt,
    fs::File,
    io::Read,
    path::{Component, Path, PathBuf},
    sync::{
        atomic::{AtomicUsize, Ordering},
        Arc,
    },
};

pub use api::FMI2_CS_FUNCTIONS;
use api::{Api, CallbackFunctions, Pointer};
pub use api3::{FMI3_CS_REQUIRED, FMI3_FUNCTIONS};

use crate::model::{escape_control, quote, ModelDescription};

/// Largest `modelDescription.xml` read (64 MiB; the largest real ones are a few MiB).
pub const MAX_MODEL_DESCRIPTION_BYTES: u64 = 64 << 20;
/// Largest total of the extracted entries (4 GiB), counted as they are written.
pub const MAX_EXTRACTED_BYTES: u64 = 4 << 30;
/// Most entries an archive may have.
pub const MAX_ARCHIVE_ENTRIES: usize = 100_000;
/// Longest `modelIdentifier` (it becomes a file name and a C symbol prefix).
pub const MAX_MODEL_IDENTIFIER_CHARS: usize = 200;

/// The FMI 2.0 folder under `binaries/` for this platform.
pub const PLATFORM_FOLDER: Option<&str> = if cfg!(all(target_os = "linux", target_arch = "x86_64"))
{
    Some("linux64")
} else if cfg!(all(target_os = "linux", target_arch = "x86")) {
    Some("linux32")
} else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    Some("win64")
} else if cfg!(all(target_os = "windows", target_arch = "x86")) {
    Some("win32")
} else if cfg!(target_os = "macos") {
    Some("darwin64")
} else {
    None
};

/// The FMI 3.0 platform tuple under `binaries/` for this platform (FMI 3.0, section 2.5.1.1).
pub const PLATFORM_TUPLE: Option<&str> = if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    Some("x86_64-linux")
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    Some("aarch64-linux")
} else if cfg!(all(target_os = "linux", target_arch = "x86")) {
    Some("x86-linux")
} else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
    Some("x86_64-windows")
} else if cfg!(all(target_os = "windows", target_arch = "x86")) {
    Some("x86-windows")
} else if cfg!(all(target_os = "macos", target_arch = "x86_64")) {
    Some("x86_64-darwin")
} else if cfg!(all(target_os = "macos", target_arch = "aarch64")) {
    Some("aarch64-darwin")
} else {
    None
};

/// Whether a model description is FMI 3.0's (else FMI 2.0's: the reader accepts no other).
pub fn is_fmi3(model: &ModelDescription) -> bool {
    model.fmi_version.starts_with("3.")
}

/// The folder under `binaries/` of this platform in an archive of the model's standard.
fn platform_folder(model: &ModelDescription) -> Option<&'static str> {
    if is_fmi3(model) {
        PLATFORM_TUPLE
    } else {
        PLATFORM_FOLDER
    }
}

/// The shared library suffix of this platform (`.so`, `.dll`, `.dylib`).
pub const LIBRARY_SUFFIX: &str = std::env::consts::DLL_SUFFIX;

const FMI2_COSIMULATION: api::Fmi2Type = fmi2_abi::fmi2CoSimulation;

/// An `.fmu` archive whose entries and model description have been checked.
pub struct Archive {
    zip: zip::ZipArchive<File>,
    model: ModelDescription,
    names: Vec<String>,
}

/// Why an entry name is refused: `..`, absolute, a drive or a NUL.
fn entry_name_problem(name: &str) -> Option<&'static str> {
    if name.contains('\0') {
        return Some("contains NUL");
    }
    if name.starts_with('/') || name.starts_with('\\') {
        return Some("is an absolute path");
    }
    // Both separators: an archive written on Windows may use backslashes.
    let mut parts = name.split(['/', '\\']);
    if parts.clone().any(|p| p == "..") {
        return Some("contains ..");
    }
    if parts.next().is_some_and(|first| first.contains(':')) {
        return Some("starts with a drive or a scheme");
    }
    None
}

/// Is `s` a C identifier (`[A-Za-z_][A-Za-z0-9_]*`), as FMI 2.0 requires of
/// `modelIdentifier`?
pub fn is_c_identifier(s: &str) -> bool {
    let mut bytes = s.bytes();
    bytes
        .next()
        .is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

impl Archive {
    /// Open and check an archive and parse its model description.
    pub fn open(path: &Path) -> Result<Archive, String> {
        let file = File::open(path).map_err(|e| format!("cannot open: {e}"))?;
        let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("not a zip archive: {e}"))?;
        if zip.len() > MAX_ARCHIVE_ENTRIES {
            return Err(format!(
                "{} entries; at most {MAX_ARCHIVE_ENTRIES} are accepted",
                zip.len()
            ));
        }
        let mut names = Vec::with_capacity(zip.len());
        for i in 0..zip.len() {
            let entry = zip
                .by_index_raw(i)
                .map_err(|e| format!("entry #{}: {e}", i + 1))?;
            let name = entry.name().to_owned();
            if let Some(why) = entry_name_problem(&name) {
                return Err(format!("refused: the entry {} {why}", quote(&name)));
            }
            if entry.is_symlink() {
                return Err(format!(
                    "refused: the entry {} is a symbolic link",
                    quote(&name)
                ));
            }
            names.push(name);
        }
        let xml = {
            let entry = zip
                .by_name("modelDescription.xml")
                .map_err(|_| "the archive has no modelDescription.xml".to_string())?;
            if entry.size() > MAX_MODEL_DESCRIPTION_BYTES {
                return Err(format!(
                    "modelDescription.xml is {} bytes; at most {MAX_MODEL_DESCRIPTION_BYTES} are accepted",
                    entry.size()
                ));
            }
            // Through a limit: the size in the archive's directory may lie.
            let mut xml = Vec::new();
            entry
                .take(MAX_MODEL_DESCRIPTION_BYTES + 1)
                .read_to_end(&mut xml)
                .map_err(|e| format!("cannot read modelDescription.xml: {e}"))?;
            if xml.len() as u64 > MAX_MODEL_DESCRIPTION_BYTES {
                return Err(format!(
                    "modelDescription.xml is larger than {MAX_MODEL_DESCRIPTION_BYTES} bytes"
                ));
            }
            xml
        };
        let model =
            ModelDescription::from_bytes(&xml).map_err(|e| format!("modelDescription.xml: {e}"))?;
        Ok(Archive { zip, model, names })
    }

    pub fn model(&self) -> &ModelDescription {
        &self.model
    }

    /// The names of all entries, in archive order.
    pub fn entry_names(&self) -> &[String] {
        &self.names
    }

    /// Is this entry extracted for loading (the model description, this platform's
    /// binaries, the resources)?
    fn needed(model: &ModelDescription, name: &str) -> bool {
        name == "modelDescription.xml"
            || name.starts_with("resources/")
            || platform_folder(model).is_some_and(|p| {
                name.strip_prefix("binaries/")
                    .and_then(|rest| rest.strip_prefix(p))
                    .is_some_and(|rest| rest.starts_with('/'))
            })
    }

    /// Everything loading checks before extracting: a Co-Simulation interface whose
    /// `modelIdentifier` is a C identifier, this platform's binary, and at most
    /// [`MAX_EXTRACTED_BYTES`] to extract. Returns the binary's entry name.
    pub fn check_loadable(&mut self) -> Result<String, String> {
        let md = &self.model;
        let Some(id) = &md.cs_model_identifier else {
            return Err(format!(
                "not a Co-Simulation FMU (no <CoSimulation> element{})",
                if md.has_model_exchange {
                    "; it is Model Exchange only"
                } else {
                    ""
                }
            ));
        };
        if !is_c_identifier(id) || id.chars().count() > MAX_MODEL_IDENTIFIER_CHARS {
            return Err(format!(
                "modelIdentifier {} is not a C identifier of at most {MAX_MODEL_IDENTIFIER_CHARS} characters",
                quote(id)
            ));
        }
        let Some(binary) = md.binary_path() else {
            return Err(format!(
                "this platform has no FMI {} binaries folder",
                if is_fmi3(md) { "3.0" } else { "2.0" }
            ));
        };
        if !self.names.contains(&binary) {
            return Err(format!("no binary for this platform ({binary} is missing)"));
        }
        let mut total = 0u64;
        for i in 0..self.zip.len() {
            let entry = self.zip.by_index_raw(i).map_err(|e| e.to_string())?;
            if Self::needed(&self.model, entry.name()) {
                total = total.saturating_add(entry.size());
            }
        }
        if total > MAX_EXTRACTED_BYTES {
            return Err(format!(
                "{total} bytes to extract; at most {MAX_EXTRACTED_BYTES} are accepted"
            ));
        }
        Ok(binary)
    }

    /// Extract the needed entries into `dir`, counting the bytes actually written.
    fn extract(&mut self, dir: &Path) -> Result<(), String> {
        let mut total = 0u64;
        for i in 0..self.zip.len() {
            let mut entry = self.zip.by_index(i).map_err(|e| e.to_string())?;
            let name = entry.name().to_owned();
            if !Self::needed(&self.model, &name) {
                continue;
            }
            // Names were checked in `open`; the path is built from plain components only.
            let mut target = dir.to_path_buf();
            for part in name.split(['/', '\\']) {
                if !(part.is_empty() || part == ".") {
                    target.push(part);
                }
            }
            let write_error = |e: std::io::Error| format!("extracting {}: {e}", quote(&name));
            if entry.is_dir() || name.ends_with('/') {
                std::fs::create_dir_all(&target).map_err(write_error)?;
                continue;
            }
            if let Some(parent) = target.parent() {
                std::fs::create_dir_all(parent).map_err(write_error)?;
            }
            let mut out = File::create(&target).map_err(write_error)?;
            let budget = MAX_EXTRACTED_BYTES - total;
            let written =
                std::io::copy(&mut (&mut entry).take(budget + 1), &mut out).map_err(write_error)?;
            total += written;
            if written > budget {
                return Err(format!(
                    "more than {MAX_EXTRACTED_BYTES} bytes to extract; refused"
                ));
            }
        }
        Ok(())
    }
}

/// `path` as a `file:` URI: `file:///tmp/x/resources`, `file:///C:/x/resources`; every byte
/// other than ASCII letters, digits, `-._~/` (and the drive's `:`) is percent-encoded.
pub fn file_uri(path: &Path) -> String {
    let mut text = path.to_string_lossy().into_owned();
    if cfg!(windows) {
        // \\?\C:\x (a canonical path) -> C:\x; separators become '/'.
        if let Some(rest) = text.strip_prefix(r"\\?\") {
            text = rest.to_owned();
        }
        text = text.replace('\\', "/");
    }
    let mut uri = String::from("file://");
    if !text.starts_with('/') {
        uri.push('/');
    }
    for (i, b) in text.bytes().enumerate() {
        let drive_colon =
            i == 1 && b == b':' && text.as_bytes().first().is_some_and(u8::is_ascii_alphabetic);
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) || drive_colon {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

/// An FMU extracted into a temporary folder with its library loaded. Shared (`Arc`) by its
/// instances; the folder is removed when the last one is dropped.
/// The functions of one library: FMI 2.0's or FMI 3.0's.
enum Functions {
    Fmi2(Api),
    Fmi3(api3::Cs),
}

pub struct Library {
    model: ModelDescription,
    api: Functions,
    guid: CString,
    resource_uri: CString,
    /// FMI 3.0's `resourcePath`: the extracted folder, ending in a separator.
    resource_path: CString,
    archive_path: PathBuf,
    live_instances: AtomicUsize,
    // Dropped in this order: the library is unloaded before its folder is removed. It is
    // only held: `api` holds the function pointers into it.
    _library: libloading::Library,
    dir: tempfile::TempDir,
}

fn load_shared_library(path: &Path) -> Result<libloading::Library, libloading::Error> {
    #[cfg(windows)]
    {
        // Dependencies next to the DLL are found (LOAD_WITH_ALTERED_SEARCH_PATH).
        // SAFETY: loading runs the library's initializers: trusting the FMU's code is
        // what loading an FMU means.
        unsafe {
            libloading::os::windows::Library::load_with_flags(
                path,
                libloading::os::windows::LOAD_WITH_ALTERED_SEARCH_PATH,
            )
        }
        .map(libloading::Library::from)
    }
    #[cfg(not(windows))]
    {
        // SAFETY: as above, loading runs the FMU's initializers.
        unsafe { libloading::Library::new(path) }
    }
}

impl Library {
    /// Check, extract and load the FMU at `path`.
    pub fn load(path: &Path) -> Result<Arc<Library>, String> {
        let mut archive = Archive::open(path)?;
        let binary = archive.check_loadable()?;
        let dir = tempfile::Builder::new()
            .prefix("cosim-fmu-")
            .tempdir()
            .map_err(|e| format!("cannot create a temporary folder: {e}"))?;
        archive.extract(dir.path())?;
        let resources = dir.path().join("resources");
        std::fs::create_dir_all(&resources)
            .map_err(|e| format!("cannot create {}: {e}", resources.display()))?;
        let library_path: PathBuf = binary
            .split('/')
            .fold(dir.path().to_path_buf(), |p, c| p.join(c));
        debug_assert!(library_path
            .components()
            .all(|c| !matches!(c, Component::ParentDir)));
        let library = load_shared_library(&library_path).map_err(|e| {
            let e = e.to_string();
            // PythonFMU binaries use libpython without linking it.
            let hint = if e.contains("undefined symbol: _Py") || e.contains("undefined symbol: Py")
            {
                " (a PythonFMU FMU: load libpython first, e.g. LD_PRELOAD=libpython3.X.so.1.0)"
            } else {
                ""
            };
            format!("cannot load {binary}: {e}{hint}")
        })?;
        let api = if is_fmi3(&archive.model) {
            api3::Cs::resolve(&library).map(Functions::Fmi3).map_err(|missing| {
                format!(
                    "{binary} lacks {} of the {} FMI 3.0 functions a Co-Simulation master calls: {}",
                    missing.len(),
                    FMI3_CS_REQUIRED.len(),
                    missing.join(", ")
                )
            })?
        } else {
            Functions::Fmi2(Api::resolve(&library).map_err(|missing| {
                format!(
                    "{binary} lacks {} of the {} FMI 2.0 Co-Simulation functions: {}",
                    missing.len(),
                    FMI2_CS_FUNCTIONS.len(),
                    missing.join(", ")
                )
            })?)
        };
        let model = archive.model;
        let guid =
            CString::new(model.guid.as_str()).map_err(|_| "the guid contains NUL".to_string())?;
        let resource_uri = CString::new(file_uri(&resources))
            .map_err(|_| "the temporary folder's path contains NUL".to_string())?;
        let mut resource_path = resources.as_os_str().to_string_lossy().into_owned();
        resource_path.push(std::path::MAIN_SEPARATOR);
        let resource_path = CString::new(resource_path)
            .map_err(|_| "the temporary folder's path contains NUL".to_string())?;
        Ok(Arc::new(Library {
            model,
            api,
            guid,
            resource_uri,
            resource_path,
            archive_path: path.to_owned(),
            live_instances: AtomicUsize::new(0),
            _library: library,
            dir,
        }))
    }

    pub fn model(&self) -> &ModelDescription {
        &self.model
    }

    /// The temporary folder the FMU was extracted into.
    pub fn extracted_dir(&self) -> &Path {
        self.dir.path()
    }

    /// The `file:` URI of the extracted `resources` folder given to fmi2Instantiate.
    pub fn resource_uri(&self) -> &str {
        self.resource_uri.to_str().unwrap_or_default()
    }

    /// The standard whose functions this library's instances are driven through.
    pub fn fmi_version(&self) -> &str {
        &self.model.fmi_version
    }

    /// Instantiate for Co-Simulation (`fmi2Instantiate`, `fmi3InstantiateCoSimulation`).
    pub fn instantiate(
        self: &Arc<Self>,
        instance_name: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<Instance, String> {
        let c_name = CString::new(instance_name)
            .map_err(|_| format!("the instance name {} contains NUL", quote(instance_name)))?;
        let previous = self.live_instances.fetch_add(1, Ordering::SeqCst);
        // From here on the count is given back by Instance's Drop or below.
        let refuse = |message: String| {
            self.live_instances.fetch_sub(1, Ordering::SeqCst);
            Err(message)
        };
        if previous > 0 && self.model.can_be_instantiated_only_once_per_process {
            return refuse(format!(
                "{} declares canBeInstantiatedOnlyOncePerProcess and already has an instance; \
                 a second one is refused",
                self.archive_path.display()
            ));
        }
        let environment = Box::new(logger::Environment::new(instance_name));
        let environment_pointer = &*environment as *const logger::Environment as *mut c_void;
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(logger::logger_callback()),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: environment_pointer,
        });
        let component = match &self.api {
            // SAFETY: all pointers are valid C strings or live boxes that the Instance keeps
            // as long as the component exists.
            Functions::Fmi2(api) => unsafe {
                (api.instantiate)(
                    c_name.as_ptr(),
                    FMI2_COSIMULATION,
                    self.guid.as_ptr(),
                    self.resource_uri.as_ptr(),
                    &*callbacks,
                    visible as api::Fmi2Boolean,
                    logging_on as api::Fmi2Boolean,
                )
            },
            // SAFETY: as above; no intermediate variables, no intermediate update callback.
            Functions::Fmi3(api) => unsafe {
                (api.instantiate)(
                    c_name.as_ptr(),
                    self.guid.as_ptr(),
                    self.resource_path.as_ptr(),
                    visible as fmi3_abi::fmi3Boolean,
                    logging_on as fmi3_abi::fmi3Boolean,
                    fmi3_abi::fmi3False,
                    fmi3_abi::fmi3False,
                    std::ptr::null(),
                    0,
                    environment_pointer,
                    Some(logger::fmi3_log_message),
                    None,
                )
            },
        };
        if component.is_null() {
            let f = match self.api {
                Functions::Fmi2(_) => "fmi2Instantiate",
                Functions::Fmi3(_) => "fmi3InstantiateCoSimulation",
            };
            let (messages, _) = environment.take_messages();
            let said: Vec<String> = messages.iter().map(|m| m.text.clone()).collect();
            return refuse(if said.is_empty() {
                format!("{f} failed (returned NULL; see the FMU's log above)")
            } else {
                format!("{f} failed (returned NULL): {}", said.join(" | "))
            });
        }
        Ok(Instance {
            component,
            library: Arc::clone(self),
            states: Vec::new(),
            _callbacks: callbacks,
            environment,
            fatal: false,
            experiment: (None, 0.0, None),
            booleans: Vec::new(),
            terminate_requested: false,
            enumerations: match self.api {
                Functions::Fmi2(_) => Vec::new(),
                Functions::Fmi3(_) => {
                    let mut e: Vec<u32> = self
                        .model()
                        .variables
                        .iter()
                        .filter(|v| v.var_type == crate::VarType::Enumeration)
                        .map(|v| v.value_reference)
                        .collect();
                    e.sort_unstable();
                    e
                }
            },
        })
    }
}

extern "C" {
    // The C library's allocator, which FMI 2.0's allocateMemory and freeMemory mirror.
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// An fmi2Status other than fmi2OK and fmi2Warning, or an invalid value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Discard,
    Error,
    Fatal,
    Pending,
    /// Not an fmi2Status at all; also used for calls refused before reaching the FMU
    /// (mismatched lengths, a state from another instance).
    Invalid(i32),
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Invalid(v) => write!(f, "an invalid status ({v})"),
        }
    }
}

impl std::error::Error for Status {}

/// Ok for fmi2OK and fmi2Warning.
fn check(status: api::Fmi2Status) -> Result<(), Status> {
    match status {
        0 | 1 => Ok(()),
        2 => Err(Status::Discard),
        3 => Err(Status::Error),
        4 => Err(Status::Fatal),
        5 => Err(Status::Pending),
        other => Err(Status::Invalid(other as i32)),
    }
}

/// A call refused before it reaches the FMU.
const REFUSED: Status = Status::Invalid(-1);

/// A saved FMU state (`fmi2FMUstate`) of one [`Instance`]; freed with it or by
/// [`Instance::free_fmu_state`].
#[derive(Debug)]
pub struct FmuState {
    pointer: Pointer,
    owner: *const logger::Environment,
}

/// One Co-Simulation instance. Dropping it frees its FMU states and the instance.
pub struct Instance {
    component: Pointer,
    library: Arc<Library>,
    /// States handed out and not freed yet.
    states: Vec<Pointer>,
    _callbacks: Box<CallbackFunctions>,
    environment: Box<logger::Environment>,
    /// A call returned fmi2Fatal: no further call reaches the FMU, fmi2FreeInstance included.
    fatal: bool,
    /// FMI 3.0: the experiment of [`Instance::setup_experiment`] (tolerance, start,
    /// stop), given to `fmi3EnterInitializationMode`.
    experiment: (Option<f64>, f64, Option<f64>),
    /// FMI 3.0: the one-byte Booleans of a get or set, converted from and to `i32`.
    booleans: Vec<fmi3_abi::fmi3Boolean>,
    /// FMI 3.0: a step returned `terminateSimulation = true` (until the next reset).
    terminate_requested: bool,
    /// FMI 3.0: the value references of the Enumerations (sorted), which the
    /// Integer calls route through fmi3GetInt64/fmi3SetInt64.
    enumerations: Vec<u32>,
}

// SAFETY: FMI 2.0 allows an instance to be used from another thread as long as calls
// are not concurrent, which `&mut self` on every call guarantees.
unsafe impl Send for Instance {}

/// The status of an FMI 3.0 call as FMI 2.0's (the same numbers; no fmi3Pending exists).
fn check3(status: fmi3_abi::fmi3Status) -> Result<(), Status> {
    match status {
        0..=4 => check(status as api::Fmi2Status),
        other => Err(Status::Invalid(other)),
    }
}

macro_rules! get_set {
    ($get:ident, $set:ident, $get3:ident, $set3:ident, $t:ty) => {
        get_set!($get, $set, $get, $set, $get3, $set3, $t);
    };
    ($get:ident, $set:ident, $get2:ident, $set2:ident, $get3:ident, $set3:ident, $t:ty) => {
        /// fmi2Get... / fmi3Get...: `values[i]` of `vrs[i]` (equal lengths or refused).
        pub fn $get(&mut self, vrs: &[u32], values: &mut [$t]) -> Result<(), Status> {
            if vrs.len() != values.len() {
                return Err(REFUSED);
            }
            match &self.library.api {
                // SAFETY: both buffers hold vrs.len() elements.
                Functions::Fmi2(api) => check(unsafe {
                    (api.$get2)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
                }),
                // SAFETY: as above, scalars: nValues = nValueReferences.
                Functions::Fmi3(api) => check3(unsafe {
                    (api.$get3)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_mut_ptr(),
                        values.len(),
                    )
                }),
            }
        }

        /// fmi2Set... / fmi3Set...: `vrs[i]` to `values[i]` (equal lengths or refused).
        pub fn $set(&mut self, vrs: &[u32], values: &[$t]) -> Result<(), Status> {
            if vrs.len() != values.len() {
                return Err(REFUSED);
            }
            match &self.library.api {
                // SAFETY: both buffers hold vrs.len() elements.
                Functions::Fmi2(api) => check(unsafe {
                    (api.$set2)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
                }),
                // SAFETY: as above, scalars: nValues = nValueReferences.
                Functions::Fmi3(api) => check3(unsafe {
                    (api.$set3)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        values.as_ptr(),
                        values.len(),
                    )
                }),
            }
        }
    };
}

/// `call(fmi2 function)` or `call3(fmi3 function)` with the component, by the library's
/// standard.
macro_rules! dispatch {
    ($self:ident, $fmi2:ident($($a2:expr),*), $fmi3:ident($($a3:expr),*)) => {
        match &$self.library.api {
            // SAFETY: a live component and the arguments the standard's function takes.
            Functions::Fmi2(api) => check(unsafe { (api.$fmi2)($self.component $(, $a2)*) }),
            // SAFETY: as above.
            Functions::Fmi3(api) => check3(unsafe { (api.$fmi3)($self.component $(, $a3)*) }),
        }
    };
}

impl Instance {
    /// Record that a call returned fmi2Fatal: the FMI 2.0 standard allows no further call,
    /// so dropping the instance will not call fmi2FreeInstance (its memory is left to the
    /// process's end).
    /// The FMU's log messages since the last call (at most
    /// [`logger::KEPT_MESSAGES`], oldest first) and how many older ones were dropped.
    pub fn take_messages(&self) -> (Vec<logger::Message>, u64) {
        self.environment.take_messages()
    }

    pub fn mark_fatal(&mut self) {
        self.fatal = true;
    }

    /// Whether [`Instance::mark_fatal`] was called.
    pub fn is_fatal(&self) -> bool {
        self.fatal
    }

    pub fn name(&self) -> &str {
        &self.environment.instance_name
    }

    pub fn library(&self) -> &Arc<Library> {
        &self.library
    }

    /// fmi2SetupExperiment; for FMI 3.0 the experiment is kept for
    /// `fmi3EnterInitializationMode`, which takes it.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), Status> {
        match &self.library.api {
            // SAFETY: plain values.
            Functions::Fmi2(api) => check(unsafe {
                (api.setup_experiment)(
                    self.component,
                    tolerance.is_some() as api::Fmi2Boolean,
                    tolerance.unwrap_or(0.0),
                    start,
                    stop.is_some() as api::Fmi2Boolean,
                    stop.unwrap_or(0.0),
                )
            }),
            Functions::Fmi3(_) => {
                self.experiment = (tolerance, start, stop);
                Ok(())
            }
        }
    }

    /// fmi2EnterInitializationMode / fmi3EnterInitializationMode (with the experiment).
    pub fn enter_initialization_mode(&mut self) -> Result<(), Status> {
        let (tolerance, start, stop) = self.experiment;
        dispatch!(
            self,
            enter_initialization_mode(),
            enter_initialization_mode(
                tolerance.is_some() as fmi3_abi::fmi3Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi3_abi::fmi3Boolean,
                stop.unwrap_or(0.0)
            )
        )
    }

    /// fmi2ExitInitializationMode / fmi3ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Result<(), Status> {
        dispatch!(self, exit_initialization_mode(), exit_initialization_mode())
    }

    /// fmi2Terminate / fmi3Terminate.
    pub fn terminate(&mut self) -> Result<(), Status> {
        dispatch!(self, terminate(), terminate())
    }

    /// fmi2Reset / fmi3Reset.
    pub fn reset(&mut self) -> Result<(), Status> {
        self.terminate_requested = false;
        dispatch!(self, reset(), reset())
    }

    /// The name of the function behind `fmi2_name`'s operation in this instance's
    /// standard (for messages: `fmi2DoStep` is `fmi3DoStep` for an FMI 3.0 FMU).
    pub fn call_name(&self, fmi2_name: &'static str) -> &'static str {
        if matches!(self.library.api, Functions::Fmi2(_)) {
            return fmi2_name;
        }
        match fmi2_name {
            "fmi2Reset" => "fmi3Reset",
            "fmi2Set* (parameter)" => "fmi3Set* (parameter)",
            "fmi2Set* (initialization)" => "fmi3Set* (initialization)",
            "fmi2SetReal" => "fmi3SetFloat64",
            "fmi2SetInteger" => "fmi3SetInt32",
            "fmi2SetBoolean" => "fmi3SetBoolean",
            "fmi2GetReal" => "fmi3GetFloat64",
            "fmi2GetInteger" => "fmi3GetInt32",
            "fmi2GetBoolean" => "fmi3GetBoolean",
            // FMI 3.0 has no fmi3SetupExperiment: the experiment goes with this call.
            "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => "fmi3EnterInitializationMode",
            "fmi2ExitInitializationMode" => "fmi3ExitInitializationMode",
            "fmi2DoStep" => "fmi3DoStep",
            "fmi2Terminate" => "fmi3Terminate",
            other => other,
        }
    }

    /// Whether an FMI 3.0 step asked to end the simulation (`terminateSimulation`); the
    /// master ends the run after that step, as at its stop time.
    pub fn terminate_requested(&self) -> bool {
        self.terminate_requested
    }

    /// fmi2DoStep / fmi3DoStep from `t` over `h`. An FMI 3.0 FMU that returns early
    /// (which `earlyReturnAllowed = false` forbids) fails the step, with the reason
    /// logged; one that asks to terminate completed the step and is marked
    /// ([`Instance::terminate_requested`]); `eventHandlingNeeded` is informative without
    /// event mode.
    pub fn do_step(&mut self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> Result<(), Status> {
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, t);
        dispatch!(
            self,
            do_step(t, h, no_set_fmu_state_prior as api::Fmi2Boolean),
            do_step(
                t,
                h,
                no_set_fmu_state_prior as fmi3_abi::fmi3Boolean,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last
            )
        )?;
        let name = || escape_control(&self.environment.instance_name).into_owned();
        if terminate != 0 {
            log::info!(target: &name(), "fmi3DoStep from t = {t}: the FMU asks to terminate the simulation (at t = {last})");
            self.terminate_requested = true;
        }
        if early != 0 {
            log::error!(target: &name(), "fmi3DoStep from t = {t}: the FMU returned early at t = {last} though earlyReturnAllowed is false");
            return Err(Status::Error);
        }
        Ok(())
    }

    get_set!(get_real, set_real, get_float64, set_float64, f64);
    get_set!(
        get_int32_only,
        set_int32_only,
        get_integer,
        set_integer,
        get_int32,
        set_int32,
        i32
    );

    /// fmi2GetInteger, or in FMI 3.0 fmi3GetInt32 and for Enumerations
    /// fmi3GetInt64 (one call per variable then).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), Status> {
        if self.enumerations.is_empty()
            || !vrs
                .iter()
                .any(|v| self.enumerations.binary_search(v).is_ok())
        {
            return self.get_int32_only(vrs, values);
        }
        if vrs.len() != values.len() {
            return Err(REFUSED);
        }
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            if self.enumerations.binary_search(vr).is_err() {
                self.get_int32_only(std::slice::from_ref(vr), std::slice::from_mut(value))?;
                continue;
            }
            let Functions::Fmi3(api) = &self.library.api else {
                return Err(REFUSED);
            };
            let get = api.get_int64.ok_or(REFUSED)?;
            let mut x = 0i64;
            // SAFETY: one reference, one value.
            check3(unsafe { get(self.component, vr, 1, &mut x, 1) })?;
            *value = i32::try_from(x).map_err(|_| REFUSED)?;
        }
        Ok(())
    }

    /// fmi2SetInteger, or in FMI 3.0 fmi3SetInt32 and for Enumerations fmi3SetInt64.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Status> {
        if self.enumerations.is_empty()
            || !vrs
                .iter()
                .any(|v| self.enumerations.binary_search(v).is_ok())
        {
            return self.set_int32_only(vrs, values);
        }
        if vrs.len() != values.len() {
            return Err(REFUSED);
        }
        for (vr, value) in vrs.iter().zip(values) {
            if self.enumerations.binary_search(vr).is_err() {
                self.set_int32_only(std::slice::from_ref(vr), std::slice::from_ref(value))?;
                continue;
            }
            let Functions::Fmi3(api) = &self.library.api else {
                return Err(REFUSED);
            };
            let set = api.set_int64.ok_or(REFUSED)?;
            let x = i64::from(*value);
            // SAFETY: one reference, one value.
            check3(unsafe { set(self.component, vr, 1, &x, 1) })?;
        }
        Ok(())
    }

    /// fmi2GetBoolean / fmi3GetBoolean (FMI 3.0's one-byte Booleans as 0 and 1).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), Status> {
        if vrs.len() != values.len() {
            return Err(REFUSED);
        }
        match &self.library.api {
            // SAFETY: both buffers hold vrs.len() elements.
            Functions::Fmi2(api) => check(unsafe {
                (api.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
            }),
            Functions::Fmi3(api) => {
                self.booleans.clear();
                self.booleans.resize(vrs.len(), 0);
                // SAFETY: both buffers hold vrs.len() elements.
                check3(unsafe {
                    (api.get_boolean)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        self.booleans.as_mut_ptr(),
                        vrs.len(),
                    )
                })?;
                for (v, b) in values.iter_mut().zip(&self.booleans) {
                    *v = (*b != 0) as i32;
                }
                Ok(())
            }
        }
    }

    /// fmi2SetBoolean / fmi3SetBoolean (any non-zero value true).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Status> {
        if vrs.len() != values.len() {
            return Err(REFUSED);
        }
        match &self.library.api {
            // SAFETY: both buffers hold vrs.len() elements.
            Functions::Fmi2(api) => check(unsafe {
                (api.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            Functions::Fmi3(api) => {
                self.booleans.clear();
                self.booleans.extend(values.iter().map(|&v| (v != 0) as u8));
                // SAFETY: both buffers hold vrs.len() elements.
                check3(unsafe {
                    (api.set_boolean)(
                        self.component,
                        vrs.as_ptr(),
                        vrs.len(),
                        self.booleans.as_ptr(),
                        vrs.len(),
                    )
                })
            }
        }
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[CString]) -> Result<(), Status> {
        if vrs.len() != values.len() {
            return Err(REFUSED);
        }
        let pointers: Vec<*const c_char> = values.iter().map(|s| s.as_ptr()).collect();
        // Both buffers hold vrs.len() elements; the strings outlive the call.
        dispatch!(
            self,
            set_string(vrs.as_ptr(), vrs.len(), pointers.as_ptr()),
            set_string(vrs.as_ptr(), vrs.len(), pointers.as_ptr(), pointers.len())
        )
    }

    /// fmi2GetString, copied (each value at most 1 MiB, then cut).
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, Status> {
        let mut pointers: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        let n = pointers.len();
        // Both buffers hold vrs.len() elements.
        dispatch!(
            self,
            get_string(vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr()),
            get_string(vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr(), n)
        )?;
        Ok(pointers
            .iter()
            .map(|&p| {
                if p.is_null() {
                    return String::new();
                }
                // SAFETY: the FMU returned C strings valid until its next call.
                let s = unsafe { std::ffi::CStr::from_ptr(p) }.to_bytes();
                String::from_utf8_lossy(&s[..s.len().min(1 << 20)]).into_owned()
            })
            .collect())
    }

    /// fmi2GetFMUstate: a new saved state.
    pub fn get_fmu_state(&mut self) -> Result<FmuState, Status> {
        let mut state: Pointer = std::ptr::null_mut();
        // A NULL state asks the FMU for a new one.
        dispatch!(self, get_fmu_state(&mut state), get_fmu_state(&mut state))?;
        self.adopt(state)
    }

    fn adopt(&mut self, state: Pointer) -> Result<FmuState, Status> {
        if state.is_null() {
            return Err(Status::Error);
        }
        self.states.push(state);
        Ok(FmuState {
            pointer: state,
            owner: &*self.environment,
        })
    }

    fn owns(&self, state: &FmuState) -> bool {
        std::ptr::eq(state.owner, &*self.environment) && self.states.contains(&state.pointer)
    }

    /// fmi2SetFMUstate (a state of this instance only).
    pub fn set_fmu_state(&mut self, state: &FmuState) -> Result<(), Status> {
        if !self.owns(state) {
            return Err(REFUSED);
        }
        // A live state of this component.
        dispatch!(
            self,
            set_fmu_state(state.pointer),
            set_fmu_state(state.pointer)
        )
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, state: FmuState) -> Result<(), Status> {
        if !self.owns(&state) {
            return Err(REFUSED);
        }
        self.states.retain(|&s| s != state.pointer);
        let mut pointer = state.pointer;
        // A live state of this component, freed once.
        dispatch!(
            self,
            free_fmu_state(&mut pointer),
            free_fmu_state(&mut pointer)
        )
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> Result<Vec<u8>, Status> {
        if !self.owns(state) {
            return Err(REFUSED);
        }
        let mut size = 0usize;
        // A live state of this component.
        dispatch!(
            self,
            serialized_fmu_state_size(state.pointer, &mut size),
            serialized_fmu_state_size(state.pointer, &mut size)
        )?;
        let mut bytes = Vec::new();
        bytes.try_reserve_exact(size).map_err(|_| Status::Error)?;
        bytes.resize(size, 0u8);
        // The buffer holds `size` bytes.
        dispatch!(
            self,
            serialize_fmu_state(state.pointer, bytes.as_mut_ptr() as *mut c_char, size),
            serialize_fmu_state(state.pointer, bytes.as_mut_ptr(), size)
        )?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate: a new state of this instance.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<FmuState, Status> {
        let mut state: Pointer = std::ptr::null_mut();
        // The buffer holds bytes.len() bytes.
        dispatch!(
            self,
            deserialize_fmu_state(bytes.as_ptr() as *const c_char, bytes.len(), &mut state),
            deserialize_fmu_state(bytes.as_ptr(), bytes.len(), &mut state)
        )?;
        self.adopt(state)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.fatal {
            // Not freed: its slot stays taken.
            return;
        }
        for mut state in std::mem::take(&mut self.states) {
            // Live states of this component, each freed once.
            let _ = dispatch!(self, free_fmu_state(&mut state), free_fmu_state(&mut state));
        }
        match &self.library.api {
            // SAFETY: the component is freed once; the callbacks and environment outlive it.
            Functions::Fmi2(api) => unsafe { (api.free_instance)(self.component) },
            // SAFETY: as above.
            Functions::Fmi3(api) => unsafe { (api.free_instance)(self.component) },
        }
        self.library.live_instances.fetch_sub(1, Ordering::SeqCst);
    }
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name())
            .field("model", &self.library.model.model_name)
            .finish()
    }
}

/// What the importer adds to a model description: reading it out of an archive,
/// and the path of this platform's library inside it.
pub trait ArchiveModel: Sized {
    /// Reads `modelDescription.xml` out of an `.fmu` archive (nothing is extracted or
    /// loaded), with the archive checks of [`Archive::open`]; also returns the entry names.
    fn from_fmu(path: &Path) -> Result<(Self, Vec<String>), String>;
    /// Path of this platform's shared library inside the archive (the FMI 2.0 or 3.0
    /// layout, by the model's version), if the FMU has a Co-Simulation interface and this
    /// platform has a folder name in that standard.
    fn binary_path(&self) -> Option<String>;
}

impl ArchiveModel for ModelDescription {
    fn from_fmu(path: &Path) -> Result<(Self, Vec<String>), String> {
        let archive = Archive::open(path)?;
        Ok((archive.model().clone(), archive.entry_names().to_vec()))
    }

    fn binary_path(&self) -> Option<String> {
        let id = self.cs_model_identifier.as_ref()?;
        let folder = platform_folder(self)?;
        Some(format!("binaries/{folder}/{id}{LIBRARY_SUFFIX}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_names() {
        assert_eq!(entry_name_problem("resources/a.txt"), None);
        assert!(entry_name_problem("../x").is_some());
        assert!(entry_name_problem("resources/../../x").is_some());
        assert!(entry_name_problem("resources\\..\\x").is_some());
        assert!(entry_name_problem("/etc/passwd").is_some());
        assert!(entry_name_problem("C:/x").is_some());
    }

    #[test]
    fn c_identifiers() {
        assert!(is_c_identifier("OmibUpfc"));
        assert!(is_c_identifier("_a1"));
        assert!(!is_c_identifier(""));
        assert!(!is_c_identifier("1a"));
        assert!(!is_c_identifier("/usr/lib/x"));
        assert!(!is_c_identifier("a-b"));
    }

    #[test]
    fn file_uris_are_percent_encoded() {
        if cfg!(windows) {
            assert_eq!(file_uri(Path::new(r"C:\a b\r")), "file:///C:/a%20b/r");
        } else {
            assert_eq!(
                file_uri(Path::new("/tmp/a b/ü%")),
                "file:///tmp/a%20b/%C3%BC%25"
            );
        }
    }
}
