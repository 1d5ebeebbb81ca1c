"""FMI 3.0 Co-Simulation API misuse battery, run against the shared library of one
FMU's FMI 3.0 archive (<Id>-fmi3.fmu) through ctypes (no fmpy wrapper between us
and the binary).

    python tests/misuse3.py <ModelIdentifier> <unzipped FMI 3.0 FMU dir> <result.json>

Drives fresh instances into each reachable state of the CS state machine without
event mode (Instantiated, InitializationMode, StepMode, Terminated, and the state
after an fmi3Error) and calls every one of the 75 fmi3 functions there with valid
arguments; then null pointers, nValues that differ from the number of references,
unknown and wrong-type value references, the types this FMU has no variable of,
bad step arguments and refused instantiations. The expected status of each call
comes from EXPECTED_STATES below, written from the FMI 3.0 standard (section 4.2,
the CS state machine), not from the FMU's code. Every refused call must come with
a logged message of status >= fmi3Error that names the fmi3 function (and, for a
call refused in a state, the state); an OK call must not log an error. After each
case the instance must accept fmi3Reset and then re-run a few steps exactly as a
fresh instance does.

It runs as a separate process so that the calling test can tell a crash (signal,
abort) from a failed expectation. The result file is JSON:
{"cases": n, "failures": [...], "error_state": bool} (whether a parameter value reaches Error).
"""

import ctypes as C
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

OK, WARNING, DISCARD, ERROR, FATAL = range(5)

STATES = ["Instantiated", "InitializationMode", "StepMode", "Terminated", "Error"]
ALL = set(STATES)
I, INIT, STEP, T, E = STATES
GET_STATES = {INIT, STEP, T, E}
SET_STATES = {I, INIT, STEP}

# FMI 3.0 (section 4.2, Co-Simulation without event mode): the states, of the five
# reachable ones, in which each function the FMU provides may be called.
EXPECTED_STATES = {
    "fmi3SetDebugLogging": ALL,
    "fmi3EnterInitializationMode": {I},
    "fmi3ExitInitializationMode": {INIT},
    "fmi3Terminate": {STEP},
    "fmi3Reset": ALL,
    **{f"fmi3Get{t}": GET_STATES for t in ("Float64", "Int32", "Boolean", "String")},
    **{f"fmi3Set{t}": SET_STATES for t in ("Float64", "Int32", "Boolean", "String")},
    **{f: ALL for f in ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState",
                         "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
                         "fmi3DeserializeFMUState")},
    "fmi3DoStep": {STEP},
}
# The get and set functions of types the FMU has no variable of: OK for an empty
# list of references where the call is allowed (checked separately with a reference).
ABSENT_TYPES = ["Float32", "Int8", "UInt8", "Int16", "UInt16", "UInt32", "Int64", "UInt64",
                "Binary", "Clock"]
for _t in ABSENT_TYPES:
    EXPECTED_STATES[f"fmi3Get{_t}"] = GET_STATES
    EXPECTED_STATES[f"fmi3Set{_t}"] = SET_STATES
