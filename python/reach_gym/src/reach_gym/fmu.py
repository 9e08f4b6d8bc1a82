"""One FMU instance through fmpy, FMI 2.0 or 3.0 co-simulation, with the calls the Rust master
makes through the ``fmi`` crate (``orchestrator/fmu-host``): instantiate once; per start
fmi2Reset (after the first), fmi2SetupExperiment(t0), the parameters, Enter/Exit
InitializationMode, outputs read; per step the inputs set, fmi2DoStep(t, h), outputs read.

Every instance unpacks its FMU into its own temporary folder (removed by :meth:`close`), so
instances never share a loaded copy's files; fmpy raises on any FMI status above Warning
(Discard, Error, Fatal), and an FMI 3.0 ``terminateSimulation`` raises :class:`FMUError`.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from fmpy import extract, read_model_description


class FMUError(RuntimeError):
    """An FMU call failed or the FMU ended the simulation."""


# FMI type name -> (kind used here)
_KIND = {"Real": "real", "Float64": "real", "Float32": "real", "Integer": "int", "Int32": "int",
         "Int64": "int", "Boolean": "bool", "String": "str", "Enumeration": "int"}


class FMU:
    """An FMU file instantiated once (``instance_name``), driven as the master drives it."""

    def __init__(self, path, instance_name: str = "plant"):
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path} is missing: build the FMUs with `cargo fmu`")
        self.md = read_model_description(str(self.path))
        if self.md.coSimulation is None:
            raise FMUError(f"{self.path.name} is not a co-simulation FMU")
        self.version = 3 if self.md.fmiVersion.startswith("3") else 2
        self.var = {v.name: v for v in self.md.modelVariables}
        self.model_identifier = self.md.coSimulation.modelIdentifier
        self._dir = extract(str(self.path))
        kw = dict(guid=self.md.guid, unzipDirectory=self._dir, modelIdentifier=self.model_identifier,
                  instanceName=instance_name)
        if self.version == 2:
            from fmpy.fmi2 import FMU2Slave
            self.fmu = FMU2Slave(**kw)
        else:
            from fmpy.fmi3 import FMU3Slave
            self.fmu = FMU3Slave(**kw)
        self.fmu.instantiate()
        self.initialized = False
        self.closed = False
        f = self.fmu
        if self.version == 2:
            self._get = {"real": f.getReal, "int": f.getInteger, "bool": f.getBoolean}
            self._set = {"real": f.setReal, "int": f.setInteger, "bool": f.setBoolean}
        else:
            self._get = {"real": f.getFloat64, "int": f.getInt32, "bool": f.getBoolean}
            self._set = {"real": f.setFloat64, "int": f.setInt32, "bool": f.setBoolean}

    # -- variables -------------------------------------------------------------------------
    def has(self, name: str) -> bool:
        return name in self.var

    def kind(self, name: str) -> str:
        return _KIND[self.var[name].type]

    def vr(self, name: str) -> int:
        return self.var[name].valueReference

    def start_value(self, name: str):
        v = self.var.get(name)
        if v is None or v.start is None:
            return None
        k = _KIND[v.type]
        s = v.start
        if k == "real":
            return float(s)
        if k == "int":
            return int(s)
        if k == "bool":
            return s in (True, "true", "1", 1) if not isinstance(s, bool) else s
        return s

    def typed(self, name: str, value):
        """``value`` (a number, bool or ``--set`` text) converted to the variable's type."""
        if name not in self.var:
            raise FMUError(f"{self.path.name} has no variable {name!r}")
        k = self.kind(name)
        if isinstance(value, str):
            t = value.strip()
            if k == "real":
                return float(t)
            if k == "int":
                return int(t)
            if k == "bool":
                if t.lower() in ("true", "1"):
                    return True
                if t.lower() in ("false", "0"):
                    return False
                raise ValueError(f"{name}: {value!r} is not a Boolean")
            return t
        if k == "real":
            return float(value)
        if k == "int":
            if isinstance(value, float) and not value.is_integer():
                raise ValueError(f"{name}: {value!r} is not an Integer")
            return int(value)
        if k == "bool":
            return bool(value)
        return value

    def set(self, name: str, value):
        k = self.kind(name)
        v = self.typed(name, value)
        if k == "str":
            self.fmu.setString([self.vr(name)], [v])
        else:
            self._set[k]([self.vr(name)], [v])

    def get(self, name: str):
        k = self.kind(name)
        v = self._get[k]([self.vr(name)])[0]
        return bool(v) if k == "bool" else v

    def getter(self, names, kind: str):
        """A function returning the current values of ``names`` (all of ``kind``)."""
        vrs = [self.vr(n) for n in names]
        g = self._get[kind]
        return lambda: g(vrs)

    def setter(self, names, kind: str):
        vrs = [self.vr(n) for n in names]
        s = self._set[kind]
        return lambda values: s(vrs, values)

    # -- life cycle ------------------------------------------------------------------------
    def initialize(self, parameters, t0: float = 0.0):
        """(Reset if initialized before,) set up at ``t0``, set ``parameters`` (name, value)
        in order, Enter/ExitInitializationMode: the master's ``System::reinitialize``."""
        f = self.fmu
        if self.initialized:
            f.reset()
        if self.version == 2:
            f.setupExperiment(startTime=t0)
            for n, v in parameters:
                self.set(n, v)
            f.enterInitializationMode()
        else:
            for n, v in parameters:
                self.set(n, v)
            f.enterInitializationMode(startTime=t0)
        f.exitInitializationMode()
        self.initialized = True

    def do_step(self, t: float, h: float):
        if self.version == 2:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        else:
            _, terminate, early, _ = self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if terminate:
                raise FMUError(f"{self.path.name} ended the simulation (terminateSimulation) at t = {t + h}")

    def close(self):
        if self.closed:
            return
        self.closed = True
        try:
            if self.initialized:
                self.fmu.terminate()
        except Exception:
            pass
        try:
            self.fmu.freeInstance()
        except Exception:
            pass
        shutil.rmtree(self._dir, ignore_errors=True)

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def check_contract(fmu: FMU, contract: dict, role: str, section: str) -> None:
    """Refuse an FMU lacking a variable of ``contract`` ({name: (causality, kind)}), listing
    every mismatch (like ``reach``); ``role`` and ``section`` name the contract (design.md)."""
    bad = []
    for name, (causality, kind) in contract.items():
        v = fmu.var.get(name)
        if v is None:
            bad.append(f"{name}: missing")
        elif v.causality != causality or fmu.kind(name) != kind:
            bad.append(f"{name}: {v.causality} {v.type}, expected {causality} {kind}")
    if bad:
        raise FMUError(f"{fmu.path.name} does not meet the {role} contract (docs/design.md {section}): " + "; ".join(bad))
