"""The paper's reaching task as a :class:`gymnasium.Env` over any plant FMU of the contract
(docs/design.md 2.1), through fmpy (FMI 2.0 or 3.0).

One ``step`` is the plant's half of one master step (design.md 2.4): the action (the two EPs)
is set on the plant's inputs, the plant steps 0.01 s (``fmi2DoStep(k * 0.01, 0.01)``, k its
step count in the trial), and its outputs at t + 0.01 s are the observation. The policy is the
learner's half: whatever maps an observation to EPs. So a loop ``action = policy(obs); obs, ...
= env.step(action)`` is the master's loop with the policy in the learner's place, and the
paper's learner (the ReachLearner FMU, :class:`reach_gym.learner.PaperLearner`) driven that way
reproduces ``reach train`` bit for bit (tests/python/test_gym_parity.py).

The choices the issue leaves open, and what this environment does:

* **Episode** = one trial. ``reset`` resets the plant (fmi2Reset after the first start) and
  initializes it with the system's parameters and the start posture (``shoulder_start``,
  ``elbow_start`` set last, as the master does). Start postures: uniform over the learner's
  joint ranges from ``self.np_random`` (shoulder, then elbow; seeded by ``reset(seed=...)``),
  or in order from ``postures`` (a list of (shoulder, elbow) in rad; the same list as
  ``reach train --postures``), or ``reset(options={"posture": (s, e)})``. A posture with
  ``cup_contact``, ``handle_contact`` or reward >= 0.5 right after initialization is invalid:
  the next one is drawn (at most 10,000 in a row, then an error, like ``reach``); a posture
  given in ``options`` that is invalid raises :class:`InvalidPosture` (evaluations skip it).
  ``info["invalid_draws"]`` counts the invalid postures skipped before this one.
* **Reward**: the plant's ``reward`` output (1.0 on the step whose physics touched the handle
  with the hand, else 0.0): the paper's sparse reward, unshaped, no step cost.
* **terminated**: reward > 0.5 (the master's test). **truncated**: after ``timeout`` (600)
  steps of 0.01 s without reward (``truncated`` is never set together with ``terminated``).
  ``step()`` after either raises ``RuntimeError``: call ``reset()`` (the registered ids also
  have ``max_episode_steps`` = 600, the same limit).
  ``info`` on every step: ``cycles`` (plant steps in this trial), ``cup_contact``,
  ``handle_contact``, ``cup_hit`` (a cup contact on a step before the rewarded one, as
  ``reach`` counts it), ``reached``; at the end also ``time_to_reach_s`` = cycles x 0.01 s (a
  timeout counts 600 x 0.01 = 6 s, as the paper's means do) and, on a rewarded step of a plant
  that reports it, ``touch_part`` (1 wrist ... 6 little finger) and ``touch_fingertip``.
* **Observation** (the paper's POMDP): ``[shoulder, elbow, gaze_pan, gaze_tilt]``, rad, the
  plant's outputs unchanged (float64); ``observe_velocities=True`` appends
  ``[shoulder_velocity, elbow_velocity]`` (rad/s). Bounds: the joint ranges widened by 0.5 rad
  (the plant never leaves its ranges by more: beyond that it reports an error), gaze within
  [-pi, pi], velocities within [-500, 500] rad/s (the plant's divergence limits).
  ``normalize=True`` maps each component affinely (float32): joints and gaze so that the
  learner's ranges (``shoulder_min/max``, ``elbow_min/max``, ``pan_min/max``, ``tilt_min/max``)
  become [-1, 1], velocities divided by 10 rad/s; for neural-network learners.
* **Action**: ``action="absolute"`` (default): the EPs ``[ep_shoulder, ep_elbow]`` in rad,
  Box = the joint ranges (the learner's ranges: shoulder 0..pi, elbow 0..160 deg by default),
  float64; values outside are clipped to it (the plant clamps too). ``action="relative"``: the
  paper's form (eq. 3: EP^r relative to the joint angles): EP = J + a, J the joint angles of
  the current observation, a in [-(max - min), max - min] per joint, the sum clipped to the
  ranges. With ``normalize=True`` either box is [-1, 1]^2 (float32), scaled affinely to it.
* **Parameters**: ``system`` (``"paper"``, the default; ``"paper-stated"``, ``"mirrored"``; or an
  ``.ssd`` path) gives the plant's parameter bindings and FMU, read from the files now; ``set``
  overrides like ``reach --set`` (``{"plant.kp": 900}`` or ``["plant.kp=900"]``; ``learner.*``
  entries change only the ranges read here); ``plant`` replaces the system's plant FMU (a path,
  or the name of a built FMU: ``"ArmPlantAnalytic"``); ``fmi=3`` takes the FMI 3.0 twin.
* **Rendering**: ``render_mode="rgb_array"``: the top view (table, cup, handle, arm, hand,
  fingertip), ``render_size`` pixels square.
* **The cup's place** (beyond the paper, docs/generalization.md): by default the system's
  (``cup_x``, ``cup_y``); ``cup_region`` draws it for every episode from ``self.np_random``,
  spelled like ``reach train --cup-region`` (``"disc:X,Y,R"`` uniform over the disc,
  ``"rect:X0,Y0,X1,Y1"``, ``"places:X,Y;X,Y;..."`` one of the places; metres, world frame);
  ``cups`` gives one place per episode in order (e.g. a run's ``trial_places.csv``), and
  ``reset(options={"cup": (x, y)})`` this episode's. The place is set on the plant at the reset
  (``cup_x``, ``cup_y``, contract parameters), before the start posture; an invalid posture is
  redrawn at the same place. The gaze in the observation foveates the cup wherever it is;
  ``info["cup"]`` is the episode's place.

Every instance owns its FMU instance (its own unpacked copy), so ``gymnasium.vector`` sync and
async work; the plant is deterministic, so the same seed gives the same episodes.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Optional, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import ssp
from .fmu import FMU, FMUError, check_contract as check_variables

DT = 0.01
TIMEOUT = 600
MAX_INVALID_IN_A_ROW = 10_000

# What the protocol needs of a plant (orchestrator/protocol/src/protocol/contract.rs, PLANT).
CONTRACT = {
    "ep_shoulder": ("input", "real"), "ep_elbow": ("input", "real"),
    "shoulder": ("output", "real"), "elbow": ("output", "real"),
    "shoulder_velocity": ("output", "real"), "elbow_velocity": ("output", "real"),
    "gaze_pan": ("output", "real"), "gaze_tilt": ("output", "real"),
    "fingertip_x": ("output", "real"), "fingertip_y": ("output", "real"), "fingertip_z": ("output", "real"),
    "handle_contact": ("output", "bool"), "cup_contact": ("output", "bool"), "reward": ("output", "real"),
    "shoulder_start": ("parameter", "real"), "elbow_start": ("parameter", "real"),
    "kp": ("parameter", "real"), "kd": ("parameter", "real"),
}
REAL_OUT = ["shoulder", "elbow", "shoulder_velocity", "elbow_velocity", "gaze_pan", "gaze_tilt",
            "fingertip_x", "fingertip_y", "fingertip_z", "reward"]
BOOL_OUT = ["handle_contact", "cup_contact"]
# index of each real output in REAL_OUT
S, E, SV, EV, PAN, TILT, TX, TY, TZ, R = range(10)

PAPER_RANGES = {"shoulder_min": 0.0, "shoulder_max": math.pi, "elbow_min": 0.0,
                "elbow_max": math.radians(160.0), "pan_min": -math.pi / 3, "pan_max": math.pi / 3,
                "tilt_min": -math.pi / 2, "tilt_max": 0.0}
JOINT_MARGIN = 0.5
VELOCITY_LIMIT = 500.0
VELOCITY_SCALE = 10.0


class InvalidPosture(ValueError):
    """A start posture given in ``reset(options={"posture": ...})`` touches the cup or the handle
    right after initialization (the protocol skips such postures)."""


def check_contract(plant: FMU) -> None:
    """Refuse a plant lacking a contract variable, listing every mismatch (like ``reach``)."""
    check_variables(plant, CONTRACT, "plant", "2.1")


def learner_ranges(system: Optional[ssp.System]) -> dict:
    """The learner's ranges (joints and gaze, rad) as the master reads them (rig.rs,
    ``range_param``): the system's learner binding, else the learner FMU's start value, else
    the paper's."""
    out = dict(PAPER_RANGES)
    if system is None or "learner" not in system.components:
        return out
    bound = system.parameters("learner")
    from fmpy import read_model_description
    learner = ssp.component_fmu(system, "learner")  # FileNotFoundError naming it when missing
    try:
        md = read_model_description(str(learner))
    except Exception as e:
        raise FMUError(f"cannot read the learner's ranges from {learner} (the system's learner, "
                       f"{system.path}): {e}") from e
    starts = {v.name: float(v.start) for v in md.modelVariables if v.name in out and v.start is not None}
    for k in out:
        if k in bound:
            out[k] = float(bound[k])
        elif k in starts:
            out[k] = starts[k]
    return out