# hasEventMode="false", no clocks, no structural parameters, Co-Simulation only,
# no derivatives, no per-element dependencies: fmi3Error with a reason in every state.
NOT_PROVIDED = {
    "fmi3EnterEventMode", "fmi3GetNumberOfVariableDependencies", "fmi3GetVariableDependencies",
    "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative", "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode", "fmi3GetIntervalDecimal", "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal", "fmi3GetShiftFraction", "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction", "fmi3SetShiftDecimal", "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep", "fmi3SetTime", "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates", "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates", "fmi3EnterStepMode", "fmi3GetOutputDerivatives",
    "fmi3ActivateModelPartition",
}
# Called outside the state loop: instantiation and freeing.
NOT_IN_STATE_LOOP = {"fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                     "fmi3InstantiateScheduledExecution", "fmi3FreeInstance"}

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
LOG = []


@LOGGER
def _log(env, status, category, message):
    LOG.append((status, category.decode(), message.decode(errors="replace")))


def vrs(*v):
    return (C.c_uint32 * len(v))(*v)


class Var:
    def __init__(self, el):
        self.type = el.tag
        self.name = el.get("name")
        self.vr = int(el.get("valueReference"))
        self.causality = el.get("causality", "local")
        self.variability = el.get("variability")
        self.start = el.get("start")
        self.min = el.get("min")
        self.max = el.get("max")
        # The project's convention for strict bounds, as FMI 3.0 carries it.
        b = el.find("Annotations/Annotation[@type='fmu_export']/Bounds")
        self.min_exclusive = b is not None and b.get("minExclusive") == "true"
        self.max_exclusive = b is not None and b.get("maxExclusive") == "true"


class Library:
    def __init__(self, model, unzipped):
        self.model = model
        self.dir = Path(unzipped)
        root = ET.parse(self.dir / "modelDescription.xml").getroot()
        assert root.get("fmiVersion") == "3.0"
        self.token = root.get("instantiationToken").encode()
        self.vars = [Var(v) for v in root.find("ModelVariables")]
        de = root.find("DefaultExperiment")
        self.step = float(de.get("stepSize"))
        self.dll = C.CDLL(str(self.dir / "binaries" / "x86_64-linux" / f"{model}.so"))
        for name in ("fmi3InstantiateCoSimulation", "fmi3InstantiateModelExchange",
                     "fmi3InstantiateScheduledExecution"):
            getattr(self.dll, name).restype = C.c_void_p
        self.dll.fmi3GetVersion.restype = C.c_char_p
        self.dll.fmi3FreeInstance.restype = None

    def of(self, type_, pred=lambda v: True):
        return [v for v in self.vars if v.type == type_ and pred(v)]

    def instantiate(self, name=b"misuse", token=None, n_required=0, logging=False):
        return self.dll.fmi3InstantiateCoSimulation(
            C.c_char_p(name), C.c_char_p(self.token if token is None else token),
            C.c_char_p(str(self.dir / "resources").encode() + b"/"), C.c_bool(False),
            C.c_bool(logging), C.c_bool(False), C.c_bool(False), vrs(7), C.c_size_t(n_required),
            C.c_void_p(None), _log, C.c_void_p(None))


class Instance:
    def __init__(self, lib):
        self.lib = lib
        self.c = lib.instantiate()
        assert self.c, "fmi3InstantiateCoSimulation returned NULL"
        self.c = C.c_void_p(self.c)
        self.time = 0.0

    def call(self, name, *args):
        return getattr(self.lib.dll, name)(self.c, *args)

    def free(self):
        self.lib.dll.fmi3FreeInstance(self.c)

    def enter_init(self):
        return self.call("fmi3EnterInitializationMode", C.c_bool(False), C.c_double(0.0),
                         C.c_double(0.0), C.c_bool(False), C.c_double(0.0))

    def do_step(self, h=None, t=None):
        flags = [C.c_bool(), C.c_bool(), C.c_bool()]
        last = C.c_double(-1.0)
        s = self.call("fmi3DoStep", C.c_double(self.time if t is None else t),
                      C.c_double(self.lib.step if h is None else h), C.c_bool(True),
                      *(C.byref(f) for f in flags), C.byref(last))
        if s <= WARNING:
            self.time = last.value
        return s, [f.value for f in flags], last.value

    def into(self, state):
        if state == I:
            return
        assert self.enter_init() == OK
        if state == INIT:
            return
        assert self.call("fmi3ExitInitializationMode") == OK
        if state == STEP:
            return
        if state == T:
            assert self.call("fmi3Terminate") == OK
            return
        self.into_error()

    def into_error(self):
        """The library's error path: a parameter value the layer accepts and the model
        refuses at fmi3ExitInitializationMode, which ends in Error."""
        path = error_path(self.lib)
        if path is None:
            raise NoErrorPath(self.lib.model)
        v, x = path
        self.call("fmi3Reset")
        self.time = 0.0
        if v.type == "Float64":
            assert self.call("fmi3SetFloat64", vrs(v.vr), C.c_size_t(1), (C.c_double * 1)(x), C.c_size_t(1)) == OK
        else:
            assert self.call("fmi3SetInt32", vrs(v.vr), C.c_size_t(1), (C.c_int32 * 1)(x), C.c_size_t(1)) == OK
        assert self.enter_init() == OK
        assert self.call("fmi3ExitInitializationMode") == ERROR

    def outputs(self):
        out = self.lib.of("Float64", lambda v: v.causality == "output")
        buf = (C.c_double * len(out))()
        assert self.call("fmi3GetFloat64", vrs(*(v.vr for v in out)), C.c_size_t(len(out)), buf,
                         C.c_size_t(len(out))) == OK
        return [buf[k] for k in range(len(out))]


class Battery:
    def __init__(self, lib):
        self.lib = lib
        self.cases = 0
        self.failures = []
        self.fresh = self.run_steps(Instance(lib), free=True)

    def run_steps(self, inst, free=False, n=3):
        inst.into(STEP)
        rows = []
        for _ in range(n):
            s, flags, last = inst.do_step()
            assert s == OK and flags == [False, False, False], (s, flags)
            rows.append((last, inst.outputs()))
        if free:
            inst.free()
        return rows

    def case(self, what, inst, status, expected, func):
        """Records one call's status and its log against the expectation."""
        self.cases += 1
        errors = [m for s, _, m in LOG if s >= ERROR]
        if status != expected:
            self.failures.append(f"{what}: status {status}, expected {expected}; log {errors[-2:]}")
        elif status >= ERROR and not any(m.startswith(func) for m in errors):
            self.failures.append(f"{what}: refused without a logged error naming {func}: {errors[-2:]}")
        elif status == OK and errors:
            self.failures.append(f"{what}: OK but logged errors {errors}")
        if inst is not None:
            LOG.clear()
            r = inst.call("fmi3Reset")
            inst.time = 0.0
            if r != OK:
                self.failures.append(f"{what}: fmi3Reset afterwards returned {r}")
            elif self.run_steps(inst) != self.fresh:
                self.failures.append(f"{what}: after fmi3Reset the run differs from a fresh instance's")
            inst.free()
        LOG.clear()

    # --- every function in every state ---------------------------------------------
    def valid_args(self, name, inst, state):
        """Arguments that are valid apart from the state; buffers the FMU may write.
        A setter takes a variable settable in `state` (an empty call if there is none)."""
        setter = name.startswith("fmi3Set")
        ok = (lambda v: settable(v, state)) if setter else (lambda v: v.causality != "independent")
        by_type = {}
        for t, ct, val in (("Float64", C.c_double, 1.0), ("Int32", C.c_int32, 1), ("Boolean", C.c_bool, True),
                           ("String", C.c_char_p, b"")):
            vs = self.lib.of(t, ok)
            by_type[t] = (vs[0].vr, ct, val) if vs else None
        n = C.c_size_t
        if name in ("fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset"):
            return []
        if name == "fmi3SetDebugLogging":
            return [C.c_bool(True), n(0), None]
        if name == "fmi3EnterInitializationMode":
            return [C.c_bool(False), C.c_double(0.0), C.c_double(0.0), C.c_bool(False), C.c_double(0.0)]
        if name == "fmi3DoStep":
            return [C.c_double(inst.time), C.c_double(self.lib.step), C.c_bool(True),
                    C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(C.c_double())]
        for op in ("Get", "Set"):
            t = name[len("fmi3" + op):] if name.startswith("fmi3" + op) else None
            if t in by_type:
                spec = by_type[t]
                if spec is None:  # no variable of the type: an empty call
                    return [vrs(0), n(0), (C.c_double * 1)(), n(0)]
                vr, ct, val = spec
                if op == "Set":
                    # a value the variable takes: its start (parameters keep their range)
                    var = next(v for v in self.lib.vars if v.vr == vr)
                    val = start_value(var, ct, val)
                return [vrs(vr), n(1), (ct * 1)(val), n(1)]
            if t in ABSENT_TYPES:
                if t in ("Binary",):
                    return [vrs(0), n(0), (C.c_size_t * 1)(), (C.c_void_p * 1)(), n(0)]
                if t == "Clock":
                    return [vrs(0), n(0), (C.c_bool * 1)()]
                return [vrs(0), n(0), (C.c_uint64 * 1)(), n(0)]
        return None

    def every_function_in_every_state(self):
        from conftest import FMI3_FUNCTIONS  # the standard's list, written in the tests
        for name in sorted(FMI3_FUNCTIONS - NOT_IN_STATE_LOOP):
            for state in STATES:
                inst = Instance(self.lib)
                try:
                    inst.into(state)
                except NoErrorPath:
                    inst.free()
                    continue
                LOG.clear()
                if name in NOT_PROVIDED:
                    args = not_provided_args(name)
                    expected = ERROR
                elif name in ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState",
                              "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
                              "fmi3DeserializeFMUState"):
                    self.fmu_state_case(name, inst, state)
                    continue
                else:
                    args = self.valid_args(name, inst, state)
                    assert args is not None, name
                    expected = OK if state in EXPECTED_STATES[name] else ERROR
                    if name == "fmi3Reset":
                        self.cases += 1
                        s = inst.call(name, *args) if args else inst.call(name)
                        if s != OK:
                            self.failures.append(f"fmi3Reset in {state}: {s}")
                        inst.free()
                        LOG.clear()
                        continue
                s = inst.call(name, *args)
                if s == ERROR and expected == ERROR and name not in NOT_PROVIDED:
                    errors = [m for st, _, m in LOG if st >= ERROR]
                    if not any(state in m for m in errors):
                        self.failures.append(f"{name} in {state}: the refusal does not name the state: {errors}")
                self.case(f"{name} in {state}", inst, s, expected, name)

    def fmu_state_case(self, name, inst, state):
        """The FMU-state functions on a state taken in the same instance."""
        st = C.c_void_p()
        s = inst.call("fmi3GetFMUState", C.byref(st))
        if name == "fmi3GetFMUState":
            if s == OK:
                inst.call("fmi3FreeFMUState", C.byref(st))
            self.case(f"{name} in {state}", inst, s, OK, name)
            return
        assert s == OK, f"fmi3GetFMUState in {state}: {s}"
        size = C.c_size_t()
        if name == "fmi3SetFMUState":
            s = inst.call(name, st)
        elif name == "fmi3FreeFMUState":
            s = inst.call(name, C.byref(st))
        elif name == "fmi3SerializedFMUStateSize":
            s = inst.call(name, st, C.byref(size))
        else:
            assert inst.call("fmi3SerializedFMUStateSize", st, C.byref(size)) == OK
            buf = (C.c_uint8 * size.value)()
            s = inst.call("fmi3SerializeFMUState", st, buf, size)
            if name == "fmi3DeserializeFMUState" and s == OK:
                st2 = C.c_void_p()
                s = inst.call(name, buf, size, C.byref(st2))
                if s == OK:
                    inst.call("fmi3FreeFMUState", C.byref(st2))
        if name != "fmi3FreeFMUState":
            inst.call("fmi3FreeFMUState", C.byref(st))
        self.case(f"{name} in {state}", inst, s, OK, name)

    # --- bad arguments ---------------------------------------------------------------
    def bad_arguments(self):
        f64 = self.lib.of("Float64", lambda v: v.causality == "output")[0]
        n = C.c_size_t
        cases = [
            ("fmi3GetFloat64 with values NULL", "fmi3GetFloat64", [vrs(f64.vr), n(1), None, n(1)]),
            ("fmi3GetFloat64 with valueReferences NULL", "fmi3GetFloat64", [None, n(1), (C.c_double * 1)(), n(1)]),
            ("fmi3GetFloat64 with nValues 2 for one reference", "fmi3GetFloat64",
             [vrs(f64.vr), n(1), (C.c_double * 2)(), n(2)]),
            ("fmi3GetFloat64 of an unknown reference", "fmi3GetFloat64",
             [vrs(987654), n(1), (C.c_double * 1)(), n(1)]),
            ("fmi3GetInt32 of a Float64 reference", "fmi3GetInt32", [vrs(f64.vr), n(1), (C.c_int32 * 1)(), n(1)]),
            ("fmi3GetBoolean of a Float64 reference", "fmi3GetBoolean", [vrs(f64.vr), n(1), (C.c_bool * 1)(), n(1)]),
            ("fmi3GetString of a Float64 reference", "fmi3GetString", [vrs(f64.vr), n(1), (C.c_char_p * 1)(), n(1)]),
            ("fmi3GetFloat32 of a Float64 reference", "fmi3GetFloat32", [vrs(f64.vr), n(1), (C.c_float * 1)(), n(1)]),
            ("fmi3GetInt64 of a Float64 reference", "fmi3GetInt64", [vrs(f64.vr), n(1), (C.c_int64 * 1)(), n(1)]),
            ("fmi3GetBinary of a Float64 reference", "fmi3GetBinary",
             [vrs(f64.vr), n(1), (C.c_size_t * 1)(), (C.c_void_p * 1)(), n(1)]),
            ("fmi3GetClock of a Float64 reference", "fmi3GetClock", [vrs(f64.vr), n(1), (C.c_bool * 1)()]),
            ("fmi3SetFloat64 of an output", "fmi3SetFloat64", [vrs(f64.vr), n(1), (C.c_double * 1)(1.0), n(1)]),
            ("fmi3DoStep with earlyReturn NULL", "fmi3DoStep",
             [C.c_double(0.0), C.c_double(self.lib.step), C.c_bool(True), C.byref(C.c_bool()),
              C.byref(C.c_bool()), None, C.byref(C.c_double())]),
            ("fmi3DoStep at a time other than the FMU's", "fmi3DoStep",
             [C.c_double(1.0), C.c_double(self.lib.step), C.c_bool(True), C.byref(C.c_bool()),
              C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(C.c_double())]),
            ("fmi3DoStep with a negative step", "fmi3DoStep",
             [C.c_double(0.0), C.c_double(-self.lib.step), C.c_bool(True), C.byref(C.c_bool()),
              C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(C.c_double())]),
            ("fmi3DoStep with a NaN step", "fmi3DoStep",
             [C.c_double(0.0), C.c_double(math.nan), C.c_bool(True), C.byref(C.c_bool()),
              C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(C.c_double())]),
            ("fmi3SetDebugLogging with an unknown category", "fmi3SetDebugLogging",
             [C.c_bool(True), n(1), (C.c_char_p * 1)(b"bogus")]),
            ("fmi3SetFMUState(NULL)", "fmi3SetFMUState", [None]),
            ("fmi3DeserializeFMUState of garbage", "fmi3DeserializeFMUState",
             [(C.c_uint8 * 16)(*range(16)), n(16), C.byref(C.c_void_p())]),
        ]
        for what, name, args in cases:
            inst = Instance(self.lib)
            inst.into(STEP)
            LOG.clear()
            self.case(what, inst, inst.call(name, *args), ERROR, name)
        # A step refused for its arguments leaves the instance stepping on.
        inst = Instance(self.lib)
        inst.into(STEP)
        last = C.c_double(-1.0)
        s = inst.call("fmi3DoStep", C.c_double(0.0), C.c_double(-1.0), C.c_bool(True), C.byref(C.c_bool()),
                      C.byref(C.c_bool()), C.byref(C.c_bool()), C.byref(last))
        self.cases += 1
        if s != ERROR or last.value != 0.0:
            self.failures.append(f"refused step: status {s}, lastSuccessfulTime {last.value} (expected 3, 0)")
        rows = [(l, o) for l, o in [(inst.do_step()[2], inst.outputs()) for _ in range(3)]]
        if rows != self.fresh:
            self.failures.append("a refused step changed the instance")
        inst.free()
        LOG.clear()

    def time_is_the_independent_variable(self):
        t_vr = next(v.vr for v in self.lib.vars if v.causality == "independent")
        inst = Instance(self.lib)
        inst.into(STEP)
        for k in range(3):
            inst.do_step()
            buf = (C.c_double * 1)()
            s = inst.call("fmi3GetFloat64", vrs(t_vr), C.c_size_t(1), buf, C.c_size_t(1))
            self.cases += 1
            if s != OK or buf[0] != inst.time:
                self.failures.append(f"time after step {k + 1}: status {s}, value {buf[0]}, expected {inst.time}")
        s = inst.call("fmi3SetFloat64", vrs(t_vr), C.c_size_t(1), (C.c_double * 1)(5.0), C.c_size_t(1))
        self.case("fmi3SetFloat64 of time", inst, s, ERROR, "fmi3SetFloat64")

    def refused_instantiations(self):
        lib = self.lib
        cases = [
            ("fmi3InstantiateCoSimulation with another token",
             lambda: lib.instantiate(token=b"{not-this-fmu}"), "fmi3InstantiateCoSimulation"),
            ("fmi3InstantiateCoSimulation with required intermediate variables",
             lambda: lib.instantiate(n_required=1), "fmi3InstantiateCoSimulation"),
            ("fmi3InstantiateCoSimulation with a NULL name",
             lambda: lib.dll.fmi3InstantiateCoSimulation(
                 None, C.c_char_p(lib.token), None, C.c_bool(False), C.c_bool(False), C.c_bool(False),
                 C.c_bool(False), None, C.c_size_t(0), None, _log, None), "fmi3InstantiateCoSimulation"),
            ("fmi3InstantiateModelExchange",
             lambda: lib.dll.fmi3InstantiateModelExchange(
                 C.c_char_p(b"me"), C.c_char_p(lib.token), None, C.c_bool(False), C.c_bool(False), None, _log),
             "fmi3InstantiateModelExchange"),
            ("fmi3InstantiateScheduledExecution",
             lambda: lib.dll.fmi3InstantiateScheduledExecution(
                 C.c_char_p(b"se"), C.c_char_p(lib.token), None, C.c_bool(False), C.c_bool(False), None,
                 _log, None, None, None), "fmi3InstantiateScheduledExecution"),
        ]
        for what, make, func in cases:
            LOG.clear()
            c = make()
            self.cases += 1
            errors = [m for s, _, m in LOG if s >= ERROR]
            if c:
                self.failures.append(f"{what}: an instance instead of NULL")
                lib.dll.fmi3FreeInstance(C.c_void_p(c))
            elif not any(m.startswith(func) for m in errors):
                self.failures.append(f"{what}: NULL without a logged reason naming {func}: {errors}")
        LOG.clear()
        self.cases += 1
        if lib.dll.fmi3GetVersion() != b"3.0":
            self.failures.append(f"fmi3GetVersion: {lib.dll.fmi3GetVersion()}")
        lib.dll.fmi3FreeInstance(None)  # must not crash

    def run(self):
        self.every_function_in_every_state()
        self.bad_arguments()
        self.time_is_the_independent_variable()
        self.refused_instantiations()


