"""The Gymnasium environments: API conformance (both checkers, no warnings), vector envs,
pickling, seeding, observation bounds under disturbances, validation, and that the baseline
action reproduces the simulator's gait."""

from __future__ import annotations

import math
import os
import pickle
import subprocess
import sys
import warnings

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import bentknee_gym  # noqa: F401  (registers the environments)
from bentknee_gym import FALL_NAMES, AnkleTorque, Walker, WalkerParams, find_gait
from bentknee_gym.envs import BentKneeWalkerContinuousEnv
from bentknee_gym.envs._config import ActionMap
from bentknee_gym.simulator import HS_OFF_N

V0, CONT = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"
IDS = (V0, CONT)
FALLS = set(FALL_NAMES) | {"out_of_bounds"}
ALL_DISTURBANCES = dict(push_rate=2.0, push_impulse=1.0, ground_height=0.01, mass_fraction=0.1,
                        length_fraction=0.1)


def _strict(fn, *args, **kwargs):
    """Run fn with every warning (gymnasium's logger.warn included) an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return fn(*args, **kwargs)


def _finite_info(info: dict) -> bool:
    return all(not (isinstance(v, float) and math.isnan(v)) for v in info.values())


# Registration -----------------------------------------------------------------------------
def test_registered_on_import():
    for env_id in IDS:
        assert env_id in gym.registry
        env = gym.make(env_id)
        assert env.unwrapped.spec.id == env_id
        env.close()


def test_make_with_module_prefix_without_import():
    code = ("import gymnasium as gym, sys\n"
            "assert 'bentknee_gym' not in sys.modules\n"
            "e = gym.make('bentknee_gym:BentKneeWalker-v0')\n"
            "e.reset(seed=0)\n"
            "print(type(e.unwrapped).__name__)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "BentKneeWalkerEnv"


def test_walker_fields_are_constructor_arguments():
    env = gym.make(V0, foot_radius=0.2, alpha=8)
    p = env.unwrapped.params
    assert p.foot_radius == 0.2 and p.alpha == 8.0
    assert p == WalkerParams(foot_radius=0.2, alpha=8)
    env = BentKneeWalkerContinuousEnv(params=WalkerParams(hip_mass=1.0), gamma3=0.2)
    assert env.params == WalkerParams(hip_mass=1.0, gamma3=0.2)


# Checkers ---------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kwargs", [{}, ALL_DISTURBANCES], ids=["plain", "disturbed"])
def test_gymnasium_check_env_without_warnings(env_id, kwargs):
    from gymnasium.utils.env_checker import check_env
    env = gym.make(env_id, **kwargs)
    _strict(check_env, env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env_without_warnings(env_id):
    from stable_baselines3.common.env_checker import check_env
    env = gym.make(env_id, **ALL_DISTURBANCES)
    _strict(check_env, env.unwrapped, warn=True)
    env.close()


# Vector envs ------------------------------------------------------------------------------
def _run_gym_vector(venv, n_steps: int) -> None:
    venv.action_space.seed(0)
    obs, _ = venv.reset(seed=0)
    for _ in range(n_steps):
        obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
        assert venv.single_observation_space.contains(obs[0])
        assert np.all(np.isfinite(rew))
    venv.close()


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_vector_envs_run_1000_steps(env_id, mode):
    _run_gym_vector(gym.make_vec(env_id, num_envs=2, vectorization_mode=mode), 1000)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kind", ["dummy", "subproc"])
def test_sb3_vector_envs_run_1000_steps(env_id, kind):
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv
    if kind == "dummy":
        cls, kw = DummyVecEnv, {}
    else:
        # SB3's default start method (forkserver) re-imports torch in every worker (~10 s);
        # one env checks that path, the other forks.
        cls, kw = SubprocVecEnv, ({} if env_id == V0 else {"start_method": "fork"})
    # A subprocess has not imported bentknee_gym: the module-prefixed id registers it there.
    venv = make_vec_env(f"bentknee_gym:{env_id}", n_envs=2, seed=0, vec_env_cls=cls,
                        vec_env_kwargs=kw)
    venv.reset()
    for _ in range(1000):
        actions = np.stack([venv.action_space.sample() for _ in range(2)])
        obs, rew, done, info = venv.step(actions)
        assert np.all(np.isfinite(obs)) and np.all(np.isfinite(rew))
    venv.close()


# Pickling and seeding ---------------------------------------------------------------------
def _episode(env, seed: int, n: int, action_seed: int = 1):
    env.action_space.seed(action_seed)
    obs, info = env.reset(seed=seed)
    rows = [(obs, 0.0, False, False, info)]
    for _ in range(n):
        out = env.step(env.action_space.sample())
        rows.append(out)
        if out[2] or out[3]:
            obs, info = env.reset()
            rows.append((obs, 0.0, False, False, info))
    return rows


def _same(a, b) -> bool:
    if len(a) != len(b):
        return False
    for (o1, r1, t1, u1, i1), (o2, r2, t2, u2, i2) in zip(a, b):
        if not (np.array_equal(o1, o2) and r1 == r2 and t1 == t2 and u1 == u2
                and i1.keys() == i2.keys() and all(i1[k] == i2[k] for k in i1)):
            return False
    return True


@pytest.mark.parametrize("env_id,n", [(V0, 60), (CONT, 600)])
def test_same_seed_gives_bit_identical_episodes_with_disturbances(env_id, n):
    a = _episode(gym.make(env_id, **ALL_DISTURBANCES), 7, n)
    b = _episode(gym.make(env_id, **ALL_DISTURBANCES), 7, n)
    c = _episode(gym.make(env_id, **ALL_DISTURBANCES), 8, n)
    assert _same(a, b)
    assert not _same(a, c)


@pytest.mark.parametrize("env_id,n", [(V0, 10), (CONT, 200)])
def test_env_pickles_and_resumes_identically(env_id, n):
    env = gym.make(env_id, render_mode="rgb_array", **ALL_DISTURBANCES).unwrapped
    env.reset(seed=3)
    env.action_space.seed(0)
    for _ in range(3):
        env.step(env.action_space.sample())
    env.render()  # a live pygame surface must not stop pickling
    clone = pickle.loads(pickle.dumps(env))
    actions = [env.action_space.sample() for _ in range(n)]
    for a in actions:
        o1, r1, t1, u1, _ = env.step(a)
        o2, r2, t2, u2, _ = clone.step(a)
        assert np.array_equal(o1, o2) and r1 == r2 and t1 == t2
        if t1 or u1:
            break
    assert clone.render().shape == (400, 600, 3)


@pytest.mark.parametrize("env_id", IDS)
def test_wrapped_env_pickles(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    clone = pickle.loads(pickle.dumps(env))
    a = env.unwrapped.baseline_action()
    assert np.array_equal(env.step(a)[0], clone.step(a)[0])


# Observations stay in their space ---------------------------------------------------------
_common = dict(
    push_rate=st.floats(0.0, 5.0), push_impulse=st.floats(0.0, 3.0),
    ground_height=st.floats(0.0, 0.03), mass_fraction=st.floats(0.0, 0.3),
    length_fraction=st.floats(0.0, 0.3), reset_noise_scale=st.floats(0.0, 0.1),
    rate_limit=st.sampled_from([10.0, 50.0]), method=st.sampled_from(["dopri5", "rk4"]),
    forward_reward_weight=st.floats(0.0, 2.0), energy_cost_weight=st.floats(0.0, 2.0),
    fall_penalty=st.floats(0.0, 5.0),
    # Walkers from a small set, so that the gait cache makes these cheap.
    walker=st.sampled_from([{}, {"foot_radius": 0.1}, {"alpha": 8.0, "k": 7.0},
                            {"knees": "locked", "alpha": 0.0, "k": 0.0, "slope": 1.0}]),
)


def _kwargs(d: dict) -> dict:
    d = dict(d)
    d.update(d.pop("walker"))
    return d


def _check_random_walk(env, n_steps: int, seed: int) -> None:
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    space = env.observation_space
    assert space.contains(obs)
    for _ in range(n_steps):
        # Actions beyond [-1, 1] too: they are clipped.
        a = (env.action_space.sample() * 1.2).astype(np.float32)
        obs, rew, term, trunc, info = env.step(a)
        assert obs.dtype == np.float32 and space.contains(obs), obs
        assert math.isfinite(rew) and _finite_info(info)
        assert isinstance(term, bool) and isinstance(trunc, bool)
        if term:
            assert info["fall"] in FALLS
        if term or trunc:
            obs, info = env.reset()
            assert space.contains(obs)


@settings(max_examples=5, deadline=None, suppress_health_check=list(HealthCheck))
@given(kw=st.fixed_dictionaries(dict(
    _common, k_range=st.sampled_from([(0.0, 16.0), (-5.0, 30.0)]),
    kick_torque_range=st.sampled_from([(-10.0, 10.0), (0.0, 20.0)]),
    kick_duration_range=st.sampled_from([(0.0, 0.4), (0.0, 2.0)]))),
       seed=st.integers(0, 2 ** 31 - 1))
def test_v0_observations_stay_in_space(kw, seed):
    _check_random_walk(gym.make(V0, **_kwargs(kw)), 1000, seed)


@settings(max_examples=5, deadline=None, suppress_health_check=list(HealthCheck))
@given(kw=st.fixed_dictionaries(dict(_common, control_dt=st.sampled_from([0.005, 0.01, 0.05]),
                                     ankle_torque_range=st.sampled_from([(-10.0, 10.0),
                                                                         (-30.0, 30.0)]))),
       seed=st.integers(0, 2 ** 31 - 1))
def test_continuous_observations_stay_in_space(kw, seed):
    _check_random_walk(gym.make(CONT, **_kwargs(kw)), 1000, seed)


@pytest.mark.parametrize("env_id", IDS)
def test_numerical_failure_ends_as_a_fall_without_nan(env_id):
    env = gym.make(env_id).unwrapped
    obs0, _ = env.reset(seed=0)
    env._hs[3] = math.nan  # what a blown-up integration leaves behind
    obs, rew, term, trunc, info = env.step(env.baseline_action())
    assert term and not trunc and info["fall"] == "numerical"
    assert env.observation_space.contains(obs) and np.all(np.isfinite(obs))
    assert math.isfinite(rew) and _finite_info(info)


@pytest.mark.parametrize("env_id,rate_limit,action", [
    (V0, 2.0, [0.0, 0.0, 0.5, -0.5, 0.5]),  # a kick speeds up the next post-impact state
    (CONT, 3.0, [0.0, 0.0]),                 # the gait's swing shank turns faster than that
])
def test_state_beyond_the_bounds_ends_the_episode(env_id, rate_limit, action):
    env = gym.make(env_id, rate_limit=rate_limit).unwrapped
    env.reset(seed=0)
    for _ in range(400):
        obs, rew, term, trunc, info = env.step(np.array(action, np.float32))
        assert env.observation_space.contains(obs)
        if term:
            break
    assert term and info["fall"] == "out_of_bounds"
    assert np.max(np.abs(obs[3:6])) == np.float32(rate_limit)


def test_start_outside_the_bounds_is_an_error():
    env = gym.make(V0, rate_limit=1.0).unwrapped
    with pytest.raises(ValueError, match="rate_limit"):
        env.reset(seed=0)


# Validation -------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id,kwargs,name", [
    (V0, {"k_range": (5.0, 1.0)}, "k_range"),
    (V0, {"k_range": (0.0, math.nan)}, "k_range"),
    (V0, {"alpha_range": (0.0, 40.0)}, "alpha_range"),
    (V0, {"kick_onset_range": (-0.1, 0.5)}, "kick_onset_range"),
    (V0, {"kick_duration_range": (0.0,)}, "kick_duration_range"),
    (V0, {"max_sim_time": 0.0}, "max_sim_time"),
    (V0, {"reset_noise_scale": -0.1}, "reset_noise_scale"),
    (V0, {"push_rate": -1.0}, "push_rate"),
    (V0, {"push_impulse": math.inf}, "push_impulse"),
    (V0, {"ground_height": -0.01}, "ground_height"),
    (V0, {"mass_fraction": 1.0}, "mass_fraction"),
    (V0, {"length_fraction": -0.1}, "length_fraction"),
    (V0, {"forward_reward_weight": math.nan}, "forward_reward_weight"),
    (V0, {"energy_cost_weight": "1"}, "energy_cost_weight"),
    (V0, {"method": "euler"}, "method"),
    (V0, {"tol": 0.0}, "tol"),
    (V0, {"render_mode": "ascii"}, "render_mode"),
    (V0, {"foot_radius": -0.1}, "foot_radius"),
    (V0, {"alpha": 45.0}, "alpha"),
    (CONT, {"control_dt": 0.0}, "control_dt"),
    (CONT, {"ankle_torque_range": (3.0, 3.0)}, "ankle_torque_range"),
    (CONT, {"rate_limit": -1.0}, "rate_limit"),
    (CONT, {"thigh_length": 0.0}, "thigh_length"),
])
# gym.make itself warns of an unknown render_mode before the env refuses it: expected here
@pytest.mark.filterwarnings("ignore:.*render_mode='ascii'.*:UserWarning")
def test_bad_constructor_values_name_the_argument(env_id, kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id, bad", [(V0, "thigh_lenght"), (CONT, "thigh_lenght"),
                                         (CONT, "alpha_range"), (CONT, "kick_torque_range"),
                                         (V0, "control_dt"), (V0, "ankle_torque_range")])
def test_unknown_argument_is_a_type_error_naming_it(env_id, bad):
    # The other environment's own arguments are unknown here too: nothing is swallowed.
    with pytest.raises(TypeError, match=f"unknown argument.s. {bad}:") as e:
        gym.make(env_id, **{bad: (0.0, 1.0)})
    assert "\n" not in str(e.value)


def _documented_arguments(cls) -> dict:
    """Parameter -> default (as Python) from the ## Arguments table of an env's docstring."""
    doc = cls.__doc__
    table = doc[doc.index("## Arguments"):doc.index("## Info")]
    out = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 4 or not cells[0].startswith("`"):
            continue
        names = [n.strip(" `") for n in cells[0].split(",")]
        values = [v.strip(" `") for v in cells[2].split(",")] if len(names) > 1 else \
            [cells[2].strip("`")]
        for n, v in zip(names, values):
            out[n] = eval(v)  # the table's literals: numbers, tuples, strings, None
    return out