def resolve_plant(plant, fmi: int, system):
    """The plant FMU file: a path; or a name (``"ArmPlantAnalytic"``) in the built FMUs
    (:func:`reach_gym.ssp.fmu_dir`, ``fmi3/`` below it for ``fmi=3``); or, with ``plant=None``,
    the system's plant (its file of that name among the FMI 3.0 twins for ``fmi=3``)."""
    if fmi not in (2, 3):
        raise ValueError(f"fmi must be 2 or 3, not {fmi!r}")
    if plant is None:
        if system is None:
            raise ValueError("give a system or a plant FMU")
        p = ssp.component_fmu(system, "plant")
        if fmi == 3:
            p = ssp.fmu_dir() / "fmi3" / p.name
        return p
    s = str(plant)
    if "/" not in s and os.sep not in s and not s.endswith(".fmu"):
        d = ssp.fmu_dir() / "fmi3" if fmi == 3 else ssp.fmu_dir()
        return d / f"{s}.fmu"
    return Path(s)


TABLE_M = 1.0  # |x|, |y| of a place at most (the table; orchestrator/protocol/src/protocol/places.rs)


def check_place(p, what="a place"):
    """A place (x, y) in metres as two finite floats on the table, else ValueError naming it."""
    try:
        x, y = (float(v) for v in p)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: {p!r} is not a place (x, y) in metres") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f"{what}: ({x}, {y}) is not finite")
    if abs(x) > TABLE_M or abs(y) > TABLE_M:
        raise ValueError(f"{what}: the place ({x}, {y}) m is off the table (|x| and |y| at most {TABLE_M} m)")
    return (x, y)


