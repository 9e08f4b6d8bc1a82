"""The Gymnasium environment of python/reach_gym over the plant FMUs: Gymnasium's own checker, a
random policy on every shipped plant (ArmPlant, ArmPlantAnalytic, the pythonfmu plant, the FMI 3.0
ArmPlant), vector environments (sync and async), seeding, the options (postures, relative and
normalized actions, velocities, `set`), rendering. The bit-for-bit protocol check is
test_gym_parity.py."""

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from conftest import ROOT, fmu_path, fmu3_path
import reach_gym
from reach_gym import FMUError, InvalidPosture, ReachEnv
from reach_gym import ssp
from reach_gym.evaluate import evaluate, grid, inversion_lead


@pytest.fixture(scope="module")
def pyplant(tmp_path_factory):
    from test_crossval_pythonfmu import SRC, build
    return build(SRC, tmp_path_factory.mktemp("pythonfmu-gym"))


@pytest.mark.parametrize("kw", [
    {},
    {"normalize": True},
    {"action": "relative", "observe_velocities": True},
    {"action": "relative", "normalize": True, "observe_velocities": True},
])
def test_check_env_passes(kw):
    env = ReachEnv(render_mode="rgb_array", **kw)
    try:
        check_env(env, skip_render_check=False)
    finally:
        env.close()


def test_registered_ids_make_environments():
    for env_id in ("ReachFMI/ArmReach-v0", "ReachFMI/ArmReachStated-v0", "ReachFMI/ArmReachAnalytic-v0",
                   "ReachFMI/ArmReachFMI3-v0"):
        env = gym.make(env_id)
        obs, info = env.reset(seed=1)
        assert env.observation_space.contains(obs), env_id
        env.close()


def random_episodes(env, n, seed, steps_cap=None):
    """n episodes of uniformly random EPs; returns (episodes, steps, contacts)."""
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    episodes = steps = contacts = 0
    while episodes < n:
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        steps += 1
        assert env.observation_space.contains(obs), f"observation out of its space: {obs}"
        assert r in (0.0, 1.0)
        if term or trunc:
            episodes += 1
            contacts += int(term)
            assert info["time_to_reach_s"] == pytest.approx(info["cycles"] * 0.01)
            if term:
                assert info["handle_contact"] and info["reached"]
            else:
                assert info["cycles"] == env.timeout
            obs, info = env.reset()
    return episodes, steps, contacts


# 100 episodes of a random policy on every shipped plant: no FMU error, observations within
# the documented box. Trials of 300 steps keep the run time of the four plants within seconds.
@pytest.mark.parametrize("plant", ["ArmPlant", "ArmPlantAnalytic", "pythonfmu", "ArmPlant-fmi3"])
def test_random_policy_runs_100_episodes_on_every_shipped_plant(plant, pyplant):
    kw = {"timeout": 300}
    if plant == "ArmPlant":
        kw.update(system="paper", plant=fmu_path("ArmPlant"))
    elif plant == "ArmPlantAnalytic":
        kw.update(system="paper-stated", plant=fmu_path("ArmPlantAnalytic"))
    elif plant == "pythonfmu":
        kw.update(system="paper-stated", plant=pyplant)
    else:
        kw.update(system="paper", plant=fmu3_path("ArmPlant"))
    env = ReachEnv(**kw)
    try:
        if plant == "ArmPlant-fmi3":
            assert env.plant.version == 3
        episodes, steps, contacts = random_episodes(env, 100, seed=3)
        assert episodes == 100 and steps >= 100
    finally:
        env.close()


def test_a_plant_lacking_a_bound_parameter_is_refused_naming_the_stated_system():
    with pytest.raises(FMUError, match="paper-stated"):
        ReachEnv(system="paper", plant=fmu_path("ArmPlantAnalytic"))


def test_a_plant_without_the_contract_is_refused_listing_the_mismatches():
    with pytest.raises(FMUError, match="ep_shoulder: output Real, expected input.*kp: missing"):
        ReachEnv(system=None, plant=fmu_path("ReachLearner"))


