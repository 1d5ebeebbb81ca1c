//! Test support for FMU crates (feature `testing`, dev-dependencies only):
//! an allocator that counts allocations and can refuse large ones, and a
//! temporary folder.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// A global allocator that counts the current thread's allocations, to show
/// that a step does not touch the heap. Install it in a test binary with
/// `#[global_allocator] static A: CountingAlloc = CountingAlloc;`.
pub struct CountingAlloc;

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        if LIMIT.try_with(|l| layout.size() > l.get()).unwrap_or(false) {
            return std::ptr::null_mut();
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Allocations made so far by the current thread (under [`CountingAlloc`]).
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// Built with `--cfg fmu_export_count_allocations` (only by
/// crates/cosim/tests/every_fmu.rs, into its own target folder): the FMU
/// binary's allocator counts, and the test that loads the binary reads the
/// count of its thread with `fmu_export_allocations()`. A configuration flag
/// and not a feature, so that no feature combination gives an FMU crate's
/// tests a second global allocator.
#[cfg(fmu_export_count_allocations)]
mod counted_binary {
    #[global_allocator]
    static GLOBAL: super::CountingAlloc = super::CountingAlloc;

    #[unsafe(no_mangle)]
    pub extern "C" fn fmu_export_allocations() -> usize {
        super::allocations()
    }
}

/// A fresh directory, unique per process and call, removed on drop: for tests
/// that write wind files or C_P tables.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let unique = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("fmu_test_{}_{unique}_{name}", std::process::id()));
        std::fs::create_dir_all(&path).expect("create temp dir");
        TempDir(path)
    }
    /// Writes `contents` to `name` in the directory and returns its path.
    pub fn write(&self, name: &str, contents: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, contents).expect("write temp file");
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

thread_local! {
    static LIMIT: Cell<usize> = const { Cell::new(usize::MAX) };
}

/// Runs `f` with every single allocation of more than `bytes` bytes on this
/// thread failing (under [`CountingAlloc`]), as on a host short of memory:
/// shows that a large buffer is taken with `try_reserve` (an error) and not
/// with an infallible allocation (an abort of the process).
pub fn with_allocation_limit<T>(bytes: usize, f: impl FnOnce() -> T) -> T {
    struct Restore(usize);
    impl Drop for Restore {
        fn drop(&mut self) {
            let _ = LIMIT.try_with(|l| l.set(self.0));
        }
    }
    let _restore = Restore(LIMIT.with(|l| l.replace(bytes)));
    f()
}

/// Runs `f` on another thread and fails (instead of hanging) after 10 s: for the
/// tests that show a FIFO or a device as a file parameter is refused at once.
pub fn within_10_s<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(std::time::Duration::from_secs(10))
        .expect("the call hung for 10 s")
}

/// A named pipe at `path` (Debian's `mkfifo`).
#[cfg(unix)]
pub fn mkfifo(path: &std::path::Path) {
    let made = std::process::Command::new("mkfifo").arg(path).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo {}", path.display());
}
