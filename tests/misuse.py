"""FMI 2.0 Co-Simulation API misuse battery, run against one FMU's shared library
through ctypes (no fmpy wrapper between us and the binary).

    python tests/misuse.py <ModelIdentifier> <unzipped FMU dir> <result.json>

Drives fresh instances into each state of the CS state machine (Instantiated,
InitializationMode, StepComplete, Terminated, Error) and calls every one of the
34 fmi2 functions there with valid arguments, null pointers, unknown and
wrong-type value references and bad step arguments. The expected status of
each call comes from EXPECTED_STATES below, written from the FMI 2.0 standard
(section 4.2.4, the CS state machine table), not from the FMU's code. Every
non-OK status must come with a logged message of status >= fmi2Error naming
the function (and, for a call refused in a state, the state); an OK call must
not log an error. After each case the instance is reset (fmi2Reset must
return fmi2OK) and re-run for a few steps against the FMU's reference result;
at the end one instance that went through many misuse calls is reset and
re-runs the whole reference experiment (extra/org.fmi-standard.fmi-ls-ref/).

It runs as a separate process so that the calling test can tell a crash
(signal, abort) from a failed expectation. The result file is JSON:
{"cases": n, "failures": [...], "notes": [...]}.
"""

import csv
import ctypes as C
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy

OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
ME, CS = 0, 1
DO_STEP_STATUS, PENDING_STATUS, LAST_SUCCESSFUL_TIME, TERMINATED_KIND = range(4)

STATES = ["Instantiated", "InitializationMode", "StepComplete", "Terminated", "Error"]
ALL = set(STATES)
I, INIT, SC, T, E = STATES
GET_STATES = {INIT, SC, T, E}
SET_STATES = {I, INIT, SC}
STATUS_STATES = {SC, T}

# FMI 2.0 (4.2.4): the states (of the five reachable ones) in which each function may
# be called. Functions this FMU does not provide still refuse with fmi2Error there.
EXPECTED_STATES = {
    "fmi2SetDebugLogging": ALL,
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {INIT},
    "fmi2Terminate": {SC},
    "fmi2Reset": ALL,
    **{f"fmi2Get{t}": GET_STATES for t in ("Real", "Integer", "Boolean", "String")},
    **{f"fmi2Set{t}": SET_STATES for t in ("Real", "Integer", "Boolean", "String")},
    **{f: ALL for f in ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
                         "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
                         "fmi2DeSerializeFMUstate")},
    "fmi2DoStep": {SC},
    # stepInProgress never occurs: fmi2DoStep completes synchronously
    "fmi2CancelStep": set(),
    "fmi2GetRealStatus": STATUS_STATES,
    "fmi2GetBooleanStatus": STATUS_STATES,
}
# providesDirectionalDerivative="false", canInterpolateInputs="false",
# maxOutputDerivativeOrder="0", no asynchronous steps: always fmi2Error with a reason.
UNSUPPORTED = {
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives", "fmi2CancelStep", "fmi2GetStatus",
    "fmi2GetIntegerStatus", "fmi2GetStringStatus",
}

Comp = C.c_void_p
Str = C.c_char_p
PUint = C.POINTER(C.c_uint)
PDouble = C.POINTER(C.c_double)
PInt = C.POINTER(C.c_int)
PStr = C.POINTER(C.c_char_p)
PVoid = C.POINTER(C.c_void_p)
PSize = C.POINTER(C.c_size_t)
PByte = C.POINTER(C.c_char)
ST = C.c_int