def trajectory(env, seed, n=200):
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        out.append(obs)
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs)
    return np.array(out)


def test_seeding_is_deterministic_and_instances_are_independent():
    a, b = ReachEnv(), ReachEnv()
    try:
        ta = trajectory(a, 7)
        # interleaved instances in one process do not disturb each other
        b.reset(seed=99)
        for _ in range(50):
            b.step(b.action_space.sample())
        tb = trajectory(b, 7)
        assert np.array_equal(ta, tb)
        assert not np.array_equal(trajectory(a, 8)[0], ta[0])
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("kind", ["sync", "async"])
def test_vector_environments(kind):
    """Each sub-environment is the registered environment driven by hand: the same
    observations, rewards and ends for the same actions, and after an end (Gymnasium's
    next-step autoreset) one step that is the reset: its observation is that of `reset()`,
    reward 0, neither terminated nor truncated."""
    make = lambda: gym.make("ReachFMI/ArmReach-v0")  # noqa: E731
    cls = gym.vector.SyncVectorEnv if kind == "sync" else gym.vector.AsyncVectorEnv
    venv = cls([make, make])
    singles = [make(), make()]
    try:
        obs, info = venv.reset(seed=[5, 6])
        assert obs.shape == (2, 4)
        for k, seed in enumerate((5, 6)):
            o, _ = singles[k].reset(seed=seed)
            assert np.array_equal(obs[k], o)
        venv.action_space.seed(1)
        ended = [False, False]
        ends, resets = [0, 0], [0, 0]
        for _ in range(650):  # past one timeout: every sub-environment ends at least once
            actions = venv.action_space.sample()
            obs, r, term, trunc, info = venv.step(actions)
            assert obs.shape == (2, 4)
            for k in range(2):
                if ended[k]:
                    o, _ = singles[k].reset()
                    assert np.array_equal(obs[k], o), (k, obs[k], o)
                    assert r[k] == 0.0 and not term[k] and not trunc[k]
                    ended[k] = False
                    resets[k] += 1
                else:
                    o, rk, tk, trk, _ = singles[k].step(actions[k])
                    assert np.array_equal(obs[k], o), (k, obs[k], o)
                    assert (r[k], bool(term[k]), bool(trunc[k])) == (rk, tk, trk)
                    ended[k] = tk or trk
                    ends[k] += ended[k]
        assert min(ends) >= 1 and min(resets) >= 1, (ends, resets)
    finally:
        venv.close()
        for e in singles:
            e.close()


def test_registered_ids_have_the_trial_length_and_step_after_the_end_raises():
    for env_id in ("ReachFMI/ArmReach-v0", "ReachFMI/ArmReachStated-v0", "ReachFMI/ArmReachAnalytic-v0",
                   "ReachFMI/ArmReachFMI3-v0"):
        assert gym.spec(env_id).max_episode_steps == 600, env_id
    env = ReachEnv(timeout=3)
    try:
        env.reset(seed=1)
        steps, done = 0, False
        while not done:
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            steps += 1
            done = term or trunc
        assert steps <= 3
        with pytest.raises(RuntimeError, match=r"the episode ended at step \d+, (terminated|truncated).*call reset\(\)"):
            env.step(env.action_space.sample())
        env.reset()
        env.step(env.action_space.sample())  # a new episode steps again
    finally:
        env.close()


def test_postures_list_skips_invalid_postures_and_options_posture_raises():
    env = ReachEnv(system="paper")
    try:
        # find an invalid posture on the evaluation grid (one that touches the cup)
        bad = None
        for p in grid(env):
            if not env.start(*p):
                bad = p
                break
        assert bad is not None
        good = (math.radians(90), math.radians(90))
        env2 = ReachEnv(system="paper", postures=[bad, bad, good])
        obs, info = env2.reset()
        assert info["invalid_draws"] == 2 and info["posture"] == good
        assert obs[0] == pytest.approx(good[0], abs=1e-6)
        with pytest.raises(IndexError):
            env2.reset()
        env2.close()
        with pytest.raises(InvalidPosture):
            env.reset(options={"posture": bad})
    finally:
        env.close()


