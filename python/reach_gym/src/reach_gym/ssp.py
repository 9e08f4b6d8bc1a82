"""The project's SSP systems (``systems/*/SystemStructure.ssd``) read the way the Rust master
reads them (``orchestrator/ssp``): each component's FMU source and its effective parameters.

Precedence (later wins), as ``SystemStructure::parameters_for``: the component's own
bindings (``.ssv`` files or inline ``ParameterValues``) in document order, then the
system's bindings (names ``<component>.<variable>``), then ``set`` overrides
(``COMPONENT.NAME=VALUE``, like ``reach --set``). Values are read from the files at run
time, never copied here: the default system's calibration may change.

What the Rust reader refuses is refused here too, with its reason (``SspError``, a
``ValueError``): an SSP version other than 1.x, nested systems, signal dictionaries,
components that are not FMUs or share a name, connections with transformations, parameter
bindings of another type, with both or neither of a source and inline values, or with a
``ParameterMapping``, and values that do not parse as their type. tests/python/test_gym_asks_rust.py
checks both readers against each other on every shipped system (the effective parameters
Rust writes with ``reach export-ssp --ssv``) and on each refusal.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Union

SetArgs = Union[None, Mapping[str, object], Iterable[str]]

# The systems shipped in the repository, by name (folders of systems/).
NAMED_SYSTEMS = ("paper", "paper-v2", "paper-stated", "mirrored")

PARAMETER_SET_TYPE = "application/x-ssp-parameter-set"
FMU_TYPE = "application/x-fmu-sharedlibrary"
TRANSFORMATIONS = ("LinearTransformation", "BooleanMappingTransformation",
                   "IntegerMappingTransformation", "EnumerationMappingTransformation")


class SspError(ValueError):
    """A system the Rust reader refuses (the message names the file and the reason)."""

    def __init__(self, path, why: str):
        super().__init__(f"{path}: {why}")


def repo_root() -> Path:
    """The repository: ``REACH_ROOT`` if set, else the first parent of this file (an editable
    install) or of the working directory that holds ``systems/paper/SystemStructure.ssd``."""
    env = os.environ.get("REACH_ROOT")
    if env:
        return Path(env).resolve()
    for start in (Path(__file__).resolve(), Path.cwd().resolve()):
        for p in [start, *start.parents]:
            if (p / "systems" / "paper" / "SystemStructure.ssd").is_file():
                return p
    raise FileNotFoundError(
        "cannot find the repository (systems/paper/SystemStructure.ssd): set REACH_ROOT or pass a system path"
    )


def fmu_dir() -> Path:
    """Where ``cargo fmu`` puts the FMUs: ``REACH_FMU_DIR`` or ``<repo>/target/fmu``."""
    env = os.environ.get("REACH_FMU_DIR")
    return Path(env) if env else repo_root() / "target" / "fmu"


def system_path(system: Union[str, os.PathLike]) -> Path:
    """A system by name (``paper``, ``paper-stated``, ``mirrored``: ``systems/<name>/``) or the
    path of an ``.ssd`` file (or of a folder holding ``SystemStructure.ssd``)."""
    s = str(system)
    if s in NAMED_SYSTEMS or (os.sep not in s and "/" not in s and not s.endswith(".ssd")):
        p = repo_root() / "systems" / s / "SystemStructure.ssd"
    else:
        p = Path(s)
        if p.is_dir():
            p = p / "SystemStructure.ssd"
    if not p.is_file():
        raise FileNotFoundError(f"no system {system!r} ({p} is not a file)")
    return p


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(node, name):
    return [c for c in node if _local(c.tag) == name]


def _child(node, name):
    for c in node:
        if _local(c.tag) == name:
            return c
    return None


def _value(path, node) -> object:
    """The typed value of an ``ssv:Parameter``'s child (Real, Integer, Enumeration, Boolean,
    String), parsed as the Rust reader parses it."""
    name = node.get("name")
    for c in node:
        kind = _local(c.tag)
        if kind not in ("Real", "Integer", "Enumeration", "Boolean", "String"):
            continue
        v = c.get("value")
        if v is None:
            raise SspError(path, f"parameter {name!r}: <ssv:{kind}> without value")
        try:
            if kind == "Real":
                return float(v.strip())
            if kind in ("Integer", "Enumeration"):
                return int(v.strip())
        except ValueError:
            raise SspError(path, f"parameter {name!r}: {v!r} is not {'a number' if kind == 'Real' else 'an integer'}") from None
        if kind == "Boolean":
            b = v.strip()
            if b not in ("true", "1", "false", "0"):
                raise SspError(path, f"parameter {name!r}: {v!r} is not a Boolean")
            return b in ("true", "1")
        return v
    raise SspError(path, f"parameter {name!r} has no value element")


def _parameter_set(path, root) -> list[tuple[str, object]]:
    if _local(root.tag) != "ParameterSet":
        raise SspError(path, f"expected <ssv:ParameterSet>, found <{_local(root.tag)}>")
    params = _child(root, "Parameters")
    if params is None:
        return []
    out = []
    for p in _children(params, "Parameter"):
        if p.get("name") is None:
            raise SspError(path, "<ssv:Parameter> without a name")
        out.append((p.get("name"), _value(path, p)))
    return out


def read_ssv(path: Path) -> list[tuple[str, object]]:
    return _parameter_set(path, ET.parse(path).getroot())


def _resolve(base: Path, uri: str) -> Path:
    s = uri
    for pre in ("file://", "file:"):
        if s.startswith(pre):
            s = s[len(pre):]
    p = Path(s)
    return p if p.is_absolute() else base / p


def _bindings(path: Path, base: Path, node) -> list[tuple[str, list[tuple[str, object]]]]:
    """(prefix, parameters) of each ParameterBinding under ``node``."""
    out = []
    if node is None:
        return out
    for b in _children(node, "ParameterBinding"):
        kind = b.get("type")
        if kind is not None and kind != PARAMETER_SET_TYPE:
            raise SspError(path, f"ParameterBinding of unsupported type {kind!r}")
        prefix = b.get("prefix", "")
        src = b.get("source")
        inline = _child(b, "ParameterValues")
        if src is not None and inline is not None:
            raise SspError(path, "ParameterBinding has both a source and inline ParameterValues")
        if src is None and inline is None:
            raise SspError(path, "ParameterBinding has neither a source nor inline ParameterValues")
        if src is not None:
            params = read_ssv(_resolve(base, src))
        else:
            params = _parameter_set(path, inline[0]) if len(inline) else []
        if _child(b, "ParameterMapping") is not None:
            raise SspError(path, "ParameterMapping is not supported")
        out.append((prefix, params))
    return out


def parse_set(arg: str) -> tuple[str, str, str]:
    """``COMPONENT.NAME=VALUE`` -> (component, name, value text)."""
    key, sep, value = arg.partition("=")
    comp, dot, name = key.strip().partition(".")
    if not sep or not dot or not comp or not name:
        raise ValueError(f"--set {arg!r}: expected COMPONENT.NAME=VALUE")
    return comp, name, value.strip()


def set_items(set: SetArgs) -> list[tuple[str, str, object]]:
    """``set`` as (component, name, value): a mapping ``{"plant.kp": 900}`` or strings
    ``["plant.kp=900"]`` (values as text are typed later by the FMU's variable)."""
    if set is None:
        return []
    items = []
    if isinstance(set, Mapping):
        for k, v in set.items():
            comp, dot, name = str(k).partition(".")
            if not dot:
                raise ValueError(f"set key {k!r}: expected COMPONENT.NAME")
            items.append((comp, name, v))
    else:
        if isinstance(set, str):
            set = [set]
        for arg in set:
            items.append(parse_set(arg))
    return items


@dataclass
class Component:
    name: str
    source: Path
    parameters: list = field(default_factory=list)  # (name, value) in application order


@dataclass
class System:
    """A system's components with their effective parameters (after ``set``)."""

    path: Path
    components: dict

    def parameters(self, component: str) -> dict:
        return dict(self.components[component].parameters)


def _put(params: list, name: str, value: object):
    for i, (n, _) in enumerate(params):
        if n == name:
            params[i] = (n, value)
            return
    params.append((name, value))


def read_system(system: Union[str, os.PathLike] = "paper", set: SetArgs = None) -> System:
    """Read a system (by name or path) with ``set`` overrides applied after its bindings."""
    path = system_path(system)
    base = path.parent
    root = ET.parse(path).getroot()
    if _local(root.tag) != "SystemStructureDescription":
        raise SspError(path, f"not an SSP system structure: root element is <{_local(root.tag)}>")
    version = root.get("version")
    if version is None:
        raise SspError(path, "missing version attribute")
    if not version.startswith("1."):
        raise SspError(path, f"unsupported SSP version {version!r} (need 1.0)")
    sysnode = _child(root, "System")
    if sysnode is None:
        raise SspError(path, "no <ssd:System> element")
    sys_bindings = _bindings(path, base, _child(sysnode, "ParameterBindings"))
    comps = {}
    elements = _child(sysnode, "Elements")
    for e in list(elements) if elements is not None else []:
        kind = _local(e.tag)
        if kind == "System":
            raise SspError(path, "nested systems are not supported")
        if kind == "SignalDictionaryReference":
            raise SspError(path, "signal dictionaries are not supported")
        if kind != "Component":
            continue
        name = e.get("name")
        if name is None:
            raise SspError(path, "<ssd:Component> without a name")
        if e.get("source") is None:
            raise SspError(path, f"component {name!r} has no source")
        ctype = e.get("type", FMU_TYPE)
        if ctype != FMU_TYPE:
            raise SspError(path, f"component {name!r}: type {ctype!r} is not supported (only FMUs)")
        if name in comps:
            raise SspError(path, f"two components are named {name!r}")
        params: list = []
        for prefix, ps in _bindings(path, base, _child(e, "ParameterBindings")):
            for n, v in ps:
                _put(params, n[len(prefix):] if prefix and n.startswith(prefix) else n, v)
        comps[name] = Component(name, _resolve(base, e.get("source")), params)
    conns = _child(sysnode, "Connections")
    for c in _children(conns, "Connection") if conns is not None else []:
        if any(_child(c, t) is not None for t in TRANSFORMATIONS):
            raise SspError(path, f"connection {c.get('startElement')}.{c.get('startConnector')} -> "
                                 f"{c.get('endElement')}.{c.get('endConnector')}: transformations are not supported")
    for prefix, ps in sys_bindings:
        for n, v in ps:
            n = n[len(prefix):] if prefix and n.startswith(prefix) else n
            comp, dot, var = n.partition(".")
            if dot and comp in comps:
                _put(comps[comp].parameters, var, v)
    for comp, name, v in set_items(set):
        if comp not in comps:
            raise ValueError(f"--set {comp}.{name}: the system has no component {comp!r} (it has: {', '.join(comps)})")
        _put(comps[comp].parameters, name, v)
    return System(path, comps)


def component_fmu(system: System, component: str) -> Path:
    """The FMU file of a component: its source if it exists, else the file of that name in
    :func:`fmu_dir` (as the master falls back to the repository's built FMUs)."""
    src = system.components[component].source
    if src.is_file():
        return src
    alt = fmu_dir() / src.name
    if alt.is_file():
        return alt
    raise FileNotFoundError(f"{component}: {src} is missing: build the FMUs with `cargo fmu`")