@pytest.mark.parametrize("cls", [bentknee_gym.envs.BentKneeWalkerEnv,
                                 BentKneeWalkerContinuousEnv])
def test_docstring_tables_list_every_argument_with_its_default(cls):
    """The Arguments table is the constructor: the env's own arguments plus the base's, with
    the defaults the signatures (and so gym.make without arguments) have."""
    import inspect

    from bentknee_gym.envs._base import WalkerEnvBase

    actual = {}
    for c in (WalkerEnvBase, cls):
        for name, par in inspect.signature(c.__init__).parameters.items():
            if par.default is not inspect.Parameter.empty:
                actual[name] = par.default
    assert _documented_arguments(cls) == actual


@pytest.mark.parametrize("env_id", IDS)
def test_controls_of_is_the_envs_own_controls(env_id):
    from agents.evaluation.episodes import controls_of

    env = gym.make(env_id)  # wrapped, as the agents see it
    u = env.unwrapped
    a = np.linspace(-1.2, 1.2, u.action_space.shape[0]).astype(np.float32)
    c = controls_of(env, a)
    assert list(c) == list(u.CONTROLS)
    # Each control is its range's linear image of the clipped action, computed here.
    ranges = [getattr(u, f"{n}_range") for n in
              (("k", "alpha", "kick_torque", "kick_onset", "kick_duration") if env_id == V0
               else ("k", "ankle_torque"))]
    for (lo, hi), x, v in zip(ranges, np.clip(a.astype(np.float64), -1, 1), c.values()):
        assert v == pytest.approx(lo + (x + 1) / 2 * (hi - lo), abs=1e-12)
    with pytest.raises(ValueError, match="shape"):
        u.controls(np.zeros(7))


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_or_inf_action_raises_and_leaves_the_env_usable(env_id, bad):
    env = gym.make(env_id).unwrapped
    ref = gym.make(env_id).unwrapped
    env.reset(seed=0)
    ref.reset(seed=0)
    a = env.baseline_action().copy()
    a[-1] = bad
    with pytest.raises(ValueError, match="finite"):
        env.step(a)
    o1 = env.step(env.baseline_action())[0]
    o2 = ref.step(ref.baseline_action())[0]
    assert np.array_equal(o1, o2)


