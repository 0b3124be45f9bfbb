"""Property-based fuzzing of both environments (issue 23) with hypothesis, in a seeded and
bounded budget (derandomize: the same examples on every run, about a minute in all).

Each example makes an env with random constructor arguments (every disturbance drawn from its
whole range, its limits included, or an invalid value), resets it with random options (valid
or not) and steps it with random actions: valid ones, finite ones far outside the box, NaN,
inf, wrong shapes and dtypes. The properties: every refusal is a ValueError or TypeError with
a message; every observation is finite and inside observation_space; every reward is finite;
every info has the keys a nominal step's has.

Gymnasium's PassiveEnvChecker is off here (disable_env_checker): when the first step of an
env raises, the checker (gymnasium 1.x, env_data_reuse_passive_checker) keeps None as the
previous step's data and every later step fails in it with "cannot unpack non-iterable
NoneType object" until the next reset: its behaviour, not the environment's.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import bentknee_gym  # noqa: E402,F401

V0, CONT = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"
N_ACT = {V0: 5, CONT: 2}
STEPS = {V0: 6, CONT: 40}  # walking steps / control steps per example
EXAMPLES = {V0: 500, CONT: 300}
FUZZ = settings(derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
COUNT = {"examples": 0, "steps": 0, "refused_actions": 0, "refused_kwargs": 0,
         "refused_options": 0, "falls": 0}


MSGS = set()


def _in(lo, hi):
    """A number in [lo, hi] with the limits themselves drawn often."""
    return st.one_of(st.sampled_from([lo, hi]), st.floats(lo, hi, allow_nan=False))


DISTURBANCES = st.fixed_dictionaries({}, optional={
    "push_rate": _in(0.0, 1000.0),
    "push_impulse": _in(0.0, 100.0),
    "ground_height": _in(0.0, 0.5),
    "mass_fraction": _in(0.0, 0.999),
    "length_fraction": _in(0.0, 0.999),
    "reset_noise_scale": _in(0.0, 0.5),
})
BAD_KWARGS = st.sampled_from([
    {"push_rate": -1.0}, {"push_rate": math.inf}, {"push_impulse": math.nan},
    {"ground_height": 0.6}, {"mass_fraction": 1.0}, {"length_fraction": -0.1},
    {"reset_noise_scale": "x"}, {"max_sim_time": 0.0}, {"method": "euler"}, {"tol": 1.0},
    {"dt": -1e-3}, {"render_mode": "ascii"}, {"no_such_argument": 1},
])
OPTIONS = st.one_of(
    st.none(),
    st.fixed_dictionaries({"alpha": _in(0.0, 30.0)}),
    st.fixed_dictionaries({"state": st.lists(st.floats(-0.5, 0.5), min_size=6, max_size=6)}),
)
BAD_OPTIONS = st.sampled_from([
    {"alpha": -1.0}, {"alpha": math.nan}, {"alpha": "ten"}, {"state": [0.0] * 5},
    {"state": [math.nan] * 6}, {"state": "abc"}, {"gait": [1.0]}, [1, 2], "state",
])


def actions(n):
    ok = st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n).map(
        lambda v: np.array(v, dtype=np.float32))
    far = st.lists(st.floats(-1e30, 1e30), min_size=n, max_size=n).map(np.array)
    bad = st.one_of(
        st.lists(st.sampled_from([math.nan, math.inf, -math.inf]), min_size=n, max_size=n
                 ).map(np.array),
        st.integers(0, 7).filter(lambda m: m != n).map(lambda m: np.zeros(m)),
        st.just(np.zeros((n, 1))), st.just(np.array(["a"] * n)),
        st.just(np.array([None] * n, dtype=object)), st.just("forward"), st.just(None),
    )
    # one_of flattens nested one_ofs (bad's seven would outweigh the rest): choose the kind
    # first, 3 in 5 valid, 1 in 5 far outside the box, 1 in 5 invalid
    return st.sampled_from([ok, ok, ok, far, bad]).flatmap(lambda s: s)


def refusal(e: BaseException) -> None:
    assert isinstance(e, (ValueError, TypeError)), f"{type(e).__name__}: {e}"
    assert str(e).strip(), f"{type(e).__name__} without a message"


def check_obs(env, obs):
    assert np.all(np.isfinite(obs)), obs
    assert env.observation_space.contains(obs), obs


@pytest.fixture(scope="module")
def info_keys():
    out = {}
    for env_id in (V0, CONT):
        env = gym.make(env_id)
        _, reset_info = env.reset(seed=0)
        _, _, _, _, info = env.step(env.action_space.sample() * 0)
        out[env_id] = (set(reset_info), set(info))
        env.close()
    return out


def fuzz(env_id, info_keys, data):
    COUNT["examples"] += 1
    kwargs = data.draw(st.sampled_from([DISTURBANCES] * 4 + [BAD_KWARGS]).flatmap(lambda s: s))
    try:
        env = gym.make(env_id, disable_env_checker=True, **kwargs)
    except Exception as e:  # noqa: BLE001 (the property: only these, with a message)
        refusal(e)
        COUNT["refused_kwargs"] += 1
        return
    try:
        options = data.draw(st.sampled_from([OPTIONS] * 9 + [BAD_OPTIONS]).flatmap(lambda s: s))
        try:
            obs, info = env.reset(seed=data.draw(st.integers(0, 2**31 - 1)), options=options)
        except Exception as e:  # noqa: BLE001
            refusal(e)
            COUNT["refused_options"] += 1
            obs, info = env.reset(seed=0)
        check_obs(env, obs)
        assert set(info) == info_keys[env_id][0]
        for _ in range(STEPS[env_id]):
            action = data.draw(actions(N_ACT[env_id]))
            try:
                obs, reward, terminated, truncated, info = env.step(action)
            except Exception as e:  # noqa: BLE001
                refusal(e)
                COUNT["refused_actions"] += 1
                MSGS.add(str(e).split(":")[0][:40])
                continue
            COUNT["steps"] += 1
            check_obs(env, obs)
            assert isinstance(reward, float) and math.isfinite(reward), reward
            assert set(info) == info_keys[env_id][1], set(info) ^ info_keys[env_id][1]
            if terminated or truncated:
                COUNT["falls"] += bool(terminated)
                obs, info = env.reset()
                check_obs(env, obs)
    finally:
        env.close()


@pytest.mark.filterwarnings("ignore:.*render_mode:UserWarning")  # the bad render_mode case
@settings(FUZZ, max_examples=EXAMPLES[V0])
@given(data=st.data())
def test_fuzz_v0(info_keys, data):
    fuzz(V0, info_keys, data)


@pytest.mark.filterwarnings("ignore:.*render_mode:UserWarning")
@settings(FUZZ, max_examples=EXAMPLES[CONT])
@given(data=st.data())
def test_fuzz_continuous(info_keys, data):
    fuzz(CONT, info_keys, data)


def test_fuzz_report(capsys):
    """What the two fuzz tests ran (run with -s to see it; -p no:randomly keeps the order)."""
    with capsys.disabled():
        print(f"\nfuzz: {COUNT}")
        print(f"refusals: {sorted(MSGS)}")