class CupRegion:
    """Where the cup stands, drawn per episode: the spellings of ``reach train --cup-region``
    (``disc:X,Y,R``, ``rect:X0,Y0,X1,Y1``, ``places:X,Y;X,Y;...``), with the same draw from two
    uniform numbers u, v in [0, 1) (a disc: radius R sqrt(u), angle 2 pi v; a list: place
    floor(u n))."""

    def __init__(self, kind, values):
        self.kind, self.values = kind, values

    def draw(self, u, v):
        if self.kind == "disc":
            x, y, r = self.values
            rho, a = r * math.sqrt(u), 2 * math.pi * v
            return (x + rho * math.cos(a), y + rho * math.sin(a))
        if self.kind == "rect":
            x0, y0, x1, y1 = self.values
            return (x0 + u * (x1 - x0), y0 + v * (y1 - y0))
        p = self.values
        return p[min(int(u * len(p)), len(p) - 1)]

    def contains(self, p, eps=1e-9):
        if self.kind == "disc":
            x, y, r = self.values
            return math.hypot(p[0] - x, p[1] - y) <= r + eps
        if self.kind == "rect":
            x0, y0, x1, y1 = self.values
            return x0 - eps <= p[0] <= x1 + eps and y0 - eps <= p[1] <= y1 + eps
        return any(abs(q[0] - p[0]) <= 1e-6 and abs(q[1] - p[1]) <= 1e-6 for q in self.values)


def parse_cup_region(spec) -> CupRegion:
    """A :class:`CupRegion` from its spelling (or a sequence of places), ValueError naming the fault."""
    if isinstance(spec, CupRegion):
        return spec
    if not isinstance(spec, str):
        return CupRegion("places", [check_place(p, "cup_region") for p in spec] or _no_places(spec))
    what = f"cup_region {spec!r}"
    kind, sep, body = spec.strip().partition(":")
    if not sep:
        raise ValueError(f"{what}: no kind before ':' (disc:X,Y,R | rect:X0,Y0,X1,Y1 | places:X,Y;...)")

    def nums(text):
        out = []
        for t in text.split(","):
            try:
                x = float(t)
            except ValueError:
                raise ValueError(f"{what}: {t.strip()!r} is not a number") from None
            if not math.isfinite(x):
                raise ValueError(f"{what}: {t.strip()!r} is not a finite number")
            out.append(x)
        return out

    kind = kind.strip()
    if kind == "disc":
        v = nums(body)
        if len(v) != 3:
            raise ValueError(f"{what}: a disc is X,Y,R")
        if v[2] <= 0:
            raise ValueError(f"{what}: the radius must be positive")
        check_place((v[0] - v[2], v[1] - v[2]), what)
        check_place((v[0] + v[2], v[1] + v[2]), what)
        return CupRegion("disc", v)
    if kind == "rect":
        v = nums(body)
        if len(v) != 4:
            raise ValueError(f"{what}: a rectangle is X0,Y0,X1,Y1")
        if v[0] >= v[2] or v[1] >= v[3]:
            raise ValueError(f"{what}: a rectangle needs X0 < X1 and Y0 < Y1")
        check_place(v[:2], what)
        check_place(v[2:], what)
        return CupRegion("rect", v)
    if kind == "places":
        places = []
        for item in (t for t in body.split(";") if t.strip()):
            v = nums(item)
            if len(v) != 2:
                raise ValueError(f"{what}: {item.strip()!r} is not a place X,Y")
            places.append(check_place(v, what))
        return CupRegion("places", places or _no_places(spec))
    raise ValueError(f"{what}: unknown kind {kind!r} (disc, rect, places)")