@pytest.mark.parametrize("env_id", IDS)
def test_wrong_action_shape_raises(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(7, np.float32))


@pytest.mark.parametrize("env_id", IDS)
def test_out_of_range_actions_are_clipped(env_id):
    a, b = gym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    a.reset(seed=0)
    b.reset(seed=0)
    n = a.action_space.shape[0]
    big = np.array([3.0, -7.0, 2.0, 1.5, -1.5][:n], dtype=np.float32)
    ra, rb = a.step(big), b.step(np.clip(big, -1, 1))
    assert np.array_equal(ra[0], rb[0]) and ra[1] == rb[1]


def test_reset_options_state_starts_there():
    env = gym.make(V0).unwrapped
    s = [-0.2, -0.1, -0.28, 1.2, -0.6, -1.5]
    obs, _ = env.reset(seed=0, options={"state": s})
    assert np.array_equal(obs[:6], np.float32(s))
    assert obs[6] == np.float32(math.radians(10.0))
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": [0.0, 0.0, math.nan, 0.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="state"):
        env.reset(options={"state": [0.0] * 5})


# The paper's controller -------------------------------------------------------------------
def test_baseline_action_is_exact_and_zero_at_the_defaults():
    env = gym.make(V0).unwrapped
    a = env.baseline_action()
    assert a.dtype == np.float32 and env.action_space.contains(a)
    assert np.array_equal(a, np.zeros(5, np.float32))
    c = env.controls(a)
    assert c["k"] == 8.0 and c["alpha_lock"] == 10.0 and c["kick_torque"] == 0.0
    cont = gym.make(CONT).unwrapped
    assert np.array_equal(cont.baseline_action(), np.zeros(2, np.float32))
    assert cont.controls(cont.baseline_action()) == {"k": 8.0, "ankle_torque": 0.0}


