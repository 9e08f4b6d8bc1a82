#!/usr/bin/env python3
"""The researcher's reference loop: the paper's closed training loop in NumPy + fmpy.

This is the baseline for the performance comparison: the actor-critic of Caligiore,
Guglielmelli, Borghi, Parisi and Baldassarre (2010), eqs. 3-6, written the way a careful researcher would write
it in Python -- a *dense* NumPy implementation (every one of the 882 x 441 actor weights
and traces is touched every step, as the equations read) -- mastering our plant FMU
(ArmPlant.fmu) through fmpy with the 0.01 s master step and the training protocol of
`reach train` (docs/design.md, orchestrator/protocol/src/protocol/trial.rs `Rig::run_trial`):

- start postures drawn uniformly over the joint ranges from the master RNG (ChaCha8,
  seeded like `rand_chacha::ChaCha8Rng::seed_from_u64(seed)`), redrawn when the plant
  reports a cup or handle contact right after initialization;
- per trial: fmi2Reset, fmi2SetupExperiment(0), parameters, Enter/ExitInitializationMode;
  then every cycle: learner step (trial_start on the first cycle, ability rising linearly
  0.1 -> 0.9 over the run), plant setReal + doStep + getReal/getBoolean; a trial ends on
  reward (after one last learner step that sees the reward), after 600 cycles, or when the
  cycle budget is used up;
- no evaluations (they do not change the training sequence of `reach`: it saves and
  restores the learner's state around them).

Precision (the same split as the Rust learner): the actor's weights, traces and the input
vector are float32 (two 1.5 MB matrices: a researcher halves the memory traffic, and the
Rust learner is f32 there too); the critic, the population codes, the read-out and the
noise are float64. `--dtype float64` runs the actor in float64 instead.

Not reproduced from the Rust learner, because they are implementation devices rather than
the model: the fast sparse path, the f32 rational tanh (np.tanh is used), the explicit
flushing of values below 1e-20 / 1e-17 / 1e-9 that keeps the Rust f32 arithmetic out of the
subnormal range, and the deferred (fused) trace update. Reproduced because they are the
model: the input cutoff (population-code activations below 1e-3 are 0, a documented
learner parameter) and the noise generator's random numbers (xoshiro256** seeded by
SplitMix64, reimplemented exactly with Python integers), so the noise sequence is the same.

    numpy_loop.py --fmu ArmPlant.fmu --cycles N [--seed S] [--json] [--trace FILE.csv]
                  [--trials FILE.csv] [--dtype float32|float64]
"""

import argparse
import csv
import json
import math
import platform
import shutil
import sys
import time

import numpy as np
import fmpy
from fmpy import extract, instantiate_fmu, read_model_description

DT = 0.01  # master step, s
TIMEOUT = 600  # cycles per trial
SIDE = 21  # units along one side of a map
UNITS = SIDE * SIDE
M64 = (1 << 64) - 1
M32 = (1 << 32) - 1
DEG = math.pi / 180.0


# ---------------------------------------------------------------------------------------
# Random numbers
# ---------------------------------------------------------------------------------------
def _rotl64(x, k):
    return ((x << k) | (x >> (64 - k))) & M64


