//! Which crates are FMUs: the one discovery xtask and the tests share.
//!
//! An FMU crate is a folder `fmus/<dir>` whose `Cargo.toml` names its model in
//! `[package.metadata.fmu] model-identifier`, with `modelDescription/<Id>.xml`
//! beside it in the workspace.

use std::path::{Path, PathBuf};

/// One FMU crate of the workspace.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FmuCrate {
    /// The package name (`cargo build -p <crate_name>`).
    pub crate_name: String,
    /// `fmus/<dir>`.
    pub dir: PathBuf,
    pub model_identifier: String,
    /// `modelDescription/<Id>.xml`, the source of truth of its variables.
    pub xml: PathBuf,
}

/// The FMU crates below `workspace/fmus`, sorted by folder. A crate without
/// the metadata is not an FMU; one with it but without its XML is an error.
pub fn fmu_crates(workspace: &Path) -> Result<Vec<FmuCrate>, String> {
    let fmus = workspace.join("fmus");
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&fmus)
        .map_err(|e| format!("{}: {e}", fmus.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for dir in dirs {
        let manifest = dir.join("Cargo.toml");
        let text = std::fs::read_to_string(&manifest)
            .map_err(|e| format!("{}: {e}", manifest.display()))?;
        let table: toml::Table = text
            .parse()
            .map_err(|e| format!("{}: {e}", manifest.display()))?;
        let package = table.get("package");
        let name = package.and_then(|p| p.get("name")).and_then(|n| n.as_str());
        let id = package
            .and_then(|p| p.get("metadata"))
            .and_then(|m| m.get("fmu"))
            .and_then(|f| f.get("model-identifier"))
            .and_then(|i| i.as_str());
        let (Some(name), Some(id)) = (name, id) else {
            continue;
        };
        let xml = workspace.join("modelDescription").join(format!("{id}.xml"));
        if !xml.is_file() {
            return Err(format!(
                "{} declares the FMU {id}, but {} does not exist",
                manifest.display(),
                xml.display()
            ));
        }
        out.push(FmuCrate {
            crate_name: name.to_owned(),
            dir,
            model_identifier: id.to_owned(),
            xml,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_every_fmu_of_the_workspace_with_its_xml() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let crates = fmu_crates(&root).unwrap();
        let ids: Vec<&str> = crates.iter().map(|c| c.model_identifier.as_str()).collect();
        for id in [
            "Gain",
            "WindTurbine",
            "PowerFlowController",
            "OmibUpfc",
            "FirstOrderLag",
        ] {
            assert!(ids.contains(&id), "{id} in {ids:?}");
        }
        let xmls = std::fs::read_dir(root.join("modelDescription"))
            .unwrap()
            .count();
        assert_eq!(crates.len(), xmls, "one crate per modelDescription XML");
        let gain = crates
            .iter()
            .find(|c| c.model_identifier == "Gain")
            .unwrap();
        assert_eq!(gain.crate_name, "gain");
        assert!(gain.dir.ends_with("fmus/gain"));
    }
}