@pytest.mark.filterwarnings("ignore:no gait found")
@pytest.mark.parametrize("kwargs", [dict(k=6.0), dict(alpha=8.0, k=7.0),
                                    dict(k=5.3, alpha=12.7)])
def test_baseline_action_maps_back_exactly_for_other_walkers(kwargs):
    env = gym.make(V0, **kwargs).unwrapped
    c = env.controls(env.baseline_action())
    assert c["k"] == kwargs["k"] and c["alpha_lock"] == kwargs.get("alpha", 10.0)
    assert c["kick_torque"] == 0.0 or c["kick_duration"] == 0.0


def test_walker_without_a_gait_warns_once_and_starts_from_the_guess():
    from bentknee_gym.gait import initial_guess
    kw = dict(k=5.9, alpha=11.0)
    with pytest.warns(RuntimeWarning, match="no gait found"):
        env = gym.make(V0, reset_noise_scale=0.0, **kw).unwrapped
    assert not env.gait_found
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs[:6], np.float32(initial_guess(WalkerParams(**kw))))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym.make(V0, **kw)  # cached: no second search, no second warning


@pytest.mark.filterwarnings("ignore:no gait found")
def test_baseline_action_out_of_range_is_an_error():
    env = gym.make(V0, k=20.0).unwrapped
    with pytest.raises(ValueError, match="k_range"):
        env.baseline_action()