class Xoshiro256StarStar:
    """xoshiro256** 1.0 seeded by four SplitMix64 outputs (the learner's noise source,
    learner/src/rng.rs). Uniforms: (next >> 11) * 2^-53; N^rand components 2u - 1."""

    def __init__(self, seed):
        z = seed & M64
        s = []
        for _ in range(4):
            z = (z + 0x9E3779B97F4A7C15) & M64
            r = z
            r = ((r ^ (r >> 30)) * 0xBF58476D1CE4E5B9) & M64
            r = ((r ^ (r >> 27)) * 0x94D049BB133111EB) & M64
            s.append(r ^ (r >> 31))
        self.s = s

    def next_u64(self):
        s = self.s
        result = (_rotl64((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = _rotl64(s[3], 45)
        return result

    def uniform_pm1(self):
        return 2.0 * ((self.next_u64() >> 11) * (1.0 / 9007199254740992.0)) - 1.0


def _rotl32(x, k):
    return ((x << k) | (x >> (32 - k))) & M32


class ChaCha8:
    """The master RNG of `reach train`: ChaCha with 8 rounds, 64-bit block counter, nonce 0,
    seeded from a u64 through PCG32 like rand_core's `seed_from_u64`; f64 = (u64 >> 11) 2^-53
    (rand's StandardUniform). Only a few numbers per trial, so plain Python is plenty."""

    def __init__(self, seed):
        state = seed & M64
        key = []
        for _ in range(8):
            state = (state * 6364136223846793005 + 11634580027462260723) & M64
            xorshifted = (((state >> 18) ^ state) >> 27) & M32
            rot = state >> 59
            key.append(((xorshifted >> rot) | (xorshifted << ((32 - rot) & 31))) & M32)
        self.key = key
        self.block = 0
        self.buf = []
        self.idx = 0

    def _refill(self):
        out = []
        for _ in range(4):  # rand_chacha buffers four blocks (64 words)
            init = [0x61707865, 0x3320646E, 0x79622D32, 0x6B206574] + self.key + [
                self.block & M32, self.block >> 32, 0, 0]
            x = list(init)
            for _ in range(4):  # 8 rounds = 4 double rounds
                for a, b, c, d in ((0, 4, 8, 12), (1, 5, 9, 13), (2, 6, 10, 14), (3, 7, 11, 15),
                                   (0, 5, 10, 15), (1, 6, 11, 12), (2, 7, 8, 13), (3, 4, 9, 14)):
                    x[a] = (x[a] + x[b]) & M32
                    x[d] = _rotl32(x[d] ^ x[a], 16)
                    x[c] = (x[c] + x[d]) & M32
                    x[b] = _rotl32(x[b] ^ x[c], 12)
                    x[a] = (x[a] + x[b]) & M32
                    x[d] = _rotl32(x[d] ^ x[a], 8)
                    x[c] = (x[c] + x[d]) & M32
                    x[b] = _rotl32(x[b] ^ x[c], 7)
            out += [(x[i] + init[i]) & M32 for i in range(16)]
            self.block = (self.block + 1) & M64
        self.buf, self.idx = out, 0

    def random(self):
        if self.idx >= len(self.buf):
            self._refill()
        lo, hi = self.buf[self.idx], self.buf[self.idx + 1]
        self.idx += 2
        return (((hi << 32) | lo) >> 11) * (1.0 / 9007199254740992.0)


# ---------------------------------------------------------------------------------------
# The learner (paper eqs. 3-6, dense)
# ---------------------------------------------------------------------------------------
class DenseReachLearner:
    """Actor (882 -> 441) and critic (441 -> 1) on 21 x 21 maps, in grid units inside.

    Maps: unit (k1, k2) prefers grid point (k1, k2), grid coordinate g = 20 (angle - min) /
    (max - min); a point is coded as x_k = exp(-d_k^2 / 2). Actor a = max(0, tanh(W^T x));
    EP_d = activation-weighted mean of the preferred points; critic v = w . x_arm.
    """

    def __init__(self, seed=1, eta=0.06, gamma=0.99, lam=0.94, sigma=0.05, noise_max=10.0,
                 actor_weight_start=0.001, critic_weight_start=0.0,
                 shoulder=(0.0, math.pi), elbow=(0.0, 160.0 * DEG),
                 pan=(-60.0 * DEG, 60.0 * DEG), tilt=(-90.0 * DEG, 0.0),
                 input_cutoff=1e-3, dtype=np.float32):
        self.eta, self.gamma, self.sigma, self.noise_max = eta, gamma, sigma, noise_max
        self.ranges = (shoulder, elbow, pan, tilt)
        self.cutoff = input_cutoff
        self.dtype = dtype
        self.decay = gamma * lam
        self.decay_actor = dtype(self.decay)
        # actor: W[i, j] = w_ji, input-major so that y = x @ W
        self.W = np.full((2 * UNITS, UNITS), actor_weight_start, dtype=dtype)
        self.E = np.zeros_like(self.W)
        # critic
        self.wc = np.full(UNITS, critic_weight_start)
        self.ec = np.zeros(UNITS)
        self.k = np.arange(SIDE, dtype=np.float64)
        k1, k2 = np.meshgrid(self.k, self.k, indexing="ij")
        self.pref = np.stack([k1.ravel(), k2.ravel()], axis=1)  # (441, 2) preferred points
        self.rng = Xoshiro256StarStar(seed)
        self.noise_buf = (0.0, 0.0)
        self.prev_value = 0.0

    def to_grid(self, axis, angle):
        lo, hi = self.ranges[axis]
        return (angle - lo) / (hi - lo) * (SIDE - 1)

    def from_grid(self, axis, g):
        lo, hi = self.ranges[axis]
        return lo + g * (hi - lo) / (SIDE - 1)

    def code(self, g1, g2):
        """Gaussian population code of the grid point (g1, g2): 441 values, float64."""
        d1 = g1 - self.k
        d2 = g2 - self.k
        return np.outer(np.exp(-0.5 * (d1 * d1)), np.exp(-0.5 * (d2 * d2))).ravel()

    def noise(self):
        """Eq. 3, first three lines: N_t in grid units."""
        r0, r1 = self.rng.uniform_pm1(), self.rng.uniform_pm1()
        s = self.sigma
        b0 = (1.0 - s) * self.noise_buf[0] + s * r0
        b1 = (1.0 - s) * self.noise_buf[1] + s * r1
        norm = math.sqrt(b0 * b0 + b1 * b1)
        if norm > 1.0:
            b0, b1 = b0 / norm, b1 / norm
        self.noise_buf = (b0, b1)
        return b0 * self.noise_max, b1 * self.noise_max

    def step(self, shoulder, elbow, gaze_pan, gaze_tilt, reward, trial_start, ability, learning=True):
        """One learner cycle (docs/design.md "Inside one learner step"). Returns
        (ep_shoulder, ep_elbow, ep_desired_shoulder, ep_desired_elbow, value, surprise), rad."""
        # 1. inputs x_t on the arm and gaze maps
        j = (self.to_grid(0, shoulder), self.to_grid(1, elbow))
        gz = (self.to_grid(2, gaze_pan), self.to_grid(3, gaze_tilt))
        x = np.concatenate([self.code(*j), self.code(*gz)])
        x[x < self.cutoff] = 0.0
        x = x.astype(self.dtype)
        x_arm = x[:UNITS]
        if trial_start and learning:
            self.E[:] = 0.0
            self.ec[:] = 0.0
        # 2. value, 3. surprise (eq. 4)
        v = float(self.wc @ x_arm)
        if trial_start:
            s = 0.0
        elif reward >= 1.0:
            s = reward - self.prev_value
        else:
            s = (reward + self.gamma * v) - self.prev_value
        # 4. weights += eta s e_{t-1} (eqs. 5, 6)
        if learning:
            coef = self.eta * s
            self.wc += coef * self.ec
            self.W += self.dtype(coef) * self.E
        # 5. actor output, EP_d read out, noise (eq. 3), EP_n clamped to the ranges
        a = np.maximum(np.tanh(x @ self.W), 0.0).astype(np.float64)
        total = a.sum()
        if total > 0.0:
            ep_d = tuple(float(g) for g in a @ self.pref / total)
            ep_d_rad = (self.from_grid(0, ep_d[0]), self.from_grid(1, ep_d[1]))
        else:
            ep_d, ep_d_rad = j, (shoulder, elbow)
        n = self.noise()
        ep_n = [ability * (ep_d[i] - j[i]) + (1.0 - ability) * n[i] + j[i] for i in range(2)]
        ep_n = [min(max(g, 0.0), SIDE - 1.0) for g in ep_n]
        # 6. eligibility traces (eq. 5 critic, eq. 6 actor with the pseudo-activation of
        #    EP_n), when learning: with learning off weights and traces stay frozen
        if learning:
            a_ep = self.code(*ep_n)
            c = (a_ep - a) if s >= 0.0 else (a_ep * a)
            e_d = self.decay_actor * self.E
            new = np.outer(x, c.astype(self.dtype))
            self.E = np.where(np.abs(e_d) >= np.abs(new), e_d, new)
            self.ec = np.maximum(self.decay * self.ec, x_arm)
        # 7. outputs
        self.prev_value = v
        return (self.from_grid(0, ep_n[0]), self.from_grid(1, ep_n[1]), ep_d_rad[0], ep_d_rad[1], v, s)


# ---------------------------------------------------------------------------------------
# The plant through fmpy
# ---------------------------------------------------------------------------------------
class Plant:
    """ArmPlant.fmu (or any FMU with its contract) as an fmpy FMU2Slave."""

    OUT_REAL = ["shoulder", "elbow", "gaze_pan", "gaze_tilt", "reward"]
    OUT_BOOL = ["handle_contact", "cup_contact"]

    def __init__(self, path, kp=800.0, kd=40.0):
        self.md = read_model_description(path)
        self.dir = extract(path)
        self.fmu = instantiate_fmu(self.dir, self.md, fmi_type="CoSimulation")
        vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.vr_ep = [vr["ep_shoulder"], vr["ep_elbow"]]
        self.vr_out = [vr[n] for n in self.OUT_REAL]
        self.vr_bool = [vr[n] for n in self.OUT_BOOL]
        self.vr_start = [vr["shoulder_start"], vr["elbow_start"]]
        self.vr_gains = [vr["kp"], vr["kd"]]
        self.gains = [kp, kd]
        self.initialized = False
        self.out = None  # [shoulder, elbow, gaze_pan, gaze_tilt, reward]
        self.handle = self.cup = False

    def read(self):
        self.out = self.fmu.getReal(self.vr_out)
        self.handle, self.cup = self.fmu.getBoolean(self.vr_bool)

    def start(self, shoulder, elbow):
        """Reset and initialize at a posture; False if it touches the cup or the handle."""
        if self.initialized:
            self.fmu.reset()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.setReal(self.vr_gains, self.gains)
        self.fmu.setReal(self.vr_start, [shoulder, elbow])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.initialized = True
        self.read()
        return not self.cup and not self.handle and self.out[4] < 0.5

    def step(self, t, ep_shoulder, ep_elbow):
        self.fmu.setReal(self.vr_ep, [ep_shoulder, ep_elbow])
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
        self.read()

    def close(self):
        try:
            if self.initialized:
                self.fmu.terminate()
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


# ---------------------------------------------------------------------------------------
# The training protocol
# ---------------------------------------------------------------------------------------
TRACE_HEADER = ["cycle", "trial", "ability", "reward", "handle_contact", "cup_contact", "ep_shoulder",
                "ep_elbow", "shoulder", "elbow", "ep_desired_shoulder", "ep_desired_elbow", "value", "surprise"]
TRIALS_HEADER = ["trial", "start_shoulder", "start_elbow", "cycles", "reached", "cup_hit"]


def train(fmu_path, cycles, seed=1, trace=None, trials_out=None, dtype=np.float32,
          ability=(0.1, 0.9), timeout=TIMEOUT):
    plant = Plant(fmu_path)
    learner = DenseReachLearner(seed=seed % (2**31 - 1), dtype=dtype)
    master = ChaCha8(seed)
    s_range, e_range = learner.ranges[0], learner.ranges[1]
    a0, a1 = ability
    done = trials = contacts = invalid = 0
    t_learner = t_plant = 0.0
    clock = time.perf_counter
    t0 = clock()
    try:
        while done < cycles:
            u, w = master.random(), master.random()
            s0 = s_range[0] + u * (s_range[1] - s_range[0])
            e0 = e_range[0] + w * (e_range[1] - e_range[0])
            if not plant.start(s0, e0):
                invalid += 1
                continue
            trials += 1
            k, reached, cup_hit = 0, False, False
            while True:
                if not reached and (k >= timeout or done >= cycles):
                    break
                ab = a0 + (a1 - a0) * done / cycles
                sh, el, pan, tilt, r = plant.out
                tl = clock()
                out = learner.step(sh, el, pan, tilt, r, k == 0, ab, True)
                tp = clock()
                t_learner += tp - tl
                if reached:
                    break
                plant.step(k * DT, out[0], out[1])
                t_plant += clock() - tp
                k += 1
                done += 1
                if trace is not None:
                    o = plant.out
                    trace.writerow([done, trials, repr(ab), repr(o[4]), int(plant.handle), int(plant.cup),
                                    repr(out[0]), repr(out[1]), repr(o[0]), repr(o[1]), repr(out[2]),
                                    repr(out[3]), repr(out[4]), repr(out[5])])
                if plant.out[4] > 0.5:
                    reached = True
                elif plant.cup:
                    cup_hit = True
            contacts += reached
            if trials_out is not None:
                trials_out.writerow([trials, repr(math.degrees(s0)), repr(math.degrees(e0)), k, int(reached),
                                     int(cup_hit)])
        wall = clock() - t0
    finally:
        plant.close()
    return {
        "cycles": done,
        "reference_us": wall * 1e6 / max(done, 1),
        "learner_us": t_learner * 1e6 / max(done + contacts, 1),  # per learner step (rewarded trials take one more)
        "plant_us": t_plant * 1e6 / max(done, 1),
        "trials": trials,
        "contacts": contacts,
        "invalid_draws": invalid,
        "dtype": np.dtype(dtype).name,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "fmpy": fmpy.__version__,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", required=True, help="the plant FMU (ArmPlant.fmu)")
    ap.add_argument("--cycles", type=int, required=True, help="training cycles of 0.01 s")
    ap.add_argument("--seed", type=int, default=1, help="master RNG and learner noise seed (as `reach train --seed`)")
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
    ap.add_argument("--trace", metavar="FILE.csv", help="write one row per training cycle")
    ap.add_argument("--trials", metavar="FILE.csv", help="write one row per trial (the columns of reach's trials.csv)")
    ap.add_argument("--dtype", choices=["float32", "float64"], default="float32", help="actor weights and traces")
    args = ap.parse_args(argv)
    if args.cycles < 1:
        ap.error("--cycles must be at least 1")
    files = []
    try:
        trace = trials = None
        if args.trace:
            f = open(args.trace, "w", newline="")
            files.append(f)
            trace = csv.writer(f)
            trace.writerow(TRACE_HEADER)
        if args.trials:
            f = open(args.trials, "w", newline="")
            files.append(f)
            trials = csv.writer(f)
            trials.writerow(TRIALS_HEADER)
        res = train(args.fmu, args.cycles, args.seed, trace, trials, np.dtype(args.dtype).type)
    finally:
        for f in files:
            f.close()
    if args.json:
        print(json.dumps(res))
    else:
        other = res["reference_us"] - res["learner_us"] - res["plant_us"]
        print(f"NumPy dense reference loop ({res['dtype']} actor), {res['cycles']} cycles, {res['trials']} trials, "
              f"{res['contacts']} contacts")
        print(f"  {'per cycle (wall)':<28}{res['reference_us']:>10.1f} us")
        print(f"  {'learner step (NumPy)':<28}{res['learner_us']:>10.1f} us")
        print(f"  {'plant set+doStep+get (fmpy)':<28}{res['plant_us']:>10.1f} us")
        print(f"  {'rest (resets, master, I/O)':<28}{other:>10.1f} us")
        print(f"  Python {res['python']}, NumPy {res['numpy']}, fmpy {res['fmpy']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
