"""reach_gym reads a system as the Rust master does (issue 34: Python asks Rust).

For every shipped system (systems/*/SystemStructure.ssd), with and without --set overrides,
the effective parameters of reach_gym.ssp.read_system equal the flat set that `reach
export-ssp --ssv` writes (Rust's SystemStructure::all_parameters); and every system the Rust
reader refuses, reach_gym refuses too, for the same reason. The plant contract env.py checks
is `reach contract`'s."""

import csv
import json
import math
import re
import subprocess

import pytest

from conftest import ROOT
from reach_gym import ssp
from test_crossval_master import reach_binary

SYSTEMS = sorted(p.parent.name for p in (ROOT / "systems").glob("*/SystemStructure.ssd"))
SETS = [
    None,
    ["plant.kp=900", "learner.noise_buffer=2", "plant.cup_x=-0.1", "learner.gaze_input=false"],
]


def rust_parameters(ssd, set_args, tmp_path):
    """{component.variable: value} of the flat .ssv `reach export-ssp --ssv` writes."""
    flat = tmp_path / "flat.ssv"
    cmd = [str(reach_binary()), "--quiet", "export-ssp", str(tmp_path / "system.ssp"), "--system", str(ssd),
           "--ssv", str(flat)]
    for s in set_args or []:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return dict(ssp.read_ssv(flat))


def typed_like(py, rust):
    """A --set value reach_gym keeps as text (the FMU's variable types it), typed as Rust did."""
    if not isinstance(py, str) or isinstance(rust, str):
        return py
    if isinstance(rust, bool):
        return py.strip().lower() in ("true", "1")
    return type(rust)(py)


def test_every_shipped_system_is_named():
    assert set(SYSTEMS) == set(ssp.NAMED_SYSTEMS), "NAMED_SYSTEMS lists systems/*"


@pytest.mark.parametrize("set_args", SETS, ids=["bindings", "with-set"])
@pytest.mark.parametrize("name", SYSTEMS)
def test_effective_parameters_equal_rusts(name, set_args, tmp_path):
    ssd = ROOT / "systems" / name / "SystemStructure.ssd"
    rust = rust_parameters(ssd, set_args, tmp_path)
    system = ssp.read_system(ssd, set_args)
    py = {f"{c}.{n}": v for c, comp in system.components.items() for n, v in comp.parameters}
    assert set(py) == set(rust), f"names only in Python: {set(py) - set(rust)}, only in Rust: {set(rust) - set(py)}"
    for k, r in rust.items():
        p = typed_like(py[k], r)
        assert type(p) is type(r) and (p == r or (isinstance(r, float) and math.isnan(r) and math.isnan(p))), \
            f"{name} {k}: reach_gym {py[k]!r}, reach {r!r}"
    # the system's own bindings are the default's calibration, not the FMUs' start values
    assert len(rust) > 10


SSD_HEAD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="{version}" name="t">
  <ssd:System name="s">
    {sysbinding}
    <ssd:Elements>
      <ssd:Component name="plant" type="{ctype}" source="ArmPlant.fmu">
        <ssd:Connectors><ssd:Connector name="ep_shoulder" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="shoulder" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
        <ssd:ParameterBindings>{binding}</ssd:ParameterBindings>
      </ssd:Component>
      {elements}
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="plant" startConnector="shoulder" endElement="plant" endConnector="ep_shoulder">{transform}</ssd:Connection>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


def inline(value_xml):
    return ("<ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version=\"1.0\" name=\"p\"><ssv:Parameters>"
            f"<ssv:Parameter name=\"kp\">{value_xml}</ssv:Parameter>"
            "</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding>")


GOOD = dict(version="1.0", ctype="application/x-fmu-sharedlibrary", binding=inline('<ssv:Real value="900"/>'),
            elements="", transform="", sysbinding="")
# (what changes, the reason both readers give)
REFUSED = [
    ({"version": "2.0"}, "unsupported SSP version"),
    ({"elements": '<ssd:System name="inner"/>'}, "nested systems are not supported"),
    ({"elements": '<ssd:SignalDictionaryReference name="d" dictionary="x"/>'}, "signal dictionaries are not supported"),
    ({"elements": '<ssd:Component name="plant" source="B.fmu"/>'}, "two components are named"),
    ({"ctype": "application/x-ssp-package"}, "is not supported (only FMUs)"),
    ({"transform": '<ssc:LinearTransformation factor="2"/>'}, "transformations are not supported"),
    ({"binding": '<ssd:ParameterBinding type="text/plain" source="p.ssv"/>'}, "ParameterBinding of unsupported type"),
    ({"binding": "<ssd:ParameterBinding/>"}, "neither a source nor inline ParameterValues"),
    ({"binding": inline('<ssv:Real value="900"/>').replace("</ssd:ParameterBinding>",
                                                           "<ssd:ParameterMapping/></ssd:ParameterBinding>")},
     "ParameterMapping is not supported"),
    ({"binding": inline('<ssv:Real value="fast"/>')}, "is not a number"),
    ({"binding": inline('<ssv:Integer value="1.5"/>')}, "is not an integer"),
    ({"binding": inline('<ssv:Boolean value="yes"/>')}, "is not a Boolean"),
    ({"binding": inline("<ssv:Real/>")}, "without value"),
]