@given(lo=st.floats(-50, 50), width=st.floats(1e-3, 100), u=st.floats(0, 1),
       a=st.floats(-3, 3, width=32))
@settings(max_examples=200, deadline=None)
def test_action_map_is_linear_clipped_and_exact_at_its_anchor(lo, width, u, a):
    hi = lo + width
    v = min(lo + u * width, hi)
    m = ActionMap([(lo, hi)], [v])
    anchor = m.inverse([v])
    assert anchor.dtype == np.float32 and -1.0 <= anchor[0] <= 1.0
    assert m(anchor)[0] == v
    # Everywhere else the linear map, clipped; the anchor moves it by less than float32's
    # resolution of the range.
    lin = lo + (min(1.0, max(-1.0, a)) + 1.0) * 0.5 * (hi - lo)
    got = m(np.array([a], np.float32))[0]
    assert lo <= got <= hi
    assert abs(got - lin) <= 1.2e-7 * width + 1e-12
    if a != anchor[0]:
        assert got == min(hi, lin)
    assert m(np.array([-1.0]))[0] == (v if anchor[0] == -1.0 else lo)


@pytest.mark.parametrize("kwargs,ranges", [
    ({}, {}),
    ({"alpha": 8.0, "k": 7.0}, {"k_range": (0.0, 14.0), "alpha_range": (0.0, 16.0)}),
])
def test_v0_baseline_reproduces_the_gait_speed_to_1e9(kwargs, ranges):
    g = find_gait(WalkerParams(**kwargs))
    assert g.found and g.stable
    env = gym.make(V0, reset_noise_scale=0.0, **kwargs, **ranges).unwrapped
    obs, _ = env.reset(seed=0)
    a = env.baseline_action()
    assert np.array_equal(a, np.zeros(5, np.float32))
    speeds = []
    for _ in range(30):
        obs, rew, term, trunc, info = env.step(a)
        assert not term
        speeds.append(info["speed"])
        if trunc:
            break
    assert len(speeds) >= 30 or trunc
    assert np.max(np.abs(np.array(speeds[2:]) - g.speed)) < 1e-9