def refused_when_set(v, x):
    """Whether the layer refuses `x` for `v` at once: for a parameter or an input, a
    Float64 that is not finite or a value outside min and max (strict where marked)."""
    if v.causality not in ("parameter", "input"):
        return False
    if v.type == "Float64" and not math.isfinite(x):
        return True
    lo = None if v.min is None else float(v.min)
    hi = None if v.max is None else float(v.max)
    return ((lo is not None and (x < lo or (v.min_exclusive and x == lo)))
            or (hi is not None and (x > hi or (v.max_exclusive and x == hi))))


def error_path(lib):
    """A parameter value the layer accepts and the model refuses at
    fmi3ExitInitializationMode: (var, value), or None (then nothing reaches Error)."""
    if hasattr(lib, "_error_path"):
        return lib._error_path
    lib._error_path = None
    for v in lib.vars:
        if v.causality != "parameter" or v.variability == "constant" or v.type not in ("Float64", "Int32"):
            continue
        xs = [None if v.min is None else float(v.min), None if v.max is None else float(v.max),
              0.0, 1.0, -1.0, 1e9, -1e9, 1e300, -1e300]
        if v.type == "Int32":
            xs = [int(x) for x in xs if x is not None and abs(x) < 2**31]
        for x in (x for x in xs if x is not None and not refused_when_set(v, x)):
            i = Instance(lib)
            try:
                if v.type == "Float64":
                    ok = i.call("fmi3SetFloat64", vrs(v.vr), C.c_size_t(1), (C.c_double * 1)(x), C.c_size_t(1)) == OK
                else:
                    ok = i.call("fmi3SetInt32", vrs(v.vr), C.c_size_t(1), (C.c_int32 * 1)(x), C.c_size_t(1)) == OK
                if ok and i.enter_init() == OK and i.call("fmi3ExitInitializationMode") == ERROR:
                    lib._error_path = (v, x)
                    return lib._error_path
            finally:
                i.free()
    return None