SIGNATURES = {
    "fmi2GetTypesPlatform": (Str, []),
    "fmi2GetVersion": (Str, []),
    "fmi2SetDebugLogging": (ST, [Comp, C.c_int, C.c_size_t, PStr]),
    "fmi2Instantiate": (Comp, [Str, C.c_int, Str, Str, C.POINTER(fmi2CallbackFunctions), C.c_int, C.c_int]),
    "fmi2FreeInstance": (None, [Comp]),
    "fmi2SetupExperiment": (ST, [Comp, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
    "fmi2EnterInitializationMode": (ST, [Comp]),
    "fmi2ExitInitializationMode": (ST, [Comp]),
    "fmi2Terminate": (ST, [Comp]),
    "fmi2Reset": (ST, [Comp]),
    "fmi2GetReal": (ST, [Comp, PUint, C.c_size_t, PDouble]),
    "fmi2GetInteger": (ST, [Comp, PUint, C.c_size_t, PInt]),
    "fmi2GetBoolean": (ST, [Comp, PUint, C.c_size_t, PInt]),
    "fmi2GetString": (ST, [Comp, PUint, C.c_size_t, PStr]),
    "fmi2SetReal": (ST, [Comp, PUint, C.c_size_t, PDouble]),
    "fmi2SetInteger": (ST, [Comp, PUint, C.c_size_t, PInt]),
    "fmi2SetBoolean": (ST, [Comp, PUint, C.c_size_t, PInt]),
    "fmi2SetString": (ST, [Comp, PUint, C.c_size_t, PStr]),
    "fmi2GetFMUstate": (ST, [Comp, PVoid]),
    "fmi2SetFMUstate": (ST, [Comp, C.c_void_p]),
    "fmi2FreeFMUstate": (ST, [Comp, PVoid]),
    "fmi2SerializedFMUstateSize": (ST, [Comp, C.c_void_p, PSize]),
    "fmi2SerializeFMUstate": (ST, [Comp, C.c_void_p, PByte, C.c_size_t]),
    "fmi2DeSerializeFMUstate": (ST, [Comp, PByte, C.c_size_t, PVoid]),
    "fmi2GetDirectionalDerivative": (ST, [Comp, PUint, C.c_size_t, PUint, C.c_size_t, PDouble, PDouble]),
    "fmi2SetRealInputDerivatives": (ST, [Comp, PUint, C.c_size_t, PInt, PDouble]),
    "fmi2GetRealOutputDerivatives": (ST, [Comp, PUint, C.c_size_t, PInt, PDouble]),
    "fmi2DoStep": (ST, [Comp, C.c_double, C.c_double, C.c_int]),
    "fmi2CancelStep": (ST, [Comp]),
    "fmi2GetStatus": (ST, [Comp, C.c_int, PInt]),
    "fmi2GetRealStatus": (ST, [Comp, C.c_int, PDouble]),
    "fmi2GetIntegerStatus": (ST, [Comp, C.c_int, PInt]),
    "fmi2GetBooleanStatus": (ST, [Comp, C.c_int, PInt]),
    "fmi2GetStringStatus": (ST, [Comp, C.c_int, PStr]),
}
assert len(SIGNATURES) == 34

CTYPE = {"Real": C.c_double, "Integer": C.c_int, "Enumeration": C.c_int, "Boolean": C.c_int, "String": C.c_char_p}
UNKNOWN_VR = 987654

# One logger for the process (fmpy's proxy formats the variadic message).
LOG = []


def _log(env, instance_name, status, category, message):
    LOG.append(((instance_name or b"").decode(errors="replace"), status,
                (category or b"").decode(), (message or b"").decode(errors="replace")))


CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = fmi2CallbackLoggerTYPE(_log)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(C.byref(CALLBACKS))


def uints(*v):
    return (C.c_uint * len(v))(*v)


class Var:
    def __init__(self, sv):
        self.name = sv.get("name")
        self.vr = int(sv.get("valueReference"))
        self.causality = sv.get("causality", "local")
        self.variability = sv.get("variability", "continuous")
        t = sv[0]
        self.type = t.tag
        self.start = t.get("start")
        self.min = float(t.get("min")) if t.get("min") is not None else None
        self.max = float(t.get("max")) if t.get("max") is not None else None
        # The project's convention for strict bounds (the export layer enforces it).
        b = sv.find("Annotations/Tool[@name='fmu_export']/Bounds")
        self.min_exclusive = b is not None and b.get("minExclusive") == "true"
        self.max_exclusive = b is not None and b.get("maxExclusive") == "true"

    def refused_when_set(self, x):
        """What fmi2SetReal and fmi2SetInteger refuse themselves for a parameter or an
        input: a Real that is not finite, a value outside min and max (strict where the
        XML's Bounds annotation says so)."""
        if self.causality not in ("parameter", "input"):
            return False
        if self.type == "Real" and not math.isfinite(x):
            return True
        lo, hi = self.min, self.max
        return ((lo is not None and (x < lo or (self.min_exclusive and x == lo)))
                or (hi is not None and (x > hi or (self.max_exclusive and x == hi))))

    def start_value(self):
        if self.type == "Real":
            return float(self.start) if self.start is not None else 0.0
        if self.type in ("Integer", "Enumeration"):
            return int(self.start) if self.start is not None else 0
        if self.type == "Boolean":
            return 1 if (self.start or "false") in ("true", "1") else 0
        return (self.start or "").encode()


class Library:
    """The FMU's shared library with the 34 functions declared."""

    def __init__(self, unzipdir):
        self.dir = Path(unzipdir)
        root = ET.parse(self.dir / "modelDescription.xml").getroot()
        self.guid = root.get("guid")
        self.model = root.find("CoSimulation").get("modelIdentifier")
        self.vars = [Var(sv) for sv in root.find("ModelVariables")]
        self.by_name = {v.name: v for v in self.vars}
        self.categories = [c.get("name") for c in root.find("LogCategories")]
        de = root.find("DefaultExperiment")
        self.step = float(de.get("stepSize")) if de is not None and de.get("stepSize") else 0.01
        self.lib = C.CDLL(str(self.dir / "binaries" / "linux64" / f"{self.model}.so"))
        self.f = {}
        for name, (res, args) in SIGNATURES.items():
            fn = getattr(self.lib, name)
            fn.restype = res
            fn.argtypes = args
            self.f[name] = fn
        self.resource = (self.dir / "resources").as_uri().encode()
        self.counter = 0

    def instantiate(self, name=None, kind=CS, guid=None, functions=True, logging_on=False):
        self.counter += 1
        name = name if name is not None else f"{self.model}-{self.counter}".encode()
        guid = guid if guid is not None else self.guid.encode()
        fns = C.byref(CALLBACKS) if functions else None
        return self.f["fmi2Instantiate"](name, kind, guid, self.resource, fns, 0, int(logging_on)), name

    def of(self, typ, pred=lambda v: True):
        return [v for v in self.vars if v.type == typ and pred(v)]

    def error_path(self):
        """A parameter value the XML allows and the model refuses at
        fmi2ExitInitializationMode (a relation between parameters), found by trying
        values at and beyond the ranges: (var, value), or None when every value the
        layer accepts is one the model runs with (then no call reaches Error)."""
        if not hasattr(self, "_error_path"):
            self._error_path = None
            candidates = []
            for v in self.vars:
                if v.causality != "parameter" or v.variability == "constant" or v.type not in ("Real", "Integer"):
                    continue
                xs = [v.min, v.max, 0.0, 1.0, -1.0, 1e9, -1e9, 1e300, -1e300]
                if v.type == "Integer":
                    xs = [int(x) for x in xs if x is not None and abs(x) < 2**31]
                candidates += [(v, x) for x in xs if x is not None and not v.refused_when_set(x)]
            for v, x in candidates:
                i = Inst(self)
                try:
                    if v.type == "Real":
                        ok = i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x)) == OK
                    else:
                        ok = i.SetInteger(uints(v.vr), 1, (C.c_int * 1)(x)) == OK
                    if ok and i.SetupExperiment(0, 0.0, 0.0, 0, 0.0) == OK \
                            and i.EnterInitializationMode() == OK \
                            and i.ExitInitializationMode() == ERROR:
                        self._error_path = (v, x)
                        break
                finally:
                    i.free_instance()
        return self._error_path


class NoErrorPath(Exception):
    """The FMU has no input or parameter value that brings it into the Error state."""