def test_v0_baseline_from_noisy_start_converges_to_the_gait(paper_gait):
    env = gym.make(V0, max_sim_time=40.0).unwrapped
    env.reset(seed=123)
    speeds = []
    trunc = False
    while not trunc:
        _, _, term, trunc, info = env.step(env.baseline_action())
        assert not term
        speeds.append(info["speed"])
    assert abs(speeds[0] - paper_gait.speed) > 1e-6  # the noise did perturb it
    assert np.max(np.abs(np.array(speeds[50:]) - paper_gait.speed)) < 1e-9


def test_continuous_baseline_average_speed_matches_the_gait(paper_gait):
    env = gym.make(CONT).unwrapped
    _, info0 = env.reset(seed=0)
    a = env.baseline_action()
    n = 0
    while True:
        _, _, term, trunc, info = env.step(a)
        n += 1
        assert not term
        if trunc:
            break
    assert n == 2000 and info["sim_time"] == pytest.approx(20.0, abs=1e-9)
    v = (info["x_position"] - info0["x_position"]) / info["sim_time"]
    assert v == pytest.approx(paper_gait.speed, rel=0.01)
    assert info["speed"] == pytest.approx(paper_gait.speed, rel=1e-6)


def test_continuous_baseline_integrates_like_the_simulator():
    """Constant controls over 10 ms intervals walk the same steps as one Walker.step each."""
    p = WalkerParams()
    env = gym.make(CONT, reset_noise_scale=0.0).unwrapped
    env.reset(seed=0)
    w = Walker(p, env._gait, method="dopri5", tol=env.tol)
    ref = [w.step() for _ in range(3)]
    lengths = []
    while len(lengths) < 3:
        _, _, _, _, info = env.step(env.baseline_action())
        if info["heel_strike"]:
            lengths.append(info["step_length"])
    np.testing.assert_allclose(lengths, [r.step_length for r in ref], rtol=1e-8)


# Kernels against the simulator ------------------------------------------------------------
@pytest.mark.parametrize("knees", ["free", "locked"])
def test_env_restart_equals_walker_reset(knees, paper_gait):
    """The envs' restart (radians, checked input) is Walker.reset (degrees), whatever hs held."""
    p = WalkerParams(knees=knees, foot_radius=0.1)
    w, env_w = Walker(p, paper_gait.state), Walker(p, paper_gait.state)
    for alpha_deg in (p.alpha, 2.865):
        w.reset(paper_gait.state, alpha_deg)
        env_w.hs[:] = 7.0
        env_w.restart(np.asarray(paper_gait.state), math.radians(alpha_deg))
        assert np.array_equal(env_w.hs, w.hs)


