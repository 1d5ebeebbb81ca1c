//! A small archive holding a huge modelDescription.xml is refused by `info`, `check` and
//! `run` with bounded memory. Alone in its test binary: it measures the process's peak
//! resident memory (VmHWM).

mod common;

use std::io::Write;

use common::{lit, write_description};
use cosim::{import::MAX_MODEL_DESCRIPTION_BYTES, ArchiveModel, ModelDescription, Plan, System};

/// Peak resident memory of this process in kB.
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// A 1 GiB modelDescription.xml (an FMI root and then whitespace), written in chunks.
fn bomb(path: &std::path::Path, lie_about_the_size: bool) {
    {
        let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .compression_level(Some(9))
            .large_file(false);
        zip.start_file("modelDescription.xml", opts).unwrap();
        zip.write_all(b"<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Bomb\" guid=\"x\">")
            .unwrap();
        let chunk = vec![b' '; 1 << 20];
        for _ in 0..1024 {
            zip.write_all(&chunk).unwrap();
        }
        zip.finish().unwrap();
    }
    if lie_about_the_size {
        // The central directory claims 1000 bytes uncompressed (the 32-bit field at offset
        // 24 of the central header, signature PK\1\2; no ZIP64 below 4 GiB).
        let mut bytes = std::fs::read(path).unwrap();
        let cd = bytes
            .windows(4)
            .rposition(|w| w == b"PK\x01\x02")
            .expect("a central directory header");
        let size = &mut bytes[cd + 24..cd + 28];
        assert_ne!(size, [0xff; 4], "no ZIP64 expected");
        size.copy_from_slice(&1000u32.to_le_bytes());
        std::fs::write(path, bytes).unwrap();
    }
}

#[test]
fn a_1_gib_model_description_in_a_small_archive_is_refused_with_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    for lie in [false, true] {
        let path = dir.path().join(format!("bomb{lie}.fmu"));
        bomb(&path, lie);
        let archive_bytes = std::fs::metadata(&path).unwrap().len();
        assert!(archive_bytes < 16 << 20, "{archive_bytes} bytes");
        let before = peak_rss_kb();
        let started = std::time::Instant::now();
        let info = ModelDescription::from_fmu(&path).expect_err("info refuses it");
        let desc = write_description(
            dir.path(),
            "bomb.toml",
            &format!(
                "[experiment]\nstop = 1.0\nstep = 0.5\n\n[[fmu]]\nname = \"b\"\npath = {}\n",
                lit(&path)
            ),
        );
        let check = Plan::from_file(&desc).expect_err("check refuses it");
        let run = System::from_file(&desc).err().expect("run refuses it");
        let after = peak_rss_kb();
        let seconds = started.elapsed().as_secs_f64();
        println!(
            "archive {archive_bytes} bytes, size {}: refused in {seconds:.2} s, peak RSS {before:?} -> {after:?} kB: {info}",
            if lie { "understated" } else { "declared" }
        );
        assert!(
            info.contains("modelDescription.xml")
                && (info.contains("at most")
                    || info.contains("larger than")
                    || info.contains("cannot read")),
            "{info}"
        );
        assert!(
            check[0].message.contains("modelDescription.xml"),
            "{}",
            check[0]
        );
        assert!(
            run[0].message.contains("modelDescription.xml"),
            "{}",
            run[0]
        );
        if let (Some(b), Some(a)) = (before, after) {
            // At most the limit (64 MiB) plus slack, never the 1 GiB.
            let bound_kb = (MAX_MODEL_DESCRIPTION_BYTES / 1024) * 3 / 2 + 32 * 1024;
            assert!(
                a.saturating_sub(b) < bound_kb,
                "peak RSS grew by {} kB",
                a - b
            );
        }
    }
}