def test_relative_and_normalized_actions_map_to_the_documented_eps():
    env = ReachEnv(action="relative")
    try:
        obs, _ = env.reset(options={"posture": (1.0, 0.5)})
        ep = env.eps([0.2, -0.1])
        assert ep == pytest.approx([obs[0] + 0.2, obs[1] - 0.1])
        assert env.eps([-10, -10]) == pytest.approx([0.0, 0.0])  # clipped to the ranges
    finally:
        env.close()
    env = ReachEnv(normalize=True)
    try:
        env.reset(seed=0)
        assert env.eps([-1, -1]) == pytest.approx([0.0, 0.0])
        assert env.eps([1, 1]) == pytest.approx([math.pi, math.radians(160)])
        assert env.action_space.dtype == np.float32 and env.observation_space.dtype == np.float32
    finally:
        env.close()


def test_velocities_option_and_the_paper_observation():
    env = ReachEnv(observe_velocities=True)
    try:
        obs, _ = env.reset(options={"posture": (math.radians(90), math.radians(70))})
        assert obs.shape == (6,)
        for _ in range(5):
            obs, *_ = env.step([2.0, 1.5])
        assert obs[4] > 0 and obs[5] > 0  # both joints move towards the EP
    finally:
        env.close()


def test_set_overrides_the_systems_bindings():
    stiff, soft = ReachEnv(set={"plant.kp": 800.0}), ReachEnv(set=["plant.kp=80"])
    try:
        for e in (stiff, soft):
            e.reset(options={"posture": (math.radians(90), math.radians(90))})
            for _ in range(10):
                obs, *_ = e.step([2.2, math.radians(90)])
        assert stiff._out[0] > soft._out[0] + 0.05  # the stiffer muscles move faster
        assert dict(soft._params)["kp"] == 80.0
        # the default system's bindings are read from its file
        assert dict(stiff._params) .keys() >= ssp.read_system("paper").parameters("plant").keys()
    finally:
        stiff.close()
        soft.close()
    with pytest.raises(ValueError, match="no component"):
        ReachEnv(set={"arm.kp": 1.0})


def test_render_draws_the_top_view():
    env = ReachEnv(render_mode="rgb_array", render_size=128)
    try:
        env.reset(options={"posture": (math.radians(90), math.radians(90))})
        a = env.render()
        env.reset(options={"posture": (math.radians(20), math.radians(30))})
        b = env.render()
        assert a.shape == (128, 128, 3) and a.dtype == np.uint8
        assert (a != b).any()
        assert (a == np.array([150, 105, 70], dtype=np.uint8)).all(axis=2).sum() > 20  # the cup
    finally:
        env.close()


def test_evaluation_of_a_policy_on_the_grid_and_the_lead_measure():
    env = ReachEnv()
    try:
        hold = lambda obs: np.array([obs[0], obs[1]])  # noqa: E731  (stays where it is: never reaches)
        c = evaluate(env, hold, n=2)
        assert len(c["trials"]) == 4 and c["reached"] == 0
        assert c["mean_time_s"] == pytest.approx(6.0)
    finally:
        env.close()
    t = np.arange(100) * 0.01
    ep = list(np.sin(2 * np.pi * t))
    joint = list(np.sin(2 * np.pi * (t - 0.1)))
    assert inversion_lead(ep, joint) == pytest.approx(0.1)


# -- the cup's place per episode (beyond the paper, docs/generalization.md) ---------------------

def run_steps(env, n, ep=(math.radians(90), math.radians(90))):
    rows = []
    for _ in range(n):
        obs, r, term, trunc, info = env.step(list(ep))
        rows.append(obs.copy())
        if term or trunc:
            break
    return np.array(rows)