def test_v0_step_equals_walker_step_with_kick_and_pushes(paper_gait):
    env = gym.make(V0, reset_noise_scale=0.0, push_rate=10.0, push_impulse=0.3).unwrapped
    env.reset(seed=5)
    times, imps = env._pushes.upto(5.0)
    t_strike = 0.0
    action = np.array([0.25, -0.1, 0.3, -0.5, -0.2], np.float32)
    c = env.controls(action)
    _, _, term, _, info = env.step(action)
    assert not term and info["pushes"] >= 1
    w = Walker(WalkerParams(), paper_gait.state, method="dopri5", tol=env.tol)
    pushes = [(float(t) - t_strike, float(j)) for t, j in zip(times, imps)
              if t < info["sim_time"]]
    r = w.step(k=c["k"], alpha_lock=c["alpha_lock"],
               ankle=AnkleTorque.pulse(c["kick_torque"], c["kick_onset"], c["kick_duration"]),
               pushes=pushes)
    assert r.fall is None and len(pushes) == info["pushes"]
    assert info["step_length"] == pytest.approx(r.step_length, rel=1e-12)
    np.testing.assert_allclose(env._hs[:6], r.state, rtol=0, atol=1e-12)


# Rewards, info, episode end ---------------------------------------------------------------
def test_v0_reward_terms_and_return_is_distance_times_one_minus_cot():
    env = gym.make(V0, max_sim_time=5.0).unwrapped
    _, info0 = env.reset(seed=0)
    mg = env.params.total_mass * env.params.gravity
    ret, work = 0.0, 0.0
    a = np.array([0.0, 0.0, 0.2, -0.5, -0.5], np.float32)  # a 2 N m kick the gait survives
    while True:
        _, rew, term, trunc, info = env.step(a)
        assert rew == info["reward_forward"] + info["reward_energy"] + info["reward_fall"]
        assert info["reward_energy"] == pytest.approx(
            -(info["hip_work_positive"] + info["ankle_work"]) / mg, rel=1e-12)
        ret += rew
        work += info["hip_work_positive"] + info["ankle_work"]
        if term or trunc:
            break
    assert trunc and not term
    assert work > 0.0
    dist = info["x_position"] - info0["x_position"]
    assert ret == pytest.approx(dist * (1.0 - work / (mg * dist)), rel=1e-9)


V0_INFO = {"step_length", "period", "speed", "input_power", "mechanical_power", "ankle_work",
           "specific_cost", "min_clearance", "x_position", "sim_time", "reward_forward",
           "reward_energy", "reward_fall", "fall", "distance", "hip_work_positive"}


@pytest.mark.parametrize("env_id", IDS)
def test_info_keys_and_fall_reason(env_id):
    env = gym.make(env_id, fall_penalty=2.0).unwrapped
    env.reset(seed=0)
    a = -np.ones(env.action_space.shape, np.float32)  # no hip torque: no gait
    for _ in range(5000):
        _, rew, term, trunc, info = env.step(a)
        assert V0_INFO <= set(info)
        if term:
            break
    assert term and info["fall"] in FALLS
    assert info["reward_fall"] == -2.0 and _finite_info(info)


def test_v0_truncates_at_max_sim_time():
    env = gym.make(V0, max_sim_time=2.0).unwrapped
    env.reset(seed=0)
    n = 0
    while True:
        _, _, term, trunc, info = env.step(env.baseline_action())
        n += 1
        if term or trunc:
            break
    assert trunc and not term and info["sim_time"] >= 2.0 and n == 4


# Disturbances -----------------------------------------------------------------------------
def test_pushes_ground_and_bodies_are_applied():
    env = gym.make(V0, **ALL_DISTURBANCES).unwrapped
    env.reset(seed=1)
    p = env.episode_params
    assert p != env.params
    assert 0.9 * 2.0 <= p.thigh_mass <= 1.1 * 2.0 and 0.36 <= p.shank_length <= 0.44
    pushes, heights, bodies = 0, set(), {p}
    for _ in range(100):
        _, _, term, trunc, info = env.step(env.baseline_action())
        pushes += info["pushes"]
        if info["fall"] is None:
            heights.add(float(env._hs[HS_OFF_N]))
        if term or trunc:
            env.reset()
            bodies.add(env.episode_params)
    assert pushes > 0 and len(heights) > 5 and len(bodies) > 1
    assert max(abs(h) for h in heights) <= 0.01


def test_disturbances_are_off_by_default():
    env = gym.make(V0).unwrapped
    env.reset(seed=1)
    assert env.episode_params is env.params
    for _ in range(5):
        _, _, _, _, info = env.step(env.baseline_action())
        assert info["pushes"] == 0 and env._hs[HS_OFF_N] == 0.0
