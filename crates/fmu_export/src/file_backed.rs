//! A parameter that names a file (a wind record, a C_P table): the data parsed
//! from it, the stamp of its text, and the check a restored FMU state makes.

use crate::file_param::{read_text_file, resolve_resource_file, shown_path, FileError};
use crate::model::{Environment, ModelState};
use crate::state::{fnv1a, StateError, StateReader, StateWriter};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What a file held when it was read: FNV-1a 64 of its text (0 for none). A
/// model keeps it in its [`Model::State`](crate::Model::State), so that a
/// restored FMU state can refuse a file that changed since it was saved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FileStamp(u64);

impl ModelState for FileStamp {
    fn save(&self, w: &mut StateWriter) {
        w.u64(self.0)
    }
    fn load(r: &mut StateReader) -> Result<Self, StateError> {
        r.u64().map(FileStamp)
    }
}

/// The data of a file-valued parameter, shared between the clones (FMU states)
/// of an instance. It is read again only when the parameter's value or the
/// path it resolves to changes.
#[derive(Debug)]
pub struct FileBacked<T> {
    loaded: Option<Loaded<T>>,
}

#[derive(Debug)]
struct Loaded<T> {
    value: String,
    path: PathBuf,
    data: Arc<T>,
    stamp: FileStamp,
}

impl<T> Clone for FileBacked<T> {
    fn clone(&self) -> Self {
        Self {
            loaded: self.loaded.as_ref().map(|l| Loaded {
                value: l.value.clone(),
                path: l.path.clone(),
                data: Arc::clone(&l.data),
                stamp: l.stamp,
            }),
        }
    }
}

impl<T> Default for FileBacked<T> {
    fn default() -> Self {
        Self { loaded: None }
    }
}

impl<T> FileBacked<T> {
    /// Loads the file `value` names (relative paths against the FMU's
    /// resources), unless it is the one already loaded: the text is read with
    /// [`read_text_file`] (`read_error` words a refusal) and handed to `parse`.
    pub fn load(
        &mut self,
        parameter: &str,
        value: &str,
        env: &Environment,
        read_error: impl FnOnce(FileError, &Path) -> String,
        parse: impl FnOnce(&str, &Path) -> Result<T, String>,
    ) -> Result<&T, String> {
        let path = resolve_resource_file(parameter, value, env.resource_dir.as_deref())?;
        let same = self
            .loaded
            .as_ref()
            .is_some_and(|l| l.value == value && l.path == path);
        if !same {
            self.loaded = None;
            let text = read_text_file(&path).map_err(|e| read_error(e, &path))?;
            let data = parse(&text, &path)?;
            self.loaded = Some(Loaded {
                value: value.to_owned(),
                stamp: FileStamp(fnv1a(text.as_bytes())),
                path,
                data: Arc::new(data),
            });
        }
        Ok(self.get().expect("loaded above"))
    }

    /// Forgets the file (the parameter no longer names one).
    pub fn clear(&mut self) {
        self.loaded = None;
    }

    pub fn get(&self) -> Option<&T> {
        self.loaded.as_ref().map(|l| &*l.data)
    }

    /// The shared data, for a model that hands it on.
    pub fn shared(&self) -> Option<&Arc<T>> {
        self.loaded.as_ref().map(|l| &l.data)
    }

    pub fn stamp(&self) -> FileStamp {
        self.loaded
            .as_ref()
            .map_or(FileStamp::default(), |l| l.stamp)
    }

    /// Refuses a restored state whose file held other text than the one now loaded.
    pub fn check(&self, parameter: &str, saved: FileStamp) -> Result<(), String> {
        if saved == self.stamp() {
            return Ok(());
        }
        Err(match &self.loaded {
            Some(l) => format!(
                "parameter {parameter}: {} has changed since the FMU state was saved \
                 (its contents differ), so the state cannot be restored",
                shown_path(&l.path)
            ),
            None => format!(
                "parameter {parameter}: the state was saved with a file, but the parameter names none"
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(dir: &Path) -> Environment {
        Environment {
            resource_dir: Some(dir.to_path_buf()),
            ..Environment::default()
        }
    }

    #[test]
    fn reads_once_stamps_the_text_and_refuses_a_changed_file() {
        let dir = std::env::temp_dir().join(format!("file_backed_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.txt"), "1 2 3").unwrap();
        let mut f = FileBacked::<usize>::default();
        let parse = |t: &str, _: &Path| Ok(t.split_whitespace().count());
        let e = env(&dir);
        assert_eq!(
            *f.load("table", "a.txt", &e, |e, _| e.reason, parse)
                .unwrap(),
            3
        );
        let stamp = f.stamp();
        assert_eq!(stamp, FileStamp(fnv1a(b"1 2 3")));
        // Unchanged value: not read again (a changed file stays as loaded).
        std::fs::write(dir.join("a.txt"), "1 2").unwrap();
        assert_eq!(
            *f.load("table", "a.txt", &e, |e, _| e.reason, parse)
                .unwrap(),
            3
        );
        assert!(f.check("table", stamp).is_ok());
        // A fresh load (a restored state) sees the new text and refuses the old stamp.
        let mut g = FileBacked::<usize>::default();
        assert_eq!(
            *g.load("table", "a.txt", &e, |e, _| e.reason, parse)
                .unwrap(),
            2
        );
        let why = g.check("table", stamp).unwrap_err();
        assert!(
            why.contains("has changed since the FMU state was saved"),
            "{why}"
        );
        let missing = g
            .load(
                "table",
                "none.txt",
                &e,
                |e, p| format!("{}: {}", p.display(), e.reason),
                parse,
            )
            .unwrap_err();
        assert!(missing.contains("none.txt"), "{missing}");
        assert!(g.get().is_none(), "a refused file leaves nothing loaded");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