@pytest.mark.parametrize("fmi", [2, 3])
def test_options_cup_puts_the_cup_there_and_the_gaze_follows_it(fmi):
    """`reset(options={"cup": (x, y)})` sets the plant's cup_x / cup_y at the reset: the episode
    equals, bit for bit, one of an environment whose system binds that place (`set`), the gaze in
    the observation foveates the new place (not the system's), and the next episode without the
    option is back at the system's place. With FMI 2.0 and 3.0."""
    posture = (math.radians(40), math.radians(100))
    here = (-0.06, 0.36)
    # calibration v2.7's world, whose cup is at the plant's default place (0, 0.30) m
    moved = ReachEnv(system="paper-v2", fmi=fmi)
    bound = ReachEnv(system="paper-v2", fmi=fmi, set={"plant.cup_x": here[0], "plant.cup_y": here[1]})
    try:
        obs, info = moved.reset(options={"cup": here, "posture": posture})
        assert info["cup"] == here
        a = run_steps(moved, 60)
        bound.reset(options={"posture": posture})
        b = run_steps(bound, 60)
        assert np.array_equal(a, b), "the same episode as a plant built with the cup there"
        _, info = moved.reset(options={"posture": posture})
        assert info["cup"] == (0.0, 0.3)
        home = run_steps(moved, 60)
        # the gaze: left of the system's (pan > 0 looks left) and higher up the table (tilt above)
        assert a[-1, 2] > home[-1, 2] + 0.1 and a[-1, 3] > home[-1, 3] + 0.02
    finally:
        moved.close()
        bound.close()


def test_cup_region_draws_a_place_per_episode_from_the_seed():
    region = "disc:-0.03,0.345,0.04"
    env = ReachEnv(cup_region=region)
    again = ReachEnv(cup_region=region)
    try:
        places = []
        for k in range(20):
            _, info = env.reset(seed=3 if k == 0 else None)
            places.append(info["cup"])
        r = reach_gym.parse_cup_region(region)
        assert all(r.contains(p) for p in places)
        assert len(set(places)) == 20, "a new place per episode"
        assert [again.reset(seed=3 if k == 0 else None)[1]["cup"] for k in range(20)] == places
        # an option overrides the draw for its episode only
        _, info = env.reset(options={"cup": (0.0, 0.33)})
        assert info["cup"] == (0.0, 0.33)
    finally:
        env.close()
        again.close()
    listed = ReachEnv(cup_region="places:-0.06,0.33;0,0.39")
    try:
        seen = {listed.reset(seed=k)[1]["cup"] for k in range(12)}
        assert seen == {(-0.06, 0.33), (0.0, 0.39)}
    finally:
        listed.close()
    cups = ReachEnv(cups=[(0.0, 0.33), (-0.03, 0.36)])
    try:
        assert [cups.reset()[1]["cup"] for _ in range(2)] == [(0.0, 0.33), (-0.03, 0.36)]
        with pytest.raises(IndexError, match="cups list is exhausted"):
            cups.reset()
    finally:
        cups.close()


@pytest.mark.parametrize("region,why", [
    ("circle:0,0.3,0.1", "unknown kind"),
    ("disc:0,0.3", "a disc is X,Y,R"),
    ("disc:0,0.3,-1", "radius must be positive"),
    ("places:0,x", "'x' is not a number"),
    ("places:3,0.3", "off the table"),
    ("rect:0.1,0.3,0,0.4", "X0 < X1"),
])
def test_bad_cup_regions_and_places_are_refused_naming_the_fault(region, why):
    with pytest.raises(ValueError, match=why):
        ReachEnv(cup_region=region)


def test_a_bad_cup_option_is_refused():
    env = ReachEnv()
    try:
        for bad, why in [((float("nan"), 0.3), "not finite"), ((0.0, 5.0), "off the table"), ("x", "not a place")]:
            with pytest.raises(ValueError, match=why):
                env.reset(options={"cup": bad})
    finally:
        env.close()