def _no_places(spec):
    raise ValueError(f"cup_region {spec!r}: no places")


class ReachEnv(gym.Env):
    """The reaching task over a plant FMU (see the module's documentation for every choice)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": int(round(1 / DT))}

    def __init__(
        self,
        system="paper",
        plant=None,
        set=None,
        observe_velocities: bool = False,
        action: str = "absolute",
        normalize: bool = False,
        timeout: int = TIMEOUT,
        postures: Optional[Sequence[Sequence[float]]] = None,
        render_mode: Optional[str] = None,
        render_size: int = 256,
        fmi: int = 2,
        cup_region=None,
        cups: Optional[Sequence[Sequence[float]]] = None,
    ):
        if action not in ("absolute", "relative"):
            raise ValueError(f"action must be 'absolute' or 'relative', not {action!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: only 'rgb_array' is offered")
        self.system = ssp.read_system(system, set=set) if system is not None else None
        plant = resolve_plant(plant, fmi, self.system)
        self.ranges = learner_ranges(self.system)
        self.observe_velocities = bool(observe_velocities)
        self.action_mode = action
        self.normalize = bool(normalize)
        self.timeout = int(timeout)
        self.render_mode = render_mode
        self.render_size = int(render_size)
        self._postures = [tuple(map(float, p)) for p in postures] if postures is not None else None
        self._next_posture = 0
        self.cup_region = parse_cup_region(cup_region) if cup_region is not None else None
        self._cups = [check_place(c, "cups") for c in cups] if cups is not None else None
        self._next_cup = 0
        self.cup = None

        self.plant = FMU(plant, instance_name="plant")
        try:
            check_contract(self.plant)
            self._params = []
            if self.system is not None and "plant" in self.system.components:
                for n, v in self.system.components["plant"].parameters:
                    if not self.plant.has(n):
                        hint = ""
                        if self.system.path.parent.name == "paper":
                            hint = (" (the default system binds the calibrated choices of docs/calibration.md; "
                                    "for a plant without them use system='paper-stated')")
                        raise FMUError(f"{self.plant.path.name} has no variable {n!r} bound by {self.system.path}{hint}")
                    self._params.append((n, self.plant.typed(n, v)))
            if (self.cup_region is not None or self._cups is not None) and not (
                    self.plant.has("cup_x") and self.plant.has("cup_y")):
                raise FMUError(f"{self.plant.path.name} has no cup_x / cup_y parameters to put the cup at a place")
            self._get_real = self.plant.getter(REAL_OUT, "real")
            self._get_bool = self.plant.getter(BOOL_OUT, "bool")
            self._set_ep = self.plant.setter(["ep_shoulder", "ep_elbow"], "real")
            self._touch = None
            if self.plant.has("handle_touch_part") and self.plant.has("handle_touch_fingertip"):
                self._touch = (self.plant.getter(["handle_touch_part"], self.plant.kind("handle_touch_part")),
                               self.plant.getter(["handle_touch_fingertip"], "bool"))
        except Exception:
            self.plant.close()
            raise

        r = self.ranges
        self.joint_low = np.array([r["shoulder_min"], r["elbow_min"]], dtype=np.float64)
        self.joint_high = np.array([r["shoulder_max"], r["elbow_max"]], dtype=np.float64)
        raw_low = [r["shoulder_min"] - JOINT_MARGIN, r["elbow_min"] - JOINT_MARGIN, -math.pi, -math.pi]
        raw_high = [r["shoulder_max"] + JOINT_MARGIN, r["elbow_max"] + JOINT_MARGIN, math.pi, math.pi]
        centre = [(r["shoulder_min"] + r["shoulder_max"]) / 2, (r["elbow_min"] + r["elbow_max"]) / 2,
                  (r["pan_min"] + r["pan_max"]) / 2, (r["tilt_min"] + r["tilt_max"]) / 2]
        half = [(r["shoulder_max"] - r["shoulder_min"]) / 2, (r["elbow_max"] - r["elbow_min"]) / 2,
                (r["pan_max"] - r["pan_min"]) / 2, (r["tilt_max"] - r["tilt_min"]) / 2]
        if self.observe_velocities:
            raw_low += [-VELOCITY_LIMIT, -VELOCITY_LIMIT]
            raw_high += [VELOCITY_LIMIT, VELOCITY_LIMIT]
            centre += [0.0, 0.0]
            half += [VELOCITY_SCALE, VELOCITY_SCALE]
        self._obs_centre = np.array(centre)
        self._obs_half = np.array(half)
        raw_low, raw_high = np.array(raw_low), np.array(raw_high)
        if self.normalize:
            self.observation_space = spaces.Box(((raw_low - self._obs_centre) / self._obs_half).astype(np.float32),
                                                ((raw_high - self._obs_centre) / self._obs_half).astype(np.float32),
                                                dtype=np.float32)
        else:
            self.observation_space = spaces.Box(raw_low, raw_high, dtype=np.float64)
        width = self.joint_high - self.joint_low
        if self.action_mode == "absolute":
            self._act_low, self._act_high = self.joint_low.copy(), self.joint_high.copy()
        else:
            self._act_low, self._act_high = -width, width.copy()
        if self.normalize:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        else:
            self.action_space = spaces.Box(self._act_low, self._act_high, dtype=np.float64)

        # the system's cup place (None where the plant has no cup parameters)
        cx, cy = self.plant_parameter("cup_x"), self.plant_parameter("cup_y")
        self._home = (float(cx), float(cy)) if cx is not None and cy is not None else None
        self._out = None  # the plant's real outputs (list, REAL_OUT order)
        self._flags = None  # handle_contact, cup_contact
        self.cycles = 0
        self.cup_hit = False
        self.reached = False
        self.ep = np.array([math.nan, math.nan])
        self.posture = None
        self._started = False
        self._ended = False

    # -- the protocol ----------------------------------------------------------------------
    def start(self, shoulder: float, elbow: float, cup=None) -> bool:
        """Reset and initialize the plant at a posture (rad), with the cup at ``cup`` (x, y in m;
        ``None``: the system's place); False if the posture is invalid (cup or handle contact, or
        reward, right after initialization). The trial restarts."""
        place = []
        if cup is not None:
            if not (self.plant.has("cup_x") and self.plant.has("cup_y")):
                raise FMUError(f"{self.plant.path.name} has no cup_x / cup_y parameters to put the cup at a place")
            place = [("cup_x", float(cup[0])), ("cup_y", float(cup[1]))]
        self.cup = self._home if cup is None else (float(cup[0]), float(cup[1]))
        self.plant.initialize(self._params + place + [("shoulder_start", float(shoulder)), ("elbow_start", float(elbow))], 0.0)
        self._read()
        self.cycles = 0
        self.cup_hit = False
        self.reached = False
        self.posture = (float(shoulder), float(elbow))
        self.ep = np.array([math.nan, math.nan])
        self._started = True
        self._ended = False
        return not (self._flags[1] or self._flags[0] or self._out[R] >= 0.5)

    def _read(self):
        self._out = self._get_real()
        self._flags = [bool(b) for b in self._get_bool()]

    def _draw(self):
        if self._postures is not None:
            if self._next_posture >= len(self._postures):
                raise IndexError(f"the postures list is exhausted after {len(self._postures)} postures")
            p = self._postures[self._next_posture]
            self._next_posture += 1
            return p
        r = self.ranges
        s = r["shoulder_min"] + self.np_random.random() * (r["shoulder_max"] - r["shoulder_min"])
        e = r["elbow_min"] + self.np_random.random() * (r["elbow_max"] - r["elbow_min"])
        return s, e

    def _draw_cup(self, options):
        """This episode's cup place: ``options["cup"]``, else the next of ``cups``, else a draw
        from ``cup_region`` (two numbers from ``np_random``, drawn before the posture), else
        ``None`` (the system's place)."""
        if "cup" in options:
            return check_place(options["cup"], "options['cup']")
        if self._cups is not None:
            if self._next_cup >= len(self._cups):
                raise IndexError(f"the cups list is exhausted after {len(self._cups)} places")
            c = self._cups[self._next_cup]
            self._next_cup += 1
            return c
        if self.cup_region is not None:
            return self.cup_region.draw(self.np_random.random(), self.np_random.random())
        return None

    def _obs(self):
        o = self._out
        v = [o[S], o[E], o[PAN], o[TILT]]
        if self.observe_velocities:
            v += [o[SV], o[EV]]
        x = np.array(v, dtype=np.float64)
        if self.normalize:
            return ((x - self._obs_centre) / self._obs_half).astype(np.float32)
        return x

    def _info(self, invalid=0):
        o = self._out
        return {
            "cycles": self.cycles,
            "time_s": self.cycles * DT,
            "posture": self.posture,
            "shoulder": o[S], "elbow": o[E],
            "fingertip": (o[TX], o[TY], o[TZ]),
            "plant_reward": o[R],
            "handle_contact": self._flags[0],
            "cup_contact": self._flags[1],
            "cup_hit": self.cup_hit,
            "reached": self.reached,
            "invalid_draws": invalid,
            "cup": self.cup,
        }

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        options = options or {}
        if "postures" in options:
            self._postures = [tuple(map(float, p)) for p in options["postures"]]
            self._next_posture = 0
        invalid = 0
        cup = self._draw_cup(options)
        if "posture" in options:
            s, e = map(float, options["posture"])
            if not self.start(s, e, cup):
                where = "" if cup is None else f" with the cup at ({cup[0]}, {cup[1]}) m"
                raise InvalidPosture(f"start posture ({math.degrees(s):.2f}, {math.degrees(e):.2f}) deg touches the cup or the handle{where}")
        else:
            while True:
                s, e = self._draw()
                if self.start(s, e, cup):
                    break
                invalid += 1
                if invalid >= MAX_INVALID_IN_A_ROW:
                    raise RuntimeError(f"{MAX_INVALID_IN_A_ROW} start postures in a row touch the cup or handle right after initialization: check the plant's geometry")
        return self._obs(), self._info(invalid)

    def eps(self, action) -> np.ndarray:
        """The EPs (rad) an action stands for, as the plant gets them (before its own clamp)."""
        a = np.asarray(action, dtype=np.float64).reshape(2)
        if self.normalize:
            a = self._act_low + (np.clip(a, -1.0, 1.0) + 1.0) * 0.5 * (self._act_high - self._act_low)
        else:
            a = np.clip(a, self._act_low, self._act_high)
        if self.action_mode == "relative":
            a = np.clip(a + np.array([self._out[S], self._out[E]]), self.joint_low, self.joint_high)
        return a

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._ended:
            how = "terminated (the hand reached the handle)" if self.reached else f"truncated (timeout, {self.timeout} steps)"
            raise RuntimeError(f"the episode ended at step {self.cycles}, {how}: call reset() before step()")
        ep = self.eps(action)
        self.ep = ep
        self._set_ep([float(ep[0]), float(ep[1])])
        self.plant.do_step(self.cycles * DT, DT)
        self.cycles += 1
        self._read()
        reward = float(self._out[R])
        handle, cup = self._flags
        terminated = reward > 0.5  # the master's test (trial.rs)
        if terminated:
            self.reached = True
        elif cup:
            self.cup_hit = True
        truncated = (not terminated) and self.cycles >= self.timeout
        info = self._info()
        if terminated and self._touch is not None:
            info["touch_part"] = int(self._touch[0]()[0])
            info["touch_fingertip"] = bool(self._touch[1]()[0])
        if terminated or truncated:
            info["time_to_reach_s"] = self.cycles * DT
            self._ended = True
        return self._obs(), reward, terminated, truncated, info

    # -- geometry and rendering ------------------------------------------------------------
    def plant_parameter(self, name: str, default=None):
        """A plant parameter as bound (the system's value, else the FMU's start value)."""
        for n, v in self._params:
            if n == name:
                return v
        if self.plant.has(name):
            return self.plant.start_value(name)
        return default

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        from .render import top_view
        return top_view(self, self.render_size)

    def close(self):
        if getattr(self, "plant", None) is not None:
            self.plant.close()
