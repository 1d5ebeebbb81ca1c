"""The study file (TOML): what is swept, read into a `Study` with clear errors.

A study file has the tables [study], [wind], [run], [[law]], [aep] and
optionally [quick] (see study/dlc12.toml, the default). Every error names the
file and the key, e.g. ``study/x.toml: [wind] seeds_per_bin: must be a
positive integer, got 0``.
"""

from __future__ import annotations

import hashlib
import math
import os
import stat
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: IEC 61400-1 Ed. 3 (Table 1): reference turbulence intensity I_ref of each class.
TURBULENCE_CLASSES = {"A": 0.16, "B": 0.14, "C": 0.12}

#: Most scenarios a study may have (laws x wind bins x seeds), checked before the grid
#: is built: the default study has 414.
MAX_SCENARIOS = 1_000_000
#: Most macro steps of one scenario: the master's own limit (crates/cosim, MAX_STEPS),
#: refused here before any scenario runs.
MAX_STEPS = 1_000_000_000
#: Largest study file read (a study is a few hundred bytes; /dev/zero is not one).
MAX_FILE_BYTES = 16 * 1024 * 1024


class StudyError(ValueError):
    """A study file that cannot be run; the message names the file and the key."""


@dataclass(frozen=True)
class Law:
    """One controller configuration: PowerFlowController `law` and extra parameters."""

    name: str
    law: int
    parameters: Tuple[Tuple[str, Any], ...] = ()


@dataclass(frozen=True)
class Study:
    """A validated study. Speeds in m/s, times in s."""

    name: str
    description: str
    seed: int
    v_hub: Tuple[float, ...]
    bin_width: float
    seeds_per_bin: int
    turbulence_class: str
    duration: float
    transient: float
    step: float
    laws: Tuple[Law, ...]
    reference: str
    classes: Tuple[Tuple[str, float], ...]
    feedforward: bool = True
    source: Optional[Path] = None
    quick: bool = False

    @property
    def i_ref(self) -> float:
        """NTM reference turbulence intensity [1] of the class."""
        return TURBULENCE_CLASSES[self.turbulence_class]

    def law(self, name: str) -> Law:
        for law in self.laws:
            if law.name == name:
                return law
        raise KeyError(name)


@dataclass(frozen=True)
class Scenario:
    """One coupled run: a law in one wind bin under one turbulence seed."""

    study: str
    law: str
    law_id: int
    law_parameters: Tuple[Tuple[str, Any], ...]
    v_hub: float
    seed_index: int
    seed: int
    i_ref: float
    turbulence_class: str
    duration: float
    transient: float
    step: float
    feedforward: bool = True

    def inputs(self) -> Dict[str, Any]:
        """The scenario as a flat dict (the input columns of runs.parquet)."""
        return {
            "study": self.study,
            "law": self.law,
            "law_id": self.law_id,
            "law_parameters": ",".join(f"{k}={v!r}" for k, v in self.law_parameters),
            "v_hub": self.v_hub,
            "seed_index": self.seed_index,
            "seed": self.seed,
            "i_ref": self.i_ref,
            "turbulence_class": self.turbulence_class,
            "duration": self.duration,
            "transient": self.transient,
            "step": self.step,
            "feedforward": self.feedforward,
        }

    def key(self, build: str) -> str:
        """Resume key: a hash of every input (the study name aside) and of the build."""
        inputs = dict(self.inputs())
        del inputs["study"]
        text = repr(sorted(inputs.items())) + "|" + build
        return hashlib.sha256(text.encode()).hexdigest()[:20]


class _Reader:
    """Typed access to one table of the file, with errors naming file and key."""

    def __init__(self, source: str, table: str, data: Mapping[str, Any], allowed: List[str]):
        self.source, self.table, self.data = source, table, data
        unknown = sorted(set(data) - set(allowed))
        if unknown:
            self.fail(unknown[0], f"unknown key (allowed: {', '.join(allowed)})")

    def fail(self, key: str, message: str):
        raise StudyError(f"{self.source}: [{self.table}] {key}: {message}")

    def get(self, key: str, kind, default=None, required=True):
        if key not in self.data:
            if default is None and required:
                self.fail(key, "missing")
            return default
        value = self.data[key]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if kind is int and isinstance(value, bool) or not isinstance(value, kind):
            self.fail(key, f"must be {kind.__name__}, got {value!r}")
        return value

    def positive(self, key: str, kind=float, default=None):
        value = self.get(key, kind, default)
        if not (value > 0 and math.isfinite(value)):
            self.fail(key, f"must be positive, got {value!r}")
        return value