class Inst:
    """One instance, its name (to filter the log) and the functions bound to it."""

    def __init__(self, lib, **kw):
        self.lib = lib
        self.c, name = lib.instantiate(**kw)
        assert self.c, "fmi2Instantiate failed"
        self.name = name.decode()
        self.time = 0.0
        self.state = I

    def __getattr__(self, fname):
        fn = self.lib.f["fmi2" + fname]
        return lambda *a: fn(self.c, *a)

    def messages(self):
        return [(s, m) for n, s, c, m in LOG if n == self.name]

    def free_instance(self):
        if self.c:
            self.lib.f["fmi2FreeInstance"](self.c)
            self.c = None

    # --- driving into the states -------------------------------------------------
    def init(self):
        assert self.SetupExperiment(0, 0.0, 0.0, 0, 0.0) == OK
        assert self.EnterInitializationMode() == OK
        self.state = INIT

    def run_to_step_complete(self, n=3):
        if self.state == I:
            self.init()
        assert self.ExitInitializationMode() <= WARNING
        self.state = SC
        for _ in range(n):
            assert self.DoStep(self.time, self.lib.step, 1) <= WARNING
            self.time += self.lib.step

    def reach(self, state):
        if state == I:
            return self
        if state == INIT:
            self.init()
        elif state == SC:
            self.run_to_step_complete()
        elif state == T:
            self.run_to_step_complete()
            assert self.Terminate() == OK
        elif state == E:
            self.into_error()
        self.state = state
        return self

    def into_error(self):
        """The library's error path: a parameter value the layer accepts and the model
        refuses at fmi2ExitInitializationMode, which must end in Error."""
        path = self.lib.error_path()
        if path is None:
            raise NoErrorPath(self.lib.model)
        v, x = path
        if v.type == "Real":
            assert self.SetReal(uints(v.vr), 1, (C.c_double * 1)(x)) == OK
        else:
            assert self.SetInteger(uints(v.vr), 1, (C.c_int * 1)(x)) == OK
        self.init()
        assert self.ExitInitializationMode() == ERROR