class NoErrorPath(Exception):
    """The FMU has no parameter value that brings it into the Error state."""


def settable(v, state):
    """FMI 3.0: inputs and parameters before and during initialization; inputs and
    tunable parameters in Step Mode; nothing elsewhere."""
    if state in (I, INIT):
        return v.causality in ("input", "parameter") and v.variability != "constant"
    if state == STEP:
        return v.causality == "input" or (v.causality == "parameter" and v.variability == "tunable")
    return False


def start_value(var, ct, default):
    if var.start is None:
        return default
    if ct is C.c_double:
        return float(var.start)
    if ct is C.c_int32:
        return int(var.start)
    if ct is C.c_bool:
        return var.start in ("true", "1")
    return default


def not_provided_args(name):
    """Plausible arguments for a function the FMU refuses: buffers it may not touch."""
    n = C.c_size_t
    buf = lambda t=C.c_double: (t * 4)()  # noqa: E731
    return {
        "fmi3EnterEventMode": [],
        "fmi3GetNumberOfVariableDependencies": [C.c_uint32(0), C.byref(n())],
        "fmi3GetVariableDependencies": [C.c_uint32(0), buf(n), buf(C.c_uint32), buf(n), buf(C.c_int), n(0)],
        "fmi3GetDirectionalDerivative": [vrs(0), n(1), vrs(0), n(1), buf(), n(1), buf(), n(1)],
        "fmi3GetAdjointDerivative": [vrs(0), n(1), vrs(0), n(1), buf(), n(1), buf(), n(1)],
        "fmi3EnterConfigurationMode": [],
        "fmi3ExitConfigurationMode": [],
        "fmi3GetIntervalDecimal": [vrs(0), n(1), buf(), buf(C.c_int)],
        "fmi3GetIntervalFraction": [vrs(0), n(1), buf(C.c_uint64), buf(C.c_uint64), buf(C.c_int)],
        "fmi3GetShiftDecimal": [vrs(0), n(1), buf()],
        "fmi3GetShiftFraction": [vrs(0), n(1), buf(C.c_uint64), buf(C.c_uint64)],
        "fmi3SetIntervalDecimal": [vrs(0), n(1), buf()],
        "fmi3SetIntervalFraction": [vrs(0), n(1), buf(C.c_uint64), buf(C.c_uint64)],
        "fmi3SetShiftDecimal": [vrs(0), n(1), buf()],
        "fmi3SetShiftFraction": [vrs(0), n(1), buf(C.c_uint64), buf(C.c_uint64)],
        "fmi3EvaluateDiscreteStates": [],
        "fmi3UpdateDiscreteStates": [C.byref(C.c_bool()) for _ in range(5)] + [C.byref(C.c_double())],
        "fmi3EnterContinuousTimeMode": [],
        "fmi3CompletedIntegratorStep": [C.c_bool(True), C.byref(C.c_bool()), C.byref(C.c_bool())],
        "fmi3SetTime": [C.c_double(0.0)],
        "fmi3SetContinuousStates": [buf(), n(0)],
        "fmi3GetContinuousStateDerivatives": [buf(), n(0)],
        "fmi3GetEventIndicators": [buf(), n(0)],
        "fmi3GetContinuousStates": [buf(), n(0)],
        "fmi3GetNominalsOfContinuousStates": [buf(), n(0)],
        "fmi3GetNumberOfEventIndicators": [C.byref(n())],
        "fmi3GetNumberOfContinuousStates": [C.byref(n())],
        "fmi3EnterStepMode": [],
        "fmi3GetOutputDerivatives": [vrs(0), n(1), (C.c_int32 * 1)(1), buf(), n(1)],
        "fmi3ActivateModelPartition": [C.c_uint32(0), C.c_double(0.0)],
    }[name]


def main():
    model, unzipped, out = sys.argv[1:4]
    sys.path.insert(0, str(Path(__file__).parent))
    battery = Battery(Library(model, unzipped))
    battery.run()
    Path(out).write_text(json.dumps({"cases": battery.cases, "failures": battery.failures,
                                      "error_state": error_path(battery.lib) is not None}))


if __name__ == "__main__":
    main()
