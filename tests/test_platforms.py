"""The binaries of every bundled FMU, read structurally with LIEF (ELF, PE, Mach-O):
one per FMI 2.0 platform, each exporting the 34 FMI 2.0 functions and the 75 of
FMI 3.0 (the <Id>-fmi3.fmu twins carry the same libraries), linux64 needing
no glibc newer than 2.17, win64 importing only system DLLs, darwin64 a universal
Mach-O with x86_64 and arm64 slices and no build-machine paths in its load commands.

Windows is run for real under wine in test_windows.py; macOS cannot run here.
"""

import re
import zipfile

import lief
import pytest

from conftest import FMI3_FUNCTIONS, MODELS, fmu_path

# The FMI 2.0 functions of a Co-Simulation FMU (fmi2Functions.h: common and CS).
FMI2_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal",
    "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger",
    "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep",
    "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}
assert len(FMI2_FUNCTIONS) == 34
FMI_FUNCTIONS = FMI2_FUNCTIONS | FMI3_FUNCTIONS

# zig's Mach-O linker ignores rustc's exported-symbols list; with fat LTO only these
# stay global besides the FMI functions: the two symbols every Mach-O image defines
# for itself, Rust's unwinding personality and one static of std's panic machinery.
# Under macOS's two-level namespace they cannot bind to another FMU's.
MACHO_RUNTIME_SYMBOLS = {"__mh_dylib_header", "___dso_handle", "_rust_eh_personality"}
MACHO_RUNTIME_PATTERN = re.compile(r"^__RNvNtCs\w+_3std9panicking11EMPTY_PANIC$")

# What a Windows 10 installation provides (api-ms-win-* are its API sets).
WINDOWS_SYSTEM_DLLS = {
    "kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll",
    "bcryptprimitives.dll", "advapi32.dll",
}

GLIBC_MAX = (2, 17)


def fmus():
    return [fmu_path(model) for model in MODELS]


def binary(fmu, folder, ext):
    identifier = fmu.stem
    name = f"binaries/{folder}/{identifier}.{ext}"
    with zipfile.ZipFile(fmu) as z:
        names = z.namelist()
        assert name in names, f"{fmu.name} has no {name} (has {[n for n in names if n.startswith('binaries/')]})"
        return z.read(name)


@pytest.fixture(params=fmus(), ids=lambda p: p.stem)
def fmu(request):
    return request.param


def test_every_fmu_carries_exactly_the_three_platforms(fmu):
    with zipfile.ZipFile(fmu) as z:
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/"))
    stem = fmu.stem
    assert binaries == sorted(
        [f"binaries/darwin64/{stem}.dylib", f"binaries/linux64/{stem}.so", f"binaries/win64/{stem}.dll"]
    )


def test_linux64_exports_the_fmi2_and_fmi3_functions_and_needs_glibc_2_17(fmu):
    elf = lief.ELF.parse(list(binary(fmu, "linux64", "so")))
    exported = {s.name for s in elf.exported_symbols}
    assert exported == FMI_FUNCTIONS, f"extra {exported - FMI_FUNCTIONS}, missing {FMI_FUNCTIONS - exported}"
    versions = set()
    for s in elf.imported_symbols:
        v = s.symbol_version
        if v is not None and v.has_auxiliary_version:
            m = re.fullmatch(r"GLIBC_(\d+)\.(\d+)(?:\.\d+)?", v.symbol_version_auxiliary.name)
            if m:
                versions.add((int(m.group(1)), int(m.group(2))))
    assert versions, "no versioned glibc symbols found: the check would prove nothing"
    assert max(versions) <= GLIBC_MAX, f"needs GLIBC_{max(versions)[0]}.{max(versions)[1]}"
    needed = set(elf.libraries)
    assert needed <= {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "ld-linux-x86-64.so.2",
                      "librt.so.1", "libgcc_s.so.1"}, needed


def test_win64_exports_the_fmi2_and_fmi3_functions_and_imports_only_system_dlls(fmu):
    pe = lief.PE.parse(list(binary(fmu, "win64", "dll")))
    assert pe.header.machine == lief.PE.Header.MACHINE_TYPES.AMD64
    exported = {e.name for e in pe.get_export().entries}
    assert exported == FMI_FUNCTIONS, f"extra {exported - FMI_FUNCTIONS}, missing {FMI_FUNCTIONS - exported}"
    imported = {i.name.lower() for i in pe.imports}
    foreign = {d for d in imported if d not in WINDOWS_SYSTEM_DLLS and not d.startswith("api-ms-win-")}
    assert not foreign, f"imports DLLs a Windows machine does not have: {foreign}"