def _laws(source: str, raw: Any) -> Tuple[Law, ...]:
    if not isinstance(raw, list) or not raw:
        raise StudyError(f"{source}: [[law]]: at least one law is needed")
    laws = []
    for i, entry in enumerate(raw, 1):
        r = _Reader(source, f"[law] #{i}", entry, ["name", "law", "parameters"])
        name = r.get("name", str)
        law = r.get("law", int)
        if law < 1:
            r.fail("law", f"must be a PowerFlowController law number (1, 2, ...), got {law}")
        params = r.get("parameters", dict, default={}, required=False)
        for k, v in params.items():
            if not isinstance(v, (bool, int, float, str)):
                r.fail(f"parameters.{k}", f"must be a number, boolean or string, got {v!r}")
        if name in [x.name for x in laws]:
            r.fail("name", f"duplicate law name {name!r}")
        laws.append(Law(name, law, tuple(sorted(params.items()))))
    return tuple(laws)


def _bins(r: _Reader) -> Tuple[float, ...]:
    v_in, v_out = r.positive("v_in"), r.positive("v_out")
    width = r.positive("bin_width")
    if v_out < v_in:
        r.fail("v_out", f"must not be below v_in = {v_in}, got {v_out}")
    n = (v_out - v_in) / width
    if not n < MAX_SCENARIOS:
        r.fail("bin_width", f"{v_out} - {v_in} m/s in bins of {width} m/s is {n:.3g} bins, "
                            f"more than a study may have (MAX_SCENARIOS = {MAX_SCENARIOS})")
    if abs(n - round(n)) > 1e-9 * max(n, 1.0):
        r.fail("bin_width", f"{v_out} - {v_in} m/s is not a whole number of bins of {width} m/s")
    return tuple(round(v_in + i * width, 9) for i in range(int(round(n)) + 1))


def parse_study(data: Mapping[str, Any], source: str = "<study>", quick: bool = False) -> Study:
    """A `Study` from the parsed TOML; `quick` applies the [quick] table."""
    top = _Reader(source, "top level", data, ["study", "wind", "run", "grid", "law", "aep", "quick"])
    for table in ("study", "wind", "run", "aep"):
        if not isinstance(data.get(table), dict):
            top.fail(table, "missing table")
    s = _Reader(source, "study", data["study"], ["name", "description", "seed"])
    w = _Reader(source, "wind", data["wind"],
                ["v_in", "v_out", "bin_width", "seeds_per_bin", "turbulence_class"])
    run = _Reader(source, "run", data["run"], ["duration", "transient", "step"])
    a = _Reader(source, "aep", data["aep"], ["reference", "classes"])
    g = _Reader(source, "grid", data.get("grid", {}), ["feedforward"])
    turbulence = w.get("turbulence_class", str)
    if turbulence not in TURBULENCE_CLASSES:
        w.fail("turbulence_class", f"must be one of {', '.join(TURBULENCE_CLASSES)}, got {turbulence!r}")
    classes = a.get("classes", dict)
    for k, v in classes.items():
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0):
            a.fail(f"classes.{k}", f"must be a positive annual mean wind speed in m/s, got {v!r}")
    study = Study(
        name=s.get("name", str),
        description=s.get("description", str, default="", required=False),
        seed=s.get("seed", int),
        v_hub=_bins(w),
        bin_width=w.positive("bin_width"),
        seeds_per_bin=w.positive("seeds_per_bin", int),
        turbulence_class=turbulence,
        duration=run.positive("duration"),
        transient=run.get("transient", float),
        step=run.positive("step"),
        laws=_laws(source, data.get("law")),
        reference=a.get("reference", str),
        classes=tuple((k, float(v)) for k, v in classes.items()),
        feedforward=g.get("feedforward", bool, default=True, required=False),
        source=None if source.startswith("<") else Path(source),
    )
    if quick:
        study = _apply_quick(study, data.get("quick"), source)
    _check(study, run, a)
    return study


