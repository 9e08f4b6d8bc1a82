"""Shared fixtures: where the built FMUs are (FMI 2.0 in target/fmu, FMI 3.0 in
target/fmu/fmi3), and small drivers around fmpy's FMU2Slave and FMU3Slave."""

import os
import shutil
import tempfile
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

ROOT = Path(__file__).resolve().parents[2]
# The system with only the values the paper states: every open choice at the FMUs' start values.
# The default system (systems/paper) adds calibrated parameters only ArmPlant has
# (handle_angle, cup_friction, cup_restitution); substitute plants and checks against the FMUs'
# own defaults use this one.
STATED_SYSTEM = ROOT / "systems" / "paper-stated" / "SystemStructure.ssd"
FMU_DIR = Path(os.environ.get("REACH_FMU_DIR", ROOT / "target" / "fmu"))
FMU3_DIR = FMU_DIR / "fmi3"
SHIPPED = ["ArmPlant", "ReachLearner", "ArmPlantAnalytic"]


def strict() -> bool:
    """Strict mode: `CI` or `REACH_STRICT_TESTS` set (to anything but "", "0", "false"); CI and
    scripts/test.sh set it. A test that needs a tool then fails when the tool is missing."""
    return any(os.environ.get(k, "") not in ("", "0", "false") for k in ("CI", "REACH_STRICT_TESTS"))


def need_tool(what: str, present: bool, why: str = ""):
    """Skips the test when `what` is missing (`present` false), or fails naming it in strict mode."""
    if present:
        return
    detail = f" ({why})" if why else ""
    if strict():
        pytest.fail(f"{what} is missing{detail}; strict mode (CI or REACH_STRICT_TESTS=1) does not skip")
    pytest.skip(f"{what} is missing{detail}")


def fmu_path(name: str, version: int = 2) -> Path:
    p = (FMU_DIR if version == 2 else FMU3_DIR) / f"{name}.fmu"
    if not p.exists():
        pytest.fail(f"{p} is missing: build the FMUs with `cargo fmu` first (scripts/test.sh does)")
    return p


def fmu3_path(name: str) -> Path:
    return fmu_path(name, 3)


def capturing_callbacks(messages: list):
    """FMI 2.0 callbacks whose logger appends (status, category, text) to `messages` (the layer
    passes plain text with `%` doubled, so no printf formatting is needed)."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

    def log(env, name, status, category, message):
        messages.append((status, (category or b"").decode(), (message or b"").decode().replace("%%", "%")))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb._keep = log  # the C function pointer must outlive the instance
    return cb


class Driver:
    """One extracted FMU; `new()` gives fresh FMU2Slave instances of it."""

    VERSION = 2
    # variable type -> (fmpy accessor suffix, Python conversion)
    ACCESS = {"Real": ("Real", float), "Boolean": ("Boolean", bool), "Integer": ("Integer", int)}

    def __init__(self, name: str):
        self.name = name
        self.path = fmu_path(name, self.VERSION)
        self.md = read_model_description(str(self.path))
        self.dir = extract(str(self.path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.instances = []

    def new(self, instance_name="test", messages=None):
        """A new instance; with a `messages` list, its log messages are appended to it."""
        fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        if messages is None:
            fmu.instantiate()
        else:
            fmu.instantiate(callbacks=capturing_callbacks(messages), loggingOn=True)
        self.instances.append(fmu)
        return fmu

    def initialized(self, start=None, instance_name="test"):
        fmu = self.new(instance_name)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for k, v in (start or {}).items():
            self.set(fmu, k, v)
        fmu.exitInitializationMode()
        return fmu

    def set(self, fmu, name, value):
        suffix, conv = self.ACCESS[self.var[name].type]
        getattr(fmu, "set" + suffix)([self.vr[name]], [conv(value)])

    def get(self, fmu, name):
        suffix, _ = self.ACCESS[self.var[name].type]
        return getattr(fmu, "get" + suffix)([self.vr[name]])[0]

    def outputs(self):
        return [v.name for v in self.md.modelVariables if v.causality == "output"]

    def close(self):
        for fmu in self.instances:
            try:
                fmu.freeInstance()
            except Exception:
                pass
        self.instances.clear()
        shutil.rmtree(self.dir, ignore_errors=True)


class Driver3(Driver):
    """The FMI 3.0 twin of Driver: FMU3Slave instances of target/fmu/fmi3/<name>.fmu."""

    VERSION = 3
    ACCESS = {"Float64": ("Float64", float), "Boolean": ("Boolean", bool), "Int32": ("Int32", int)}

    def new(self, instance_name="test"):
        fmu = FMU3Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        fmu.instantiate()
        self.instances.append(fmu)
        return fmu

    def initialized(self, start=None, instance_name="test"):
        fmu = self.new(instance_name)
        fmu.enterInitializationMode(startTime=0.0)
        for k, v in (start or {}).items():
            self.set(fmu, k, v)
        fmu.exitInitializationMode()
        return fmu


@pytest.fixture
def arm():
    d = Driver("ArmPlant")
    yield d
    d.close()


@pytest.fixture
def learner():
    d = Driver("ReachLearner")
    yield d
    d.close()


@pytest.fixture
def tmp(tmp_path):
    return tmp_path