def test_darwin64_is_universal_with_the_functions_and_no_build_paths(fmu):
    data = binary(fmu, "darwin64", "dylib")
    fat = lief.MachO.parse(list(data))
    assert fat is not None, "not a Mach-O file"
    slices = {b.header.cpu_type: b for b in fat}
    assert set(slices) == {lief.MachO.Header.CPU_TYPE.X86_64, lief.MachO.Header.CPU_TYPE.ARM64}
    for cpu, b in slices.items():
        exported = {s.name for s in b.exported_symbols}
        fmi = {n[1:] for n in exported if n.startswith(("_fmi2", "_fmi3"))}
        assert fmi == FMI_FUNCTIONS, f"{cpu}: missing {FMI_FUNCTIONS - fmi}"
        rest = {n for n in exported if not n.startswith(("_fmi2", "_fmi3"))}
        unexpected = {n for n in rest if n not in MACHO_RUNTIME_SYMBOLS and not MACHO_RUNTIME_PATTERN.match(n)}
        assert not unexpected, f"{cpu}: exports {sorted(unexpected)[:10]} ({len(unexpected)} in all)"
        for c in b.commands:
            if isinstance(c, lief.MachO.DylibCommand):
                if c.command == lief.MachO.LoadCommand.TYPE.ID_DYLIB:
                    assert c.name == f"@rpath/{fmu.stem}.dylib", c.name
                else:
                    assert c.name.startswith(("/usr/lib/", "/System/Library/")), f"{cpu}: loads {c.name}"
            elif isinstance(c, lief.MachO.RPathCommand):
                pytest.fail(f"{cpu}: LC_RPATH {c.path}")
        assert b.has_build_version or b.has_version_min, f"{cpu}: no minimum macOS version"
    # No folder of the build machine anywhere in the file (install names, rpaths, debug maps).
    assert b"/work/" not in data and b"/root/" not in data and b"/home/" not in data


def test_the_three_platforms_export_the_same_functions(fmu):
    # Each parsed binary must outlive the symbols read from it: LIEF frees them with it.
    elf_binary = lief.ELF.parse(list(binary(fmu, "linux64", "so")))
    pe_binary = lief.PE.parse(list(binary(fmu, "win64", "dll")))
    fat = lief.MachO.parse(list(binary(fmu, "darwin64", "dylib")))
    elf = {s.name for s in elf_binary.exported_symbols}
    pe = {e.name for e in pe_binary.get_export().entries}
    macho = {s.name[1:] for b in fat for s in b.exported_symbols if s.name.startswith(("_fmi2", "_fmi3"))}
    assert elf == pe == macho == FMI_FUNCTIONS


def fmu3s():
    return [fmu.with_name(f"{fmu.stem}-fmi3.fmu") for fmu in fmus()]


@pytest.mark.parametrize("fmu3", fmu3s(), ids=lambda p: p.stem)
def test_the_fmi3_twin_carries_thin_darwin_slices_of_the_universal_binary(fmu3):
    """FMI 3.0 has one folder per architecture: x86_64-darwin and aarch64-darwin hold
    one slice each, built by the same link as the FMI 2.0 archive's universal file."""
    model = fmu3.stem.removesuffix("-fmi3")
    expected = {"x86_64-darwin": lief.MachO.Header.CPU_TYPE.X86_64,
                "aarch64-darwin": lief.MachO.Header.CPU_TYPE.ARM64}
    universal = lief.MachO.parse(list(binary(fmu3.with_name(f"{model}.fmu"), "darwin64", "dylib")))
    slices = {b.header.cpu_type: {s.name for s in b.exported_symbols} for b in universal}
    with zipfile.ZipFile(fmu3) as z:
        data = {t: z.read(f"binaries/{t}/{model}.dylib") for t in expected}
    for tuple_, cpu in expected.items():
        fat = lief.MachO.parse(list(data[tuple_]))
        parsed = list(fat) if fat is not None else []
        assert len(parsed) == 1, f"{tuple_}: not one Mach-O slice"
        thin = parsed[0]
        assert thin.header.cpu_type == cpu
        exported = {s.name for s in thin.exported_symbols}
        fmi = {n[1:] for n in exported if n.startswith(("_fmi2", "_fmi3"))}
        assert fmi == FMI_FUNCTIONS, f"{tuple_}: missing {FMI_FUNCTIONS - fmi}"
        assert exported == slices[cpu], f"{tuple_}: exports differ from the universal file's slice"

