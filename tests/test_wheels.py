"""The master's wheels in dist/ (`cargo xtask dist`), read structurally: for Linux, Windows
(cross-built for x86_64-pc-windows-gnu) and macOS (universal2, linked by zig).

Each is one abi3 wheel (cp39-abi3: every CPython >= 3.9 of its platform): its tags, its
RECORD, the Python wrapper, the stub and py.typed beside the extension module, and the module
itself read with LIEF: it exports `PyInit__hsspfc_cosim` and links the stable ABI only (on
Windows it imports python3.dll, never a versioned python3X.dll; on Linux and macOS it needs
no libpython, the interpreter provides the symbols), and only system libraries besides.

No Windows or macOS Python runs here (wine has none, and the machine reaches no source of
one), so these structural checks are the Windows and macOS wheels' test; the Linux wheel is
also installed and run by tests/test_dist.py. Skipped when dist/ has no wheel of a platform.
"""

import base64
import hashlib
import re
import zipfile
from pathlib import Path

import lief
import pytest

from conftest import ROOT

DIST = ROOT / "dist"
MODULE = "_hsspfc_cosim"
PY_INIT = f"PyInit_{MODULE}"

# The DLLs of a Windows 10 installation the module may import (api-ms-win-* are its API
# sets), and python3.dll, which every CPython >= 3.2 for Windows ships beside pythonXY.dll.
WINDOWS_SYSTEM_DLLS = {
    "kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll",
    "bcryptprimitives.dll", "advapi32.dll", "shell32.dll", "ole32.dll", "user32.dll",
}

# What a platform's wheel is called and holds: (wheel file pattern, platform tag pattern,
# extension module file name).
PLATFORMS = {
    "linux": (r"(manylinux|musllinux|linux)_\w+_x86_64|linux_x86_64", f"{MODULE}.abi3.so"),
    "windows": (r"win_amd64", f"{MODULE}.pyd"),
    "macos": (r"macosx_\d+_\d+_(universal2|x86_64|arm64)(\.macosx_\d+_\d+_(x86_64|arm64))*", f"{MODULE}.abi3.so"),
}


def wheel_of(platform):
    if not DIST.is_dir():
        pytest.skip("no dist/: run `cargo xtask dist` first")
    tag, _ = PLATFORMS[platform]
    found = [w for w in sorted(DIST.glob("hsspfc_cosim-*.whl"))
             if re.fullmatch(rf"hsspfc_cosim-[^-]+-cp39-abi3-({tag})\.whl", w.name)]
    if not found:
        pytest.skip(f"dist/ has no {platform} wheel of the master (hsspfc_cosim-*-cp39-abi3-<{platform}>.whl)")
    assert len(found) == 1, f"more than one {platform} wheel: {[w.name for w in found]}"
    return found[0]


def read_wheel(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist() if not n.endswith("/")}


def dist_info(files, name):
    return next(files[n] for n in files if re.fullmatch(rf"hsspfc_cosim-[^/]+\.dist-info/{name}", n)).decode()


@pytest.mark.parametrize("platform", sorted(PLATFORMS))
def test_the_wheel_has_its_platform_tags_its_record_and_the_python_package(platform):
    wheel = wheel_of(platform)
    files = read_wheel(wheel)
    tags = [line.split(":", 1)[1].strip() for line in dist_info(files, "WHEEL").splitlines()
            if line.startswith("Tag:")]
    file_tags = wheel.name[:-len(".whl")].split("-")[2:]
    # The file name's compressed tag set (pyver-abi-plat, each "."-joined) is exactly the
    # WHEEL file's tags.
    expanded = {f"{p}-{a}-{pl}" for p in file_tags[0].split(".") for a in file_tags[1].split(".")
                for pl in file_tags[2].split(".")}
    assert set(tags) == expanded, (tags, wheel.name)
    assert all(t.startswith("cp39-abi3-") for t in tags), tags
    assert "Root-Is-Purelib: false" in dist_info(files, "WHEEL")
    metadata = dist_info(files, "METADATA")
    assert "Name: hsspfc-cosim" in metadata and "Requires-Python: >=3.9" in metadata
    _, module = PLATFORMS[platform]
    for needed in (f"hsspfc_cosim/{module}", "hsspfc_cosim/__init__.py", "hsspfc_cosim/py.typed",
                   f"hsspfc_cosim/{MODULE}.pyi"):
        assert needed in files, f"{needed} not in {wheel.name}: {sorted(files)}"
    # RECORD names every other file with its sha256 and size, as pip checks when installing.
    record = {}
    for line in dist_info(files, "RECORD").splitlines():
        name, digest, size = line.rsplit(",", 2)
        record[name] = (digest, size)
    for name, data in files.items():
        if name.endswith(".dist-info/RECORD"):
            continue
        expected = "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        assert record.get(name) == (expected, str(len(data))), name
    if platform != "linux":
        # The cross-built modules are linked with the FMUs' --remap-path-prefix flags: no
        # folder of the build machine in them (the host's wheel is built as maturin builds it).
        binary = files[f"hsspfc_cosim/{module}"]
        assert b"/work/" not in binary and b"/root/" not in binary and b"/home/" not in binary, \
            "the module names a folder of the build machine"


