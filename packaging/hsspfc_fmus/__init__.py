"""The FMI 2.0 Co-Simulation FMUs of hsspfc-fmu, as package data.

    >>> import hsspfc_fmus
    >>> hsspfc_fmus.path("WindTurbine").name
    'WindTurbine.fmu'

`path(name)` is the installed ``.fmu`` file of one FMU (a regular file: give it to fmpy,
OMSimulator, libcosim or any FMI 2.0 importer); `names()` lists the FMUs shipped;
`ssp_path()` is the coupled system (TurbulentWind -> PowerFlowController <-> WindTurbine
-> OmibUpfc) as an SSP 1.0 archive. Nothing here needs a compiler or a Rust toolchain.
"""

from pathlib import Path

__all__ = ["path", "names", "ssp_path", "__version__"]

__version__ = "@VERSION@"

_DATA = Path(__file__).resolve().parent / "data"


def names():
    """The model identifiers of the FMUs shipped, sorted."""
    return sorted(p.stem for p in _DATA.glob("*.fmu"))


def path(name):
    """The installed ``<name>.fmu`` (``name``: a model identifier such as "WindTurbine";
    a trailing ``.fmu`` is accepted). Raises KeyError naming the FMUs shipped otherwise."""
    stem = str(name)
    if stem.endswith(".fmu"):
        stem = stem[:-4]
    p = _DATA / f"{stem}.fmu"
    if "/" in stem or "\\" in stem or not p.is_file():
        raise KeyError(f"no FMU {name!r} in hsspfc_fmus (the FMUs: {', '.join(names())})")
    return p


def ssp_path():
    """The coupled system as an SSP archive (SystemStructure.ssd, the FMUs under resources/)."""
    p = _DATA / "coupled.ssp"
    if not p.is_file():
        raise FileNotFoundError(f"{p}: this build of hsspfc_fmus ships no SSP archive")
    return p
