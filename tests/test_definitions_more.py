"""Tests written from definitions that no other test exercised (issue 25): the benchmark's
speed (a fall charged as standing still for the rest of the 20 s), the front of stable
constant-action gaits (built here, not read from agents/best_fixed.json), the randomised
body's inertias, the continuous env's time-since-strike observation, the push process's rate,
and the loader's normalisation. Each was a planted one-line slip that the whole suite let
through, or caught only by chance (scripts/mutation_test.py names them)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import bentknee_gym  # noqa: F401

ROOT = Path(__file__).resolve().parents[1]
V0, CONT = "BentKneeWalker-v0", "BentKneeWalkerContinuous-v0"


class _Constant:
    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, obs, deterministic=True):
        return self.action, None


def test_a_fall_is_charged_as_standing_still_for_the_rest_of_the_episode():
    """docs/benchmark.md: speed = distance / 20 s whatever the time walked. A constant
    action of full kick with no hip gain falls within a few steps: its speed is the distance
    it made over 20 s, not over the time it walked."""
    from agents.evaluation.conditions import nominal
    from agents.evaluation.episodes import evaluate, run_episode

    env = gym.make(V0)
    falls = _Constant([-1.0, 1.0, 1.0, -1.0, 1.0])
    ep = run_episode(env, falls, seed=1000)
    assert ep["fell"] and 0.0 < ep["sim_time"] < 10.0, ep
    # the same episode by hand: the hip's advance from the reset to the fall
    _, info = env.reset(seed=1000)
    x0, done = info["x_position"], False
    while not done:
        _, _, term, trunc, info = env.step(falls.action)
        done = term or trunc
    assert term and info["sim_time"] == ep["sim_time"]
    assert ep["speed"] == pytest.approx((info["x_position"] - x0) / 20.0, rel=1e-12)
    assert ep["speed"] < 0.5 * ep["distance"] / ep["sim_time"]  # the charge is not small
    s = evaluate(falls, nominal(), 3, 1000)["summary"]
    assert s["success_rate"] == 0.0 and s["speed_mean"] < 0.1


def test_the_front_keeps_only_stable_gaits_and_is_their_upper_envelope():
    """The front built by agents.controllers.frontier.stable_front from solved gaits: the
    unstable ceiling gait (faster than every stable one) is left out, every front gait is
    stable as simulated (a small deviation from its fixed point does not grow over 30 steps,
    where the ceiling's grows more than a hundredfold or falls), and no stable gait is faster
    than the front at its cost of transport by more than the thinning."""
    from agents.controllers.frontier import GaitOracle, stable_front
    from agents.evaluation.front import front_speed

    fixed = json.loads((ROOT / "agents" / "best_fixed.json").read_text())
    oracle = GaitOracle()
    picks = fixed["front"][::8] + [fixed["own_gait"], fixed["ceiling"]]
    points = [oracle.solve(e["action"], np.array(e["state"])) for e in picks]
    assert all(p is not None for p in points)
    ceiling = points[-1]
    front = stable_front(points)
    assert all(f is not ceiling for f in front) and len(front) >= 3

    def growth(p, settle=10, steps=40):
        """The deviation's growth from step `settle` (past the transient of a non-normal
        map) to step `steps`, from a 1e-6 start off the fixed point."""
        env = gym.make(V0, reset_noise_scale=0.0)
        x = np.array(p.gait.state, dtype=np.float64)
        env.reset(seed=0, options={"state": x + 1e-6, "alpha": p.controls["alpha_lock"]})
        dev = []
        for _ in range(steps):
            obs, _, term, _, _ = env.step(p.action.astype(np.float32))
            if term:
                return math.inf
            dev.append(float(np.max(np.abs(obs[:6] - x))))
        return dev[-1] / dev[settle - 1]

    assert growth(ceiling) > 100.0  # the check can tell
    for p in front:
        assert p.gait.floquet_max < 1.0 and growth(p) < 2.0, p.controls
    for q in points:
        if q.gait.floquet_max < 1.0 and q.cost_of_transport > 0:
            ref = front_speed([{"speed": f.speed, "cost_of_transport": f.cost_of_transport}
                               for f in front], q.cost_of_transport)
            assert ref is not None and ref["speed"] >= q.speed - 0.01


def test_a_randomised_body_scales_each_inertia_by_its_mass_and_length_squared():
    """docs/environments.md: masses scale by U(1-f, 1+f) and inertias with them, lengths by
    their own factor, centres of mass with the length, inertias with its square."""
    env = gym.make(V0, mass_fraction=0.3, length_fraction=0.2)
    nom = env.unwrapped.params
    for seed in range(8):
        env.reset(seed=seed)
        p = env.unwrapped.episode_params
        for link in ("thigh", "shank"):
            fm = getattr(p, f"{link}_mass") / getattr(nom, f"{link}_mass")
            fl = getattr(p, f"{link}_length") / getattr(nom, f"{link}_length")
            assert 0.7 <= fm <= 1.3 and 0.8 <= fl <= 1.2
            assert getattr(p, f"{link}_com") == pytest.approx(getattr(nom, f"{link}_com") * fl)
            assert getattr(p, f"{link}_inertia") == pytest.approx(
                getattr(nom, f"{link}_inertia") * fm * fl ** 2, rel=1e-12), (seed, link)
        assert abs(p.thigh_mass / nom.thigh_mass - p.shank_mass / nom.shank_mass) > 1e-6


def test_the_time_since_heel_strike_observation_is_the_simulated_time_since_it():
    """Observation 7 of the continuous env against the simulated time since the last heel
    strike (the episode starts at one), over three walking steps."""
    env = gym.make(CONT, reset_noise_scale=0.0)
    obs, info = env.reset(seed=0)
    last_strike, strikes = 0.0, 0
    assert obs[7] == 0.0
    while strikes < 3:
        obs, _, term, _, info = env.step(np.zeros(2, dtype=np.float32))
        assert not term
        if info["heel_strike"]:
            strikes += 1
            last_strike = info["sim_time"] - obs[7]  # the strike inside this interval
            assert 0.0 <= obs[7] < 0.01 + 1e-9
        assert obs[7] == pytest.approx(info["sim_time"] - last_strike, abs=1e-6)
        assert info["sim_time"] - last_strike < 1.0


@pytest.mark.parametrize("rate", [1.0, 6.0])
def test_pushes_come_at_their_rate(rate):
    """A Poisson process of `push_rate` per simulated second: over 200 s the count is within
    five standard deviations of rate * 200 (tiny impulses: the walker does not fall)."""
    env = gym.make(V0, push_rate=rate, push_impulse=1e-9, max_sim_time=200.0)
    env.reset(seed=3)
    n, done = 0, False
    while not done:
        _, _, term, trunc, info = env.step(np.zeros(5, dtype=np.float32))
        n += info["pushes"]
        done = term or trunc
    assert not term and info["sim_time"] >= 200.0
    expected = rate * info["sim_time"]
    assert abs(n - expected) < 5 * math.sqrt(expected), (n, expected)


def test_the_loader_normalises_as_the_definition_says():
    """The committed policy's actions from bentknee_gym.policies against SB3's own load fed
    (obs - mean) / sqrt(var + epsilon), clipped, computed here from the .npz's arrays."""
    from stable_baselines3 import PPO

    from bentknee_gym import policies

    z = ROOT / "agents" / "policies" / "ppo_walker_v0.zip"
    with np.load(z.with_name("ppo_walker_v0_vecnormalize.npz")) as f:
        mean, var, clip, eps = f["mean"], f["var"], float(f["clip"]), float(f["epsilon"])
    env = gym.make(V0)
    obs = np.array([env.observation_space.sample() for _ in range(200)], dtype=np.float32)
    ref, _ = PPO.load(z, device="cpu").predict(
        np.clip((obs - mean) / np.sqrt(var + eps), -clip, clip).astype(np.float32),
        deterministic=True)
    got, _ = policies.load(z).predict(obs)
    assert np.array_equal(ref, got)
    raw, _ = PPO.load(z, device="cpu").predict(obs, deterministic=True)
    assert not np.array_equal(raw, got)  # the statistics matter here