def module_of(platform):
    _, module = PLATFORMS[platform]
    return read_wheel(wheel_of(platform))[f"hsspfc_cosim/{module}"]


def test_the_windows_module_exports_pyinit_and_imports_python3_dll_only():
    pe = lief.PE.parse(list(module_of("windows")))
    assert pe is not None, "not a PE file"
    assert pe.header.machine == lief.PE.Header.MACHINE_TYPES.AMD64
    assert pe.header.has_characteristic(lief.PE.Header.CHARACTERISTICS.DLL)
    exported = {e.name for e in pe.get_export().entries}
    assert PY_INIT in exported, sorted(exported)[:20]
    imported = {i.name.lower(): i for i in pe.imports}
    assert "python3.dll" in imported, sorted(imported)
    versioned = [d for d in imported if re.fullmatch(r"python3\d+\.dll|libpython.*", d)]
    assert not versioned, f"links a versioned Python, not the stable ABI: {versioned}"
    foreign = {d for d in imported if d not in WINDOWS_SYSTEM_DLLS | {"python3.dll"}
               and not d.startswith("api-ms-win-")}
    assert not foreign, f"imports DLLs a Windows machine with Python does not have: {foreign}"
    # What it takes from python3.dll is the Python C API.
    functions = {e.name for e in imported["python3.dll"].entries}
    assert len(functions) > 50 and all(f.startswith(("Py", "_Py")) for f in functions), sorted(functions)[:20]


def test_the_linux_module_exports_pyinit_and_needs_no_libpython():
    elf = lief.ELF.parse(list(module_of("linux")))
    assert elf is not None, "not an ELF file"
    assert elf.header.machine_type == lief.ELF.ARCH.X86_64
    exported = {s.name for s in elf.exported_symbols}
    assert PY_INIT in exported
    needed = set(elf.libraries)
    assert not [n for n in needed if "python" in n], needed
    # The interpreter's symbols stay undefined, resolved when Python loads the module.
    undefined = [s for s in elf.dynamic_symbols if s.name.startswith("Py") and s.shndx == 0]
    assert len(undefined) > 50, len(undefined)


def test_the_macos_module_exports_pyinit_for_each_architecture_and_needs_no_libpython():
    fat = lief.MachO.parse(list(module_of("macos")))
    assert fat is not None, "not a Mach-O file"
    wheel = wheel_of("macos")
    cpus = {b.header.cpu_type for b in fat}
    wanted = {"x86_64": {lief.MachO.Header.CPU_TYPE.X86_64}, "arm64": {lief.MachO.Header.CPU_TYPE.ARM64}}
    expected = set().union(*(cpus_ for arch, cpus_ in wanted.items()
                             if arch in wheel.name or "universal2" in wheel.name))
    assert cpus == expected, (cpus, wheel.name)
    for b in fat:
        exported = {s.name for s in b.exported_symbols}
        assert f"_{PY_INIT}" in exported, b.header.cpu_type
        for c in b.commands:
            if isinstance(c, lief.MachO.DylibCommand) and c.command != lief.MachO.LoadCommand.TYPE.ID_DYLIB:
                assert c.name.startswith(("/usr/lib/", "/System/Library/")), f"{b.header.cpu_type}: loads {c.name}"
        # -undefined dynamic_lookup: the Python API is bound when the interpreter loads it.
        assert len([s for s in b.imported_symbols if s.name.startswith("_Py")]) > 50, b.header.cpu_type
        assert b.has_build_version or b.has_version_min, f"{b.header.cpu_type}: no minimum macOS version"


def test_dist_names_every_wheel_in_its_readme_and_checksums():
    if not DIST.is_dir():
        pytest.skip("no dist/: run `cargo xtask dist` first")
    wheels = sorted(p.name for p in DIST.glob("*.whl"))
    if not any(w.startswith("hsspfc_cosim-") for w in wheels):
        pytest.skip("dist/ has no wheel of the master")
    sums = (DIST / "SHA256SUMS").read_text()
    readme = (DIST / "README.md").read_text()
    for w in wheels:
        assert f"  {w}\n" in sums, w
        assert f"`{w}`" in readme, w
