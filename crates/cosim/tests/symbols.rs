//! The shared library inside the FMU exports exactly the 34 FMI 2.0 CS functions
//! and the 75 of FMI 3.0 (the same library serves the `-fmi3.fmu` twin).

mod common;

use std::{collections::BTreeSet, io::Read};

use object::{Object, ObjectSymbol};

#[test]
fn d_exports_exactly_the_fmi2_cs_and_fmi3_functions() {
    let fmu = common::omib_fmu();
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut so = Vec::new();
    archive
        .by_name("binaries/linux64/OmibUpfc.so")
        .expect("binaries/linux64/OmibUpfc.so in the FMU")
        .read_to_end(&mut so)
        .unwrap();
    let file = object::File::parse(&*so).unwrap();
    let exported: BTreeSet<String> = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .map(|s| s.name().unwrap().to_owned())
        .filter(|n| !n.is_empty())
        .collect();
    let expected: BTreeSet<String> = fmu_export::FMI2_CS_FUNCTIONS
        .iter()
        .chain(fmu_export::FMI3_FUNCTIONS.iter())
        .map(|s| s.to_string())
        .collect();
    assert_eq!(expected.len(), 34 + 75);
    let extra: Vec<_> = exported.difference(&expected).collect();
    let missing: Vec<_> = expected.difference(&exported).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "extra exports {extra:?}, missing {missing:?}"
    );
}