def _apply_quick(study: Study, raw: Any, source: str) -> Study:
    if not isinstance(raw, dict):
        raise StudyError(f"{source}: --quick needs a [quick] table")
    q = _Reader(source, "quick", raw, ["v_hub", "seeds_per_bin", "laws", "duration"])
    v_hub = q.get("v_hub", list, default=list(study.v_hub), required=False)
    if not v_hub or not all(isinstance(v, (int, float)) and v > 0 for v in v_hub):
        q.fail("v_hub", f"must be a list of positive wind speeds in m/s, got {v_hub!r}")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in v_hub):
        q.fail("v_hub", f"must be a list of finite wind speeds in m/s, got {v_hub!r}")
    names = q.get("laws", list, default=[x.name for x in study.laws], required=False)
    for n in names:
        if n not in [x.name for x in study.laws]:
            q.fail("laws", f"{n!r} is not a [[law]] name")
    seeds = q.get("seeds_per_bin", int, default=study.seeds_per_bin, required=False)
    if seeds < 1:
        q.fail("seeds_per_bin", f"must be positive, got {seeds}")
    if len(v_hub) * seeds > MAX_SCENARIOS:
        q.fail("seeds_per_bin", f"{seeds} seeds in {len(v_hub)} bins is more than a study may have "
                                f"(MAX_SCENARIOS = {MAX_SCENARIOS})")
    if not names:
        q.fail("laws", "at least one law is needed")
    duration = q.positive("duration", float, default=study.duration) if "duration" in raw else study.duration
    return replace(
        study,
        name=study.name + "-quick",
        v_hub=tuple(float(v) for v in v_hub),
        seeds_per_bin=seeds,
        laws=tuple(x for x in study.laws if x.name in names),
        duration=float(duration),
        quick=True,
    )


def _check(study: Study, run: _Reader, a: _Reader) -> None:
    if not 0 <= study.transient < study.duration:
        run.fail("transient", f"must lie in [0, duration = {study.duration}), got {study.transient}")
    n = study.duration / study.step
    if not n <= MAX_STEPS:
        run.fail("duration", f"{study.duration} s in steps of {study.step} s is {n:.3g} steps a scenario, "
                             f"more than the master runs (MAX_STEPS = {MAX_STEPS})")
    if abs(n - round(n)) > 1e-6 * n:
        run.fail("step", f"duration {study.duration} s is not a whole number of steps of {study.step} s")
    if study.reference not in [x.name for x in study.laws]:
        a.fail("reference", f"{study.reference!r} is not a [[law]] name of the study")
    count = grid_size(study)
    if count > MAX_SCENARIOS:
        raise StudyError(f"{study.source or '<study>'}: the grid has {count} scenarios "
                         f"({len(study.laws)} laws x {len(study.v_hub)} wind bins x {study.seeds_per_bin} seeds), "
                         f"more than a study may have (MAX_SCENARIOS = {MAX_SCENARIOS})")


def grid_size(study: Study) -> int:
    """The number of scenarios of the study's grid, without building it."""
    return len(study.laws) * len(study.v_hub) * study.seeds_per_bin


def read_text_file(path: Path, what: str = "study file", limit: int = MAX_FILE_BYTES) -> str:
    """A regular file's text: opened without blocking (a FIFO or a device is refused, not
    waited on), at most `limit` bytes, UTF-8 (a bad byte is reported with its line)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise StudyError(f"{path}: cannot read the {what}: {e.strerror}") from None
    with os.fdopen(fd, "rb") as f:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise StudyError(f"{path}: the {what} is not a regular file")
        if st.st_size > limit:
            raise StudyError(f"{path}: the {what} has {st.st_size} bytes, more than {limit}")
        data = f.read(limit + 1)
    if len(data) > limit:
        raise StudyError(f"{path}: the {what} has more than {limit} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise StudyError(f"{path}: line {line}: the {what} is not UTF-8 "
                         f"(byte 0x{data[e.start]:02x} at offset {e.start})") from None


def load_study(path, quick: bool = False) -> Study:
    """Read and validate a study file (`quick`: apply its [quick] table)."""
    path = Path(path)
    text = read_text_file(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{path}: TOML: {e}") from None
    return parse_study(data, str(path), quick)


def scenario_seed(study_seed: int, v_hub: float, seed_index: int) -> int:
    """The turbulence seed of one bin and seed index, the same for every law (paired
    comparisons) and on every machine: 31 bits of a SHA-256 of the three numbers."""
    text = f"{study_seed}:{v_hub:.6f}:{seed_index}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:4], "big") >> 1


def scenarios(study: Study) -> List[Scenario]:
    """The grid: every law x wind bin x seed, in a fixed order."""
    return [
        Scenario(
            study=study.name,
            law=law.name,
            law_id=law.law,
            law_parameters=law.parameters,
            v_hub=v,
            seed_index=k,
            seed=scenario_seed(study.seed, v, k),
            i_ref=study.i_ref,
            turbulence_class=study.turbulence_class,
            duration=study.duration,
            transient=study.transient,
            step=study.step,
            feedforward=study.feedforward,
        )
        for law in study.laws
        for v in study.v_hub
        for k in range(study.seeds_per_bin)
    ]