class Battery:
    def __init__(self, lib, foreign=None):
        self.lib = lib
        self.foreign = foreign  # another model's Library, for cross-model FMU states
        self.cases = 0
        self.failures = []
        self.notes = []
        header, rows = self.reference()
        self.ref_header, self.ref_rows = header, rows

    # --- reference result ------------------------------------------------------------
    def reference(self):
        p = self.lib.dir / "extra" / "org.fmi-standard.fmi-ls-ref" / f"{self.lib.model}_ref.csv"
        with open(p) as fh:
            rows = list(csv.reader(fh))
        return rows[0], [[float(x) for x in r] for r in rows[1:]]

    def rerun_matches_reference(self, inst, n_rows=None):
        """fmi2Reset, then the reference experiment (first n_rows rows); max relative error."""
        if inst.Reset() != OK:
            return "fmi2Reset did not return fmi2OK"
        rows = self.ref_rows if n_rows is None else self.ref_rows[:n_rows]
        t0, t_end = self.ref_rows[0][0], self.ref_rows[-1][0]
        h = self.ref_rows[1][0] - t0
        vrs = uints(*[self.lib.by_name[n].vr for n in self.ref_header[1:]])
        n = len(self.ref_header) - 1
        out = (C.c_double * n)()
        got = []
        if inst.SetupExperiment(0, 0.0, t0, 1, t_end) != OK or inst.EnterInitializationMode() != OK:
            return "setup/enter after reset failed"
        if inst.ExitInitializationMode() > WARNING:
            return "exitInitializationMode after reset failed"
        t = t0
        for k, row in enumerate(rows):
            if k > 0:
                if inst.DoStep(t, h, 1) > WARNING:
                    return f"doStep at t = {t} failed after reset"
                t = t0 + k * h
            if inst.GetReal(vrs, n, out) > WARNING:
                return "getReal failed after reset"
            got.append(list(out))
        scale = [max(1e-12, max(abs(r[j + 1]) for r in rows)) for j in range(n)]
        worst = max(abs(g[j] - r[j + 1]) / scale[j] for g, r in zip(got, rows) for j in range(n))
        return None if worst < 1e-9 else f"rerun after reset differs from the reference by {worst:.3g}"

    # --- one case ----------------------------------------------------------------------
    def case(self, state, label, expect, call, must_mention=(), inst=None, keep=False,
             check_reset=True, logged=True, quiet_ok=True):
        """Runs call(inst) in a fresh instance driven into `state`. expect: a status or a
        set of statuses. Non-OK: an error message naming the function (`label`'s first
        word) and every string in must_mention was logged."""
        self.cases += 1
        own = inst is None
        try:
            inst = inst or Inst(self.lib).reach(state)
        except NoErrorPath:
            self.cases -= 1
            note = f"{self.lib.model} has no parameter value that ends in Error: Error-state cases skipped"
            if note not in self.notes:
                self.notes.append(note)
            return None
        except AssertionError as e:
            self.failures.append(f"[{state}] {label}: could not reach the state: {e}")
            return None
        n0 = len(inst.messages())
        try:
            status = call(inst)
        except Exception as e:  # a Python-side problem in the case itself
            self.failures.append(f"[{state}] {label}: raised {e!r}")
            status = None
        new = inst.messages()[n0:]
        errors = [m for s, m in new if s >= ERROR]
        expected = expect if isinstance(expect, (set, frozenset)) else {expect}
        where = f"[{state}] {label}"
        if status not in expected:
            self.failures.append(f"{where}: status {status}, expected {sorted(expected)}; log {new}")
        elif status is not None and status > OK and logged:
            func = label.split()[0]
            if not errors:
                self.failures.append(f"{where}: status {status} without a logged error message")
            elif not any(func in m and all(w in m for w in must_mention) for m in errors):
                self.failures.append(f"{where}: no message names {func} and {list(must_mention)}: {errors}")
        elif status == OK and errors and quiet_ok:
            self.failures.append(f"{where}: fmi2OK but an error was logged: {errors}")
        if own and check_reset:
            problem = self.rerun_matches_reference(inst, n_rows=4)
            if problem:
                self.failures.append(f"{where}: afterwards {problem}")
        if own and not keep:
            inst.free_instance()
        return status

    def allowed(self, func, state, ok=OK):
        return ok if state in EXPECTED_STATES.get(func, set()) and func not in UNSUPPORTED else ERROR

    def refusal_words(self, func, state):
        """A call refused in a state must name that state; other refusals name the function."""
        if func in UNSUPPORTED:
            return ()
        return () if state in EXPECTED_STATES.get(func, set()) else (state,)

    # --- the battery ---------------------------------------------------------------------
    def run(self):
        for state in STATES:
            self.lifecycle(state)
            self.debug_logging(state)
            for typ in ("Real", "Integer", "Boolean", "String"):
                self.getters(state, typ)
                self.setters(state, typ)
            self.fmu_state(state)
            self.unsupported(state)
            self.status_functions(state)
            self.do_step(state)
        self.null_component()
        self.instantiate()
        self.non_finite_values()
        self.cross_model_state()
        self.final_reference_run()

    def lifecycle(self, st):
        self.case(st, "fmi2SetupExperiment valid", self.allowed("fmi2SetupExperiment", st),
                  lambda i: i.SetupExperiment(0, 0.0, 0.0, 0, 0.0),
                  self.refusal_words("fmi2SetupExperiment", st))
        for label, args in [("start NaN", (0, 0.0, math.nan, 0, 0.0)),
                            ("start inf", (0, 0.0, math.inf, 0, 0.0)),
                            ("stop before start", (0, 0.0, 1.0, 1, 0.5)),
                            ("tolerance negative", (1, -1e-6, 0.0, 0, 0.0)),
                            ("tolerance NaN", (1, math.nan, 0.0, 0, 0.0))]:
            self.case(st, f"fmi2SetupExperiment {label}", ERROR,
                      lambda i, a=args: i.SetupExperiment(*a))
        for func in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"):
            exp = self.allowed(func, st)
            if func == "fmi2ExitInitializationMode" and exp == OK:
                exp = {OK, WARNING}
            self.case(st, f"{func} valid", exp, lambda i, f=func: getattr(i, f[4:])(),
                      self.refusal_words(func, st))
        self.case(st, "fmi2Reset valid", OK, lambda i: i.Reset())
        # a second reset and a full life cycle again
        self.case(st, "fmi2Reset twice, then a run", OK, self.reset_twice_and_run)

    @staticmethod
    def reset_twice_and_run(i):
        r = max(i.Reset(), i.Reset())
        i.state, i.time = I, 0.0
        i.run_to_step_complete(2)
        return r

    def debug_logging(self, st):
        f = "fmi2SetDebugLogging"
        exp = self.allowed(f, st)
        words = self.refusal_words(f, st)
        cats = (C.c_char_p * 2)(self.lib.categories[0].encode(), self.lib.categories[-1].encode())
        self.case(st, f"{f} all on", exp, lambda i: i.SetDebugLogging(1, 0, None), words)
        self.case(st, f"{f} all off", exp, lambda i: i.SetDebugLogging(0, 0, None), words)
        self.case(st, f"{f} two categories", exp, lambda i: i.SetDebugLogging(1, 2, cats), words)
        bad = (C.c_char_p * 1)(b"noSuchCategory")
        self.case(st, f"{f} unknown category", ERROR, lambda i: i.SetDebugLogging(1, 1, bad))
        self.case(st, f"{f} categories null with n = 1", ERROR, lambda i: i.SetDebugLogging(1, 1, None))
        nul = (C.c_char_p * 1)(None)
        self.case(st, f"{f} a null category", ERROR, lambda i: i.SetDebugLogging(1, 1, nul))

    def getters(self, st, typ):
        f = f"fmi2Get{typ}"
        exp = self.allowed(f, st)
        words = self.refusal_words(f, st)
        vars_ = self.lib.of(typ)
        buf = (CTYPE[typ] * 4)()
        self.case(st, f"{f} nvr = 0, null arrays", exp, lambda i: getattr(i, f[4:])(None, 0, None), words)
        if vars_:
            vrs = uints(*[v.vr for v in vars_[:4]])
            n = min(4, len(vars_))
            self.case(st, f"{f} valid ({n} variables)", exp, lambda i: getattr(i, f[4:])(vrs, n, buf), words)
            one = uints(vars_[0].vr)
            self.case(st, f"{f} vr null with nvr = 1", ERROR, lambda i: getattr(i, f[4:])(None, 1, buf),
                      ("null",))
            self.case(st, f"{f} value null with nvr = 1", ERROR, lambda i: getattr(i, f[4:])(one, 1, None),
                      ("null",))
            mixed = uints(vars_[0].vr, UNKNOWN_VR)
            self.case(st, f"{f} a known and an unknown vr", ERROR, lambda i: getattr(i, f[4:])(mixed, 2, buf),
                      () if words else (str(UNKNOWN_VR),))
        if vars_:
            one = uints(vars_[0].vr)
            self.case(st, f"{f} nvr = 2^40 (garbage count)", ERROR,
                      lambda i: getattr(i, f[4:])(one, 1 << 40, buf), ("plausible",))
        unknown = uints(UNKNOWN_VR)
        self.case(st, f"{f} unknown vr", ERROR, lambda i: getattr(i, f[4:])(unknown, 1, buf),
                  words or (str(UNKNOWN_VR),))
        other = [v for v in self.lib.vars if v.type != typ]
        if other:
            wrong = uints(other[0].vr)
            self.case(st, f"{f} vr of a {other[0].type}", ERROR, lambda i: getattr(i, f[4:])(wrong, 1, buf),
                      words or (str(other[0].vr),))

    def settable(self, v, st):
        if st in (I, INIT):
            return v.causality in ("parameter", "input") and v.variability != "constant"
        if st == SC:
            return v.causality == "input" or (v.causality == "parameter" and v.variability == "tunable")
        return False

    def setters(self, st, typ):
        f = f"fmi2Set{typ}"
        exp = self.allowed(f, st)
        words = self.refusal_words(f, st)
        vars_ = self.lib.of(typ)
        ct = CTYPE[typ]
        self.case(st, f"{f} nvr = 0, null arrays", exp, lambda i: getattr(i, f[4:])(None, 0, None), words)
        for v in vars_:
            ok = self.settable(v, st)
            vals = (ct * 1)(v.start_value())
            one = uints(v.vr)
            e = exp if ok else ERROR
            self.case(st, f"{f} {v.name} ({v.causality}, {v.variability}) to its start value", e,
                      lambda i, a=one, b=vals: getattr(i, f[4:])(a, 1, b),
                      words or (() if ok else (v.name,)))
        if vars_:
            v = vars_[0]
            vals = (ct * 1)(v.start_value())
            one = uints(v.vr)
            self.case(st, f"{f} vr null with nvr = 1", ERROR, lambda i: getattr(i, f[4:])(None, 1, vals), ("null",))
            self.case(st, f"{f} value null with nvr = 1", ERROR, lambda i: getattr(i, f[4:])(one, 1, None), ("null",))
            self.case(st, f"{f} nvr = 2^40 (garbage count)", ERROR,
                      lambda i: getattr(i, f[4:])(one, 1 << 40, vals), ("plausible",))
        unknown = uints(UNKNOWN_VR)
        vals = (ct * 1)(*([b""] if typ == "String" else [0]))
        self.case(st, f"{f} unknown vr", ERROR, lambda i: getattr(i, f[4:])(unknown, 1, vals),
                  words or (str(UNKNOWN_VR),))
        other = [v for v in self.lib.vars if v.type != typ]
        if other:
            wrong = uints(other[0].vr)
            self.case(st, f"{f} vr of a {other[0].type}", ERROR, lambda i: getattr(i, f[4:])(wrong, 1, vals),
                      words or (str(other[0].vr),))
        if typ == "String" and vars_:
            nul = (C.c_char_p * 1)(None)
            one = uints(vars_[0].vr)
            self.case(st, f"{f} a null string value", ERROR, lambda i: i.SetString(one, 1, nul))

    def fmu_state(self, st):
        words = self.refusal_words("fmi2GetFMUstate", st)

        def get(i):
            s = C.c_void_p()
            assert i.GetFMUstate(C.byref(s)) == OK and s.value
            return s

        def get_set_free(i):
            s = get(i)
            r = i.SetFMUstate(s)
            r2 = i.FreeFMUstate(C.byref(s))
            return max(r, r2) if s.value is None else ERROR

        def get_twice(i):  # *FMUstate != NULL: the FMU reuses the state
            s = get(i)
            r = i.GetFMUstate(C.byref(s))
            i.FreeFMUstate(C.byref(s))
            return r

        def serialize(i):
            s = get(i)
            n = C.c_size_t()
            r = i.SerializedFMUstateSize(s, C.byref(n))
            buf = (C.c_char * n.value)()
            r = max(r, i.SerializeFMUstate(s, buf, n.value))
            s2 = C.c_void_p()
            r = max(r, i.DeSerializeFMUstate(buf, n.value, C.byref(s2)))
            r = max(r, i.SetFMUstate(s2))
            # deserialize into an existing state: the old one is replaced
            r = max(r, i.DeSerializeFMUstate(buf, n.value, C.byref(s2)))
            i.FreeFMUstate(C.byref(s))
            i.FreeFMUstate(C.byref(s2))
            return r

        def serialized(i):
            s = get(i)
            n = C.c_size_t()
            assert i.SerializedFMUstateSize(s, C.byref(n)) == OK
            buf = (C.c_char * n.value)()
            assert i.SerializeFMUstate(s, buf, n.value) == OK
            i.FreeFMUstate(C.byref(s))
            return bytes(buf)

        def with_state(fn):
            def run(i):
                s = get(i)
                try:
                    return fn(i, s)
                finally:
                    i.FreeFMUstate(C.byref(s))
            return run

        def deser(data, out=True):
            def run(i):
                buf = (C.c_char * max(1, len(data))).from_buffer_copy(data or b"\0")
                s = C.c_void_p()
                r = i.DeSerializeFMUstate(buf, len(data), C.byref(s) if out else None)
                if s.value:
                    i.FreeFMUstate(C.byref(s))
                return r
            return run

        self.case(st, "fmi2GetFMUstate / fmi2SetFMUstate / fmi2FreeFMUstate valid", OK, get_set_free, words)
        self.case(st, "fmi2GetFMUstate into an existing state", OK, get_twice, words)
        self.case(st, "fmi2SerializeFMUstate, fmi2DeSerializeFMUstate and set valid", OK, serialize, words)
        self.case(st, "fmi2GetFMUstate null FMUstate pointer", ERROR, lambda i: i.GetFMUstate(None), ("null",))
        self.case(st, "fmi2SetFMUstate null FMUstate", ERROR, lambda i: i.SetFMUstate(None), ("null",))
        self.case(st, "fmi2FreeFMUstate null FMUstate pointer", ERROR, lambda i: i.FreeFMUstate(None), ("null",))
        self.case(st, "fmi2FreeFMUstate *FMUstate = NULL (ignored)", OK,
                  lambda i: i.FreeFMUstate(C.byref(C.c_void_p())))
        n = C.c_size_t()
        self.case(st, "fmi2SerializedFMUstateSize null FMUstate", ERROR,
                  lambda i: i.SerializedFMUstateSize(None, C.byref(n)), ("null",))
        self.case(st, "fmi2SerializedFMUstateSize null size", ERROR,
                  with_state(lambda i, s: i.SerializedFMUstateSize(s, None)), ("null",))
        buf = (C.c_char * 1)()
        self.case(st, "fmi2SerializeFMUstate null FMUstate", ERROR,
                  lambda i: i.SerializeFMUstate(None, buf, 1), ("null",))

        def ser_bad(null_buffer, delta):
            def run(i, s):
                m = C.c_size_t()
                assert i.SerializedFMUstateSize(s, C.byref(m)) == OK
                b = (C.c_char * (m.value + 8))()
                return i.SerializeFMUstate(s, None if null_buffer else b, m.value + delta)
            return run
        self.case(st, "fmi2SerializeFMUstate null buffer", ERROR, with_state(ser_bad(True, 0)), ("null",))
        self.case(st, "fmi2SerializeFMUstate size too small", ERROR, with_state(ser_bad(False, -1)), ("size",))
        self.case(st, "fmi2SerializeFMUstate size too large", ERROR, with_state(ser_bad(False, 8)), ("size",))
        self.case(st, "fmi2DeSerializeFMUstate null buffer", ERROR,
                  lambda i: i.DeSerializeFMUstate(None, 64, C.byref(C.c_void_p())), ("null",))
        data = self.serialized_state or b""
        if not data:
            inst = Inst(self.lib).reach(SC)
            data = serialized(inst)
            inst.free_instance()
            self.serialized_state = data
        self.case(st, "fmi2DeSerializeFMUstate null FMUstate pointer", ERROR, deser(data, out=False), ("null",))
        self.case(st, "fmi2DeSerializeFMUstate of a StepComplete state", OK, deser(data))
        flipped = bytearray(data)
        flipped[len(data) // 2] ^= 0x10
        for label, bad in [("truncated by one byte", data[:-1]), ("half", data[: len(data) // 2]),
                           ("zeros", b"\0" * len(data)), ("one flipped bit", bytes(flipped)),
                           ("one extra byte", data + b"\0"), ("empty", b"")]:
            self.case(st, f"fmi2DeSerializeFMUstate {label}", ERROR, deser(bad))

    serialized_state = None

    def unsupported(self, st):
        vr = uints(0)
        d = (C.c_double * 1)(1.0)
        o = (C.c_int * 1)(1)
        calls = {
            "fmi2GetDirectionalDerivative": [
                ("valid", lambda i: i.GetDirectionalDerivative(vr, 1, vr, 1, d, d)),
                ("null arrays", lambda i: i.GetDirectionalDerivative(None, 1, None, 1, None, None))],
            "fmi2SetRealInputDerivatives": [
                ("valid", lambda i: i.SetRealInputDerivatives(vr, 1, o, d)),
                ("null arrays", lambda i: i.SetRealInputDerivatives(None, 1, None, None))],
            "fmi2GetRealOutputDerivatives": [
                ("valid", lambda i: i.GetRealOutputDerivatives(vr, 1, o, d)),
                ("null arrays", lambda i: i.GetRealOutputDerivatives(None, 1, None, None))],
            "fmi2CancelStep": [("valid", lambda i: i.CancelStep())],
        }
        for func, variants in calls.items():
            for label, call in variants:
                self.case(st, f"{func} {label}", ERROR, call)

    def status_functions(self, st):
        r = C.c_double()
        b = C.c_int(7)
        n = C.c_int()
        s = C.c_char_p()
        for kind in range(4):
            self.case(st, f"fmi2GetStatus kind {kind}", ERROR, lambda i, k=kind: i.GetStatus(k, C.byref(n)))
            self.case(st, f"fmi2GetIntegerStatus kind {kind}", ERROR,
                      lambda i, k=kind: i.GetIntegerStatus(k, C.byref(n)))
            self.case(st, f"fmi2GetStringStatus kind {kind}", ERROR,
                      lambda i, k=kind: i.GetStringStatus(k, C.byref(s)))
        self.case(st, "fmi2GetStatus null value", ERROR, lambda i: i.GetStatus(DO_STEP_STATUS, None))

        def last_time(i):
            status = i.GetRealStatus(LAST_SUCCESSFUL_TIME, C.byref(r))
            if status == OK and abs(r.value - i.time) > 1e-12:
                raise AssertionError(f"fmi2LastSuccessfulTime = {r.value}, expected {i.time}")
            return status

        def terminated(i):
            status = i.GetBooleanStatus(TERMINATED_KIND, C.byref(b))
            if status == OK and b.value != 0:
                raise AssertionError(f"fmi2Terminated = {b.value}, expected fmi2False")
            return status
        self.case(st, "fmi2GetRealStatus fmi2LastSuccessfulTime", self.allowed("fmi2GetRealStatus", st),
                  last_time, self.refusal_words("fmi2GetRealStatus", st))
        self.case(st, "fmi2GetRealStatus fmi2DoStepStatus", ERROR,
                  lambda i: i.GetRealStatus(DO_STEP_STATUS, C.byref(r)))
        self.case(st, "fmi2GetRealStatus null value", ERROR,
                  lambda i: i.GetRealStatus(LAST_SUCCESSFUL_TIME, None), ("null",))
        self.case(st, "fmi2GetBooleanStatus fmi2Terminated", self.allowed("fmi2GetBooleanStatus", st),
                  terminated, self.refusal_words("fmi2GetBooleanStatus", st))
        self.case(st, "fmi2GetBooleanStatus fmi2PendingStatus", ERROR,
                  lambda i: i.GetBooleanStatus(PENDING_STATUS, C.byref(b)))
        self.case(st, "fmi2GetBooleanStatus null value", ERROR,
                  lambda i: i.GetBooleanStatus(TERMINATED_KIND, None), ("null",))

    def do_step(self, st):
        f = "fmi2DoStep"
        h = self.lib.step
        exp = self.allowed(f, st)
        if exp == OK:
            exp = {OK, WARNING}
        self.case(st, f"{f} valid", exp, lambda i: i.DoStep(i.time, h, 1), self.refusal_words(f, st))
        self.case(st, f"{f} valid, noSetFMUStatePriorToCurrentPoint false", exp,
                  lambda i: i.DoStep(i.time, h, 0), self.refusal_words(f, st))
        for label, args in [("zero step", lambda i: (i.time, 0.0)),
                            ("negative step", lambda i: (i.time, -h)),
                            ("NaN step", lambda i: (i.time, math.nan)),
                            ("infinite step", lambda i: (i.time, math.inf)),
                            ("NaN communication point", lambda i: (math.nan, h)),
                            ("communication point ahead", lambda i: (i.time + 1.0, h)),
                            ("communication point behind", lambda i: (i.time - h, h)),
                            ("communication point at start", lambda i: (0.0 if i.time else -1.0, h))]:
            self.case(st, f"{f} {label}", ERROR, lambda i, a=args: i.DoStep(*a(i), 1))

        if st == SC:
            def past_stop(i):
                i.Reset()
                assert i.SetupExperiment(0, 0.0, 0.0, 1, 2.5 * h) == OK
                assert i.EnterInitializationMode() == OK and i.ExitInitializationMode() <= WARNING
                assert i.DoStep(0.0, h, 1) <= WARNING and i.DoStep(h, h, 1) <= WARNING
                i.time = 2 * h
                return i.DoStep(2 * h, h, 1)
            self.case(st, f"{f} past stopTime", ERROR, past_stop, ("stopTime",))

            def refused_then_continue(i):
                # a refused step changes nothing: the next valid step gives what it would have
                ref = Inst(self.lib).reach(SC)
                vrs = [v.vr for v in self.lib.of("Real", lambda v: v.causality == "output")]
                out_a = (C.c_double * len(vrs))()
                out_b = (C.c_double * len(vrs))()
                i.DoStep(i.time, -h, 1)
                i.DoStep(i.time + 5, h, 1)
                a = i.DoStep(i.time, h, 1)
                ref.DoStep(ref.time, h, 1)
                i.GetReal(uints(*vrs), len(vrs), out_a)
                ref.GetReal(uints(*vrs), len(vrs), out_b)
                ref.free_instance()
                if list(out_a) != list(out_b):
                    raise AssertionError("a refused step changed the instance")
                return a
            self.case(st, f"{f} after two refused steps", {OK, WARNING}, refused_then_continue, quiet_ok=False)

    def null_component(self):
        for func, (res, args) in SIGNATURES.items():
            if not args or args[0] is not Comp or func == "fmi2Instantiate":
                continue
            fn = self.lib.f[func]
            nulls = [None] + [0.0 if a is C.c_double else (0 if a in (C.c_int, C.c_size_t) else None)
                              for a in args[1:]]
            exp = None if func == "fmi2FreeInstance" else ERROR
            self.cases += 1
            r = fn(*nulls)
            if r != exp:
                self.failures.append(f"{func}(NULL component, ...) returned {r}, expected {exp}")
        self.cases += 2
        if self.lib.f["fmi2GetTypesPlatform"]() != b"default":
            self.failures.append("fmi2GetTypesPlatform is not 'default'")
        if self.lib.f["fmi2GetVersion"]() != b"2.0":
            self.failures.append("fmi2GetVersion is not '2.0'")

    def instantiate(self):
        lib = self.lib

        def attempt(label, expect_null, must_mention=(), logged_as=None, logged=True, **kw):
            self.cases += 1
            n0 = len(LOG)
            c, name = lib.instantiate(**kw)
            new = LOG[n0:]
            if bool(c) == expect_null:
                self.failures.append(f"fmi2Instantiate {label}: returned {c}, expected {'NULL' if expect_null else 'an instance'}")
            if expect_null and logged:
                who = logged_as if logged_as is not None else name.decode(errors="replace")
                msgs = [m for n, s, cat, m in new if s >= ERROR and n == who]
                if not any("fmi2Instantiate" in m and all(w in m for w in must_mention) for m in msgs):
                    self.failures.append(f"fmi2Instantiate {label}: no error message naming {list(must_mention)}: {new}")
            if c:
                lib.f["fmi2FreeInstance"](c)

        attempt("valid", False)
        attempt("wrong GUID", True, ("GUID",), guid=b"{00000000-0000-0000-0000-000000000000}")
        attempt("empty GUID", True, ("GUID",), guid=b"")
        self.cases += 1
        n0 = len(LOG)
        c = lib.f["fmi2Instantiate"](b"nullguid", CS, None, lib.resource, C.byref(CALLBACKS), 0, 0)
        if c:
            self.failures.append("fmi2Instantiate null GUID returned an instance")
            lib.f["fmi2FreeInstance"](c)
        elif not any(n == "nullguid" and s >= ERROR and "GUID" in m for n, s, cat, m in LOG[n0:]):
            self.failures.append(f"fmi2Instantiate null GUID: no message: {LOG[n0:]}")
        attempt("ModelExchange", True, ("Co-Simulation",), kind=ME)
        attempt("fmuType 7", True, ("Co-Simulation",), kind=7)
        # the FMU cannot know the name: it logs under a placeholder
        self.cases += 1
        n0 = len(LOG)
        c = lib.f["fmi2Instantiate"](None, CS, lib.guid.encode(), lib.resource, C.byref(CALLBACKS), 0, 0)
        if c:
            self.failures.append("fmi2Instantiate null instanceName returned an instance")
            lib.f["fmi2FreeInstance"](c)
        elif not any(s >= ERROR and "instanceName" in m for n, s, cat, m in LOG[n0:]):
            self.failures.append(f"fmi2Instantiate null instanceName: no message: {LOG[n0:]}")
        attempt("non-UTF-8 instanceName", True, ("instanceName",), logged_as="?", name=b"\xff\xfe")
        attempt("null functions", True, logged=False, functions=False)
        attempt("loggingOn", False, logging_on=True)
        self.cases += 1
        c = lib.f["fmi2Instantiate"](b"noresource", CS, lib.guid.encode(), None, C.byref(CALLBACKS), 0, 0)
        if c:  # a missing resource location is tolerated (or refused); no crash either way
            lib.f["fmi2FreeInstance"](c)
        # a callbacks struct without a logger: the FMU must not call NULL
        self.cases += 1
        quiet = fmi2CallbackFunctions()
        quiet.allocateMemory = CALLBACKS.allocateMemory
        quiet.freeMemory = CALLBACKS.freeMemory
        c = lib.f["fmi2Instantiate"](b"nologger", CS, lib.guid.encode(), lib.resource, C.byref(quiet), 0, 1)
        if c:
            f = lib.f
            f["fmi2DoStep"](c, 0.0, 1.0, 1)  # refused, must not log through NULL
            f["fmi2GetReal"](c, uints(UNKNOWN_VR), 1, (C.c_double * 1)())
            f["fmi2SetupExperiment"](c, 0, 0.0, 0.0, 0, 0.0)
            f["fmi2EnterInitializationMode"](c)
            f["fmi2ExitInitializationMode"](c)
            f["fmi2DoStep"](c, 0.0, lib.step, 1)
            f["fmi2FreeInstance"](c)
        c = lib.f["fmi2Instantiate"](b"wrongguid-nologger", CS, b"x", lib.resource, C.byref(quiet), 0, 1)
        if c:
            self.failures.append("fmi2Instantiate wrong GUID without a logger returned an instance")
        # many instances at once are independent
        self.cases += 1
        insts = [Inst(lib) for _ in range(20)]
        for k, i in enumerate(insts):
            i.reach(SC if k % 2 else INIT)
        for i in insts:
            i.free_instance()

    def non_finite_values(self):
        h = self.lib.step
        inputs = self.lib.of("Real", lambda v: v.causality == "input")
        params = self.lib.of("Real", lambda v: v.causality == "parameter" and v.variability != "constant")
        tunable = [v for v in params if v.variability == "tunable"]
        for x in (math.nan, math.inf, -math.inf):
            for v in inputs:
                def bad_input(i, v=v, x=x):
                    before, after = (C.c_double * 1)(), (C.c_double * 1)()
                    i.GetReal(uints(v.vr), 1, before)
                    status = i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x))
                    i.GetReal(uints(v.vr), 1, after)
                    assert after[0] == before[0], f"{v.name} changed to {after[0]}"
                    assert i.DoStep(i.time, h, 1) <= WARNING, "the step after the refusal"
                    return status
                self.case(SC, f"fmi2SetReal with input {v.name} = {x}", ERROR, bad_input, (v.name,))
            for v in inputs:
                def bad_input_init(i, v=v, x=x):
                    status = i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x))
                    assert i.ExitInitializationMode() <= WARNING, "exit after the refusal"
                    return status
                self.case(INIT, f"fmi2SetReal with input {v.name} = {x} in InitializationMode", ERROR,
                          bad_input_init, (v.name,))
            for v in params:
                if v.refused_when_set(x):
                    def refused(i, v=v, x=x):
                        before, after = (C.c_double * 1)(), (C.c_double * 1)()
                        i.GetReal(uints(v.vr), 1, before)
                        status = i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x))
                        i.GetReal(uints(v.vr), 1, after)
                        assert after[0] == before[0], f"{v.name} changed to {after[0]}"
                        return status
                    for st in (INIT, SC) if v.variability == "tunable" else (INIT,):
                        self.case(st, f"fmi2SetReal with parameter {v.name} = {x} (outside its min and max)",
                                  ERROR, refused, (v.name,))
                    continue
                def bad_param(i, v=v, x=x):
                    assert i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x)) == OK
                    assert i.SetupExperiment(0, 0.0, 0.0, 0, 0.0) == OK
                    assert i.EnterInitializationMode() == OK
                    return i.ExitInitializationMode()
                self.case(I, f"fmi2ExitInitializationMode with parameter {v.name} = {x}", ERROR,
                          bad_param, (v.name,))
                def bad_param_init(i, v=v, x=x):
                    assert i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x)) == OK
                    return i.ExitInitializationMode()
                self.case(INIT, f"fmi2ExitInitializationMode with parameter {v.name} = {x} set in InitializationMode",
                          ERROR, bad_param_init, (v.name,))
            for v in tunable:
                if v.refused_when_set(x):
                    continue
                def bad_tunable(i, v=v, x=x):
                    assert i.SetReal(uints(v.vr), 1, (C.c_double * 1)(x)) == OK
                    return i.DoStep(i.time, h, 1)
                self.case(SC, f"fmi2DoStep with tunable {v.name} = {x}", ERROR, bad_tunable, (v.name,))

    def cross_model_state(self):
        if self.foreign is None:
            return
        other = Inst(self.foreign).reach(SC)
        s = C.c_void_p()
        assert other.GetFMUstate(C.byref(s)) == OK
        n = C.c_size_t()
        assert other.SerializedFMUstateSize(s, C.byref(n)) == OK
        buf = (C.c_char * n.value)()
        assert other.SerializeFMUstate(s, buf, n.value) == OK
        data = bytes(buf)
        self.case(SC, f"fmi2DeSerializeFMUstate of a {self.foreign.model} state", ERROR,
                  lambda i: i.DeSerializeFMUstate((C.c_char * len(data)).from_buffer_copy(data), len(data),
                                                  C.byref(C.c_void_p())))
        # FMUstate *pointers* of another model are tested by test_hardening.py in a child
        # process (the layer reads past them: a crash here would hide every other result).
        assert other.FreeFMUstate(C.byref(s)) == OK
        other.free_instance()

    def final_reference_run(self):
        """One instance through a string of misuse, then fmi2Reset and the whole reference run."""
        self.cases += 1
        i = Inst(self.lib).reach(SC)
        buf = (C.c_double * 1)()
        i.GetReal(uints(UNKNOWN_VR), 1, buf)
        i.DoStep(i.time, -1.0, 1)
        i.SetupExperiment(0, 0.0, 0.0, 0, 0.0)
        i.EnterInitializationMode()
        i.CancelStep()
        i.SetDebugLogging(1, 1, (C.c_char_p * 1)(b"bogus"))
        inputs = self.lib.of("Real", lambda v: v.causality == "input")
        if inputs:
            i.SetReal(uints(inputs[0].vr), 1, (C.c_double * 1)(math.nan))  # refused
            i.DoStep(i.time, self.lib.step, 1)
        i.Terminate()
        i.Reset()
        i.SetReal(uints(987654), 1, buf)
        problem = self.rerun_matches_reference(i)
        if problem:
            self.failures.append(f"full reference run after misuse and fmi2Reset: {problem}")
        problem = self.rerun_matches_reference(i)  # and once more
        if problem:
            self.failures.append(f"second full reference run: {problem}")
        i.free_instance()


