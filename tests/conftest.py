"""Shared helpers of the fmpy-driven tests: the bundled FMUs and a low-level
instance whose log messages are captured."""

import shutil
from ctypes import byref
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy import calloc, free

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"
#: Every FMU of the project: one modelDescription/<Id>.xml each (a missing
#: bundle fails its tests rather than dropping out of them).
MODELS = sorted(p.stem for p in (ROOT / "modelDescription").glob("*.xml"))


#: The functions of fmi3Functions.h (FMI 3.0): every FMU library exports them
#: beside the 34 of FMI 2.0, for its <Id>-fmi3.fmu twin.
_FMI3_TYPES = ["Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
               "Int64", "UInt64", "Boolean", "String", "Binary", "Clock"]
FMI3_FUNCTIONS = {"fmi3" + n for n in [
    "GetVersion", "SetDebugLogging", "InstantiateModelExchange", "InstantiateCoSimulation",
    "InstantiateScheduledExecution", "FreeInstance", "EnterInitializationMode",
    "ExitInitializationMode", "EnterEventMode", "Terminate", "Reset",
    *(f"{op}{t}" for op in ("Get", "Set") for t in _FMI3_TYPES),
    "GetNumberOfVariableDependencies", "GetVariableDependencies",
    "GetFMUState", "SetFMUState", "FreeFMUState", "SerializedFMUStateSize", "SerializeFMUState",
    "DeserializeFMUState", "GetDirectionalDerivative", "GetAdjointDerivative",
    "EnterConfigurationMode", "ExitConfigurationMode",
    *(f"{op}{w}{k}" for op in ("Get", "Set") for w in ("Interval", "Shift") for k in ("Decimal", "Fraction")),
    "EvaluateDiscreteStates", "UpdateDiscreteStates",
    "EnterContinuousTimeMode", "CompletedIntegratorStep", "SetTime", "SetContinuousStates",
    "GetContinuousStateDerivatives", "GetEventIndicators", "GetContinuousStates",
    "GetNominalsOfContinuousStates", "GetNumberOfEventIndicators", "GetNumberOfContinuousStates",
    "EnterStepMode", "GetOutputDerivatives", "DoStep", "ActivateModelPartition",
]}
assert len(FMI3_FUNCTIONS) == 75


def fmu_path(model_identifier: str) -> Path:
    path = FMU_DIR / f"{model_identifier}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask bundle` (or `cargo xtask test`) first")
    return path


# fmpy's logger proxy formats the FMU's variadic message; it keeps one Python
# callback per process, so every instance logs into one list, tagged by name.
LOG = []


def _log(env, instance_name, status, category, message):
    LOG.append((instance_name.decode(), status, category.decode(), message.decode()))


_CALLBACKS = fmi2CallbackFunctions()
_CALLBACKS.logger = fmi2CallbackLoggerTYPE(_log)
_CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
_CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
_proxy_added = False
_counter = [0]


def callbacks():
    global _proxy_added
    if not _proxy_added:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(_CALLBACKS))
        _proxy_added = True
    return _CALLBACKS


class Instance:
    """An FMU2Slave with its model description, value references by name and captured log."""

    def __init__(self, model_identifier: str, unzipdir: str, name: str = "instance", logging_on: bool = False):
        self.md = read_model_description(unzipdir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        _counter[0] += 1
        self.name = f"{name}-{_counter[0]}"
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.fmu.instantiate(callbacks=callbacks(), loggingOn=logging_on)

    @property
    def messages(self):
        return [(s, c, m) for n, s, c, m in LOG if n == self.name]
    def start(self, start_time=0.0, stop_time=None, **params):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.set(**params)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def set(self, **values):
        for name, value in values.items():
            t = self.var[name].type
            vr = [self.vr[name]]
            if t == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif t in ("Integer", "Enumeration"):
                self.fmu.setInteger(vr, [int(value)])
            elif t == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            else:
                self.fmu.setString(vr, [str(value)])

    def real(self, *names):
        values = self.fmu.getReal([self.vr[n] for n in names])
        return values[0] if len(names) == 1 else values

    def boolean(self, name):
        return self.fmu.getBoolean([self.vr[name]])[0]

    def errors(self):
        return [m for s, c, m in self.messages if s >= 3]

    def free(self):
        self.fmu.freeInstance()


@pytest.fixture(scope="session")
def unzipped(tmp_path_factory):
    """model identifier -> a directory with the extracted FMU (one per session)."""
    cache = {}

    def get(model_identifier):
        if model_identifier not in cache:
            target = tmp_path_factory.mktemp(model_identifier)
            extract(str(fmu_path(model_identifier)), str(target))
            cache[model_identifier] = str(target)
        return cache[model_identifier]

    yield get
    for d in cache.values():
        shutil.rmtree(d, ignore_errors=True)
