//! The identity of the FMU archives a Simulator's plan was read from, checked before
//! every run: an archive replaced on disk (another FMU under the same name) would
//! otherwise be loaded with the old plan's value references and give wrong values.

use std::path::{Path, PathBuf};

use cosim::Plan;

/// What identifies a file's content without reading it: device, inode, size,
/// modification and status-change times (a rename onto the path gives a new inode, a
/// rewrite in place a new mtime and ctime).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    path: PathBuf,
    stamp: Option<(u64, u64, u64, i128, i128)>,
}

fn stamp(path: &Path) -> Option<(u64, u64, u64, i128, i128)> {
    let meta = std::fs::metadata(path).ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let ns = |s: i64, n: i64| i128::from(s) * 1_000_000_000 + i128::from(n);
        Some((
            meta.dev(),
            meta.ino(),
            meta.size(),
            ns(meta.mtime(), meta.mtime_nsec()),
            ns(meta.ctime(), meta.ctime_nsec()),
        ))
    }
    #[cfg(not(unix))]
    {
        let modified = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos() as i128);
        Some((0, 0, meta.len(), modified, 0))
    }
}

/// The identities of the plan's FMU archives, in its order.
pub fn of_plan(plan: &Plan) -> Vec<Identity> {
    plan.fmus
        .iter()
        .map(|f| Identity {
            path: f.path.clone(),
            stamp: stamp(&f.path),
        })
        .collect()
}

/// The first archive whose identity changed, as a message.
pub fn changed(known: &[Identity]) -> Option<String> {
    known.iter().find(|i| stamp(&i.path) != i.stamp).map(|i| {
        format!(
            "{}: the FMU changed on disk since this Simulator read its description \
             (another file, size or modification time); its plan would not fit it. \
             Create a new Simulator to run the new FMU",
            i.path.display()
        )
    })
}