def write_ssd(tmp_path, **change):
    ssd = tmp_path / "SystemStructure.ssd"
    ssd.write_text(SSD_HEAD.format(**{**GOOD, **change}))
    return ssd


def rust_error(ssd, tmp_path):
    r = subprocess.run([str(reach_binary()), "export-ssp", str(tmp_path / "out.ssp"), "--system", str(ssd)],
                       capture_output=True, text=True)
    return r.returncode, r.stderr


def test_the_good_variant_is_read_by_both(tmp_path):
    """The refusals below change one thing each of a system both readers take (its FMU is
    the repository's built ArmPlant, the master's fallback for a missing source)."""
    ssd = write_ssd(tmp_path)
    assert ssp.read_system(ssd).parameters("plant") == {"kp": 900.0}
    assert rust_parameters(ssd, None, tmp_path) == {"plant.kp": 900.0}


def test_system_bindings_override_the_components_as_in_rust(tmp_path):
    """A system-level binding (names `<prefix><component>.<variable>`) after the component's
    own: the shipped systems have none, so this is the precedence's one check."""
    sysb = ('<ssd:ParameterBindings><ssd:ParameterBinding prefix="x."><ssd:ParameterValues>'
            '<ssv:ParameterSet version="1.0" name="s"><ssv:Parameters>'
            '<ssv:Parameter name="x.plant.kp"><ssv:Real value="800"/></ssv:Parameter>'
            '<ssv:Parameter name="x.plant.kd"><ssv:Real value="30"/></ssv:Parameter>'
            '<ssv:Parameter name="x.nobody.kd"><ssv:Real value="1"/></ssv:Parameter>'
            '</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
    ssd = write_ssd(tmp_path, sysbinding=sysb)
    rust = rust_parameters(ssd, ["plant.kd=35"], tmp_path)
    assert rust == {"plant.kp": 800.0, "plant.kd": 35}
    py = ssp.read_system(ssd, ["plant.kd=35"]).parameters("plant")
    assert {f"plant.{k}": typed_like(v, rust[f"plant.{k}"]) for k, v in py.items()} == rust


@pytest.mark.parametrize("change,why", REFUSED, ids=[w.split()[0] + "-" + str(i) for i, (_, w) in enumerate(REFUSED)])
def test_what_rust_refuses_reach_gym_refuses(change, why, tmp_path):
    ssd = write_ssd(tmp_path, **change)
    code, err = rust_error(ssd, tmp_path)
    assert code != 0 and why in err.replace("'", ""), f"reach: {err}"
    with pytest.raises(ssp.SspError, match=re.escape(why)):
        ssp.read_system(ssd)


@pytest.mark.parametrize("role", ["plant", "learner"])
def test_the_contract_is_rusts(role):
    """env.CONTRACT and learner.CONTRACT (what reach_gym refuses an FMU without) are `reach
    contract`'s required variables of the plant and the learner."""
    from reach_gym import env, learner
    out = subprocess.run([str(reach_binary()), "contract"], check=True, capture_output=True, text=True).stdout
    rust = json.loads(out)[role]["required"]
    kinds = {"Real": "real", "Boolean": "bool", "Integer": "int"}
    ours = env.CONTRACT if role == "plant" else learner.CONTRACT
    assert ours == {v["name"]: (v["causality"], kinds[v["type"]]) for v in rust}


def test_a_learner_without_the_contract_is_refused_naming_what_is_missing():
    """The plant FMU as the learner: every learner variable it lacks is named."""
    from conftest import fmu_path
    from reach_gym.learner import PaperLearner
    from reach_gym import FMUError
    with pytest.raises(FMUError, match=r"does not meet the learner contract.*ability: missing.*value: missing"):
        PaperLearner(learner=fmu_path("ArmPlant"))


def test_the_inversion_lead_port_gives_rusts_leads_on_a_real_trial():
    """reach_gym.evaluate's Fig. 8 measure on the trained trial of a real run (systems/paper-v2,
    seed 1: the report's fig8.csv) gives the leads the Rust report wrote (fig8_lead.json;
    orchestrator/report/tests/fig8_lead.rs holds Rust's algorithm to the same file)."""
    from reach_gym.evaluate import inversion_lead
    data = ROOT / "tests" / "data" / "fig8-paper-v2-seed1"
    with open(data / "fig8.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["ep_desired_shoulder_deg"] != ""]
    rust = json.loads((data / "fig8_lead.json").read_text())
    for joint in ("shoulder", "elbow"):
        ep = [math.radians(float(r[f"ep_desired_{joint}_deg"])) for r in rows]
        q = [math.radians(float(r[f"{joint}_deg"])) for r in rows]
        want = rust[f"inversion_lead_{joint}_s"]
        assert want is not None, f"the trial has Fig. 8's {joint} inversion"
        assert inversion_lead(ep, q) == want, joint
