"""The paper's learner, the ReachLearner FMU, as a policy of :class:`reach_gym.ReachEnv`, and the
paper's training protocol (``reach train``) run through the environment.

The environment is the plant's half of the master's step (design.md 2.4); this module is the
learner's half and the protocol around it (design.md 3, trainer.rs, trial.rs):

* the learner is instantiated and initialized once, with the system's learner parameters and
  ``seed`` (``seed mod (2^31 - 1)``, as the master sets it); it is never reset; its time is its
  own step count x 0.01 s;
* each learner step gets the observation's joint angles and gaze (the plant's outputs at t),
  the plant's last ``reward`` (after a reset: the plant's reward right after initialization),
  ``trial_start`` on a trial's first step, ``learning`` on and the ability
  A(c) = start + (end - start) c / cycles at the training cycle c (plant steps so far);
* its EPs (``ep_shoulder``, ``ep_elbow``) are the action;
* a rewarded step is shown to the learner once more (one extra learner step, its EPs unused)
  before the trial ends; a timeout (``truncated``) ends the trial without it;
* training stops when the budget of cycles is spent, mid-trial if need be.

:func:`train` returns one row per trial in the columns of ``trials.csv``; with the same postures
(``reach train --postures``), seed and system, they equal ``reach train``'s bit for bit
(tests/python/test_gym_parity.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import ssp
from .env import DT, ReachEnv
from .fmu import FMU, check_contract

LEARNER_INPUTS = ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward"]

# What the protocol needs of a learner (`reach contract`'s learner role; tests/python/
# test_gym_asks_rust.py checks this table against it).
CONTRACT = {
    **{n: ("input", "real") for n in LEARNER_INPUTS},
    "trial_start": ("input", "bool"), "ability": ("input", "real"), "learning": ("input", "bool"),
    **{n: ("output", "real") for n in ("ep_shoulder", "ep_elbow", "ep_desired_shoulder", "ep_desired_elbow",
                                       "value", "surprise")},
}



class PaperLearner:
    """The ReachLearner FMU (or any learner FMU of design.md 2.2) driven through fmpy."""

    def __init__(self, system="paper", learner=None, seed: int = 1, set=None, extra=()):
        self.system = ssp.read_system(system, set=set)
        path = learner or ssp.component_fmu(self.system, "learner")
        self.fmu = FMU(path, instance_name="learner")
        f = self.fmu
        check_contract(f, CONTRACT, "learner", "2.2")
        params = [(n, f.typed(n, v)) for n, v in self.system.components["learner"].parameters]
        if f.has("seed"):
            params.append(("seed", int(seed) % (2**31 - 1)))
        params += [(n, f.typed(n, v)) for n, v in extra]
        f.initialize(params, 0.0)
        self.steps = 0
        self._set_inputs = f.setter(LEARNER_INPUTS, "real")
        self._set_ability = f.setter(["ability"], "real")
        self._set_flags = f.setter(["trial_start", "learning"], "bool")
        self._get_ep = f.getter(["ep_shoulder", "ep_elbow"], "real")
        self._get_more = f.getter(["ep_desired_shoulder", "ep_desired_elbow", "value", "surprise"], "real")

    def step(self, shoulder, elbow, gaze_pan, gaze_tilt, reward, trial_start: bool, ability: float,
             learning: bool = True):
        """One learner step (``fmi2DoStep(steps x 0.01, 0.01)``); returns its EPs (rad)."""
        t = self.steps * DT
        self._set_ability([float(ability)])
        self._set_flags([bool(trial_start), bool(learning)])
        self._set_inputs([float(shoulder), float(elbow), float(gaze_pan), float(gaze_tilt), float(reward)])
        self.fmu.do_step(t, DT)
        self.steps += 1
        return self._get_ep()

    def act(self, obs, reward, trial_start, ability, learning=True):
        """:meth:`step` with the inputs from a raw (un-normalized) observation of the env."""
        return self.step(obs[0], obs[1], obs[2], obs[3], reward, trial_start, ability, learning)

    def desired(self):
        """EP_d (the actor's desired EPs, before the noise), value and surprise of the last step."""
        return self._get_more()

    def close(self):
        self.fmu.close()


@dataclass
class Trial:
    """One row of trials.csv (angles in rad here; ``trials.csv`` writes degrees)."""

    trial: int
    start_shoulder: float
    start_elbow: float
    cycles: int
    reached: bool
    cup_hit: bool

    def csv_row(self):
        return (self.trial, math.degrees(self.start_shoulder), math.degrees(self.start_elbow), self.cycles,
                int(self.reached), int(self.cup_hit))


def train(env: ReachEnv, learner: PaperLearner, cycles: int, ability_start: float = 0.1,
          ability_end: float = 0.9, on_trial=None):
    """The paper's training protocol (``reach train``) through ``env`` with ``learner`` as the
    policy, for ``cycles`` plant steps. ``env`` must give raw observations
    (``normalize=False``) and absolute actions; its postures come from its own source (a
    ``postures`` list for ``reach train --postures`` parity). Returns the list of
    :class:`Trial` and a summary dict (cycles, trials, contacts, invalid_draws)."""
    if env.normalize or env.action_mode != "absolute":
        raise ValueError("the paper's learner needs ReachEnv(normalize=False, action='absolute')")
    n = max(int(cycles), 1)
    span = ability_end - ability_start

    def ability(c):
        return ability_start + span * c / n  # schedule.rs: start + (end - start) c / cycles

    done = 0
    trials = []
    invalid = 0
    contacts = 0
    while done < cycles:
        try:
            obs, info = env.reset()
        except IndexError:  # a postures list is exhausted: reach stops training there too
            break
        invalid += info["invalid_draws"]
        reward = info["plant_reward"]
        k = 0
        reached = False
        cup_hit = False
        while k < env.timeout and done < cycles:
            ep = learner.act(obs, reward, k == 0, ability(done))
            obs, reward, terminated, truncated, info = env.step(ep)
            k += 1
            done += 1
            cup_hit = info["cup_hit"]
            if terminated:
                learner.act(obs, reward, False, ability(done))  # the rewarded step shown to the learner
                reached = True
                break
        t = Trial(len(trials) + 1, env.posture[0], env.posture[1], k, reached, cup_hit)
        trials.append(t)
        contacts += reached
        if on_trial is not None:
            on_trial(t)
    return trials, {"cycles": done, "trials": len(trials), "contacts": contacts, "invalid_draws": invalid,
                    "learner_steps": learner.steps}