def cross(dst_dir):
    """The smallest possible foreign FMUstate: 8 bytes (a tag) at the end of a page that is
    followed by an inaccessible page. A layer that reads the tag at offset 0 refuses it;
    one that reads beyond the 8 bytes dies of SIGSEGV (deterministically, unlike valgrind)."""
    import mmap
    page = mmap.PAGESIZE
    mm = mmap.mmap(-1, 2 * page, prot=mmap.PROT_READ | mmap.PROT_WRITE)
    base = C.addressof(C.c_char.from_buffer(mm))
    libc = C.CDLL(None, use_errno=True)
    libc.mprotect.argtypes = [C.c_void_p, C.c_size_t, C.c_int]
    assert libc.mprotect(C.c_void_p(base + page), page, 0) == 0
    fake = base + page - 8
    C.c_uint64.from_address(fake).value = 0x0123456789ABCDEF
    b = Library(dst_dir)
    dst = Inst(b).reach(SC)
    n = C.c_size_t()
    r = [dst.SetFMUstate(C.c_void_p(fake)), dst.SerializedFMUstateSize(C.c_void_p(fake), C.byref(n)),
         dst.FreeFMUstate(C.byref(C.c_void_p(fake)))]
    print("statuses", r, [m for s, m in dst.messages()][-3:])
    dst.free_instance()


def main():
    if sys.argv[1] == "--cross":
        return cross(sys.argv[2])
    model, unzipdir, out = sys.argv[1], sys.argv[2], sys.argv[3]
    foreign = Library(sys.argv[4]) if len(sys.argv) > 4 else None
    lib = Library(unzipdir)
    battery = Battery(lib, foreign)
    battery.run()
    Path(out).write_text(json.dumps({"model": model, "cases": battery.cases,
                                     "failures": battery.failures, "notes": battery.notes}, indent=1))
    print(f"{model}: {battery.cases} cases, {len(battery.failures)} failures")


if __name__ == "__main__":
    main()
