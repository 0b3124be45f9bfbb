#!/usr/bin/env python
"""Plant known bugs in a copy of the project, one at a time, and check the tests catch each.

    python scripts/mutation_test.py              # every mutation (~1 min each on 2 cores)
    python scripts/mutation_test.py --list       # names and what each one plants
    python scripts/mutation_test.py specific_cost_from_mechanical_power damper_1pct

For each mutation: the project is copied to a temporary directory once, the mutation's file is
restored and one exact source string in it replaced, numba's caches are cleared (a fresh
NUMBA_CACHE_DIR and no *.nbi / *.nbc in the copy: numba inlines kernels across modules and
would otherwise run the unmutated machine code), the mutation's tests are run with
``pytest -x``, and a table of caught / survived is printed. A mutation whose target text is not
found (or found more than once) stops the script before anything runs, so moved code cannot
make it pass silently; so does an unmutated run that fails.

Exit status: 0 if every mutation was caught, 1 if one survived, 2 if the script could not run
(target text missing, the unmutated tests failing, a mutation breaking the import).
Run by hand after changing the physics (docs/testing.md); it is not part of CI.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# The tests that define the metrics come first: with pytest -x the first failure is reported.
DEF = "tests/test_definitions.py"
ENV = "tests/test_env_controls.py"
PHYSICS = (DEF, "tests/test_energy.py", "tests/test_dynamics.py", "tests/test_impacts.py")
MORE = "tests/test_definitions_more.py"


@dataclass(frozen=True)
class Mutation:
    name: str
    what: str
    path: str
    old: str
    new: str
    tests: tuple


MUTATIONS = [
    # The five that passed the whole suite before issue 14.
    Mutation("action_clip_0.9", "env kernel clips actions to [-1, 0.9]",
             "bentknee_gym/envs/_kernels.py",
             "a = min(1.0, max(-1.0, a))", "a = min(0.9, max(-1.0, a))",
             (ENV, "tests/test_envs.py")),
    Mutation("stable_if_below_1.05", "period-1 gait stable when |lambda| < 1.05",
             "bentknee_gym/gait.py",
             "stable=bool(np.all(np.abs(fl) < 1.0)), step=step",
             "stable=bool(np.all(np.abs(fl) < 1.05)), step=step",
             (DEF, "tests/test_gait.py")),
    Mutation("continuous_energy_without_ankle", "continuous env's energy reward drops the ankle",
             "bentknee_gym/envs/walker_continuous.py",
             "work = acc[ACC_W_HIP_POS] + acc[ACC_W_ANK_POS]", "work = acc[ACC_W_HIP_POS]",
             (ENV, "tests/test_envs.py")),
    Mutation("period2_speed_one_period", "period-2 figures over twice the first step's period",
             "bentknee_gym/gait.py",
             "ra.period + rb.period,", "2.0 * ra.period,",
             (DEF, "tests/test_gait.py")),
    # One implementation of the step figures (metrics.step_metrics) for Walker.step, both
    # environments and the period-2 gait: its mutation runs against every consumer's tests
    # (until issue 11 each had its own copy and its own mutation).
    Mutation("specific_cost_from_mechanical_power", "eq. 7 with the mechanical hip power",
             "bentknee_gym/metrics.py",
             '"specific_cost": P / (mg * V) if V > 0.0 else math.inf',
             '"specific_cost": w_abs / T / (mg * V) if V > 0.0 else math.inf',
             (DEF, ENV, "tests/test_simulator.py", "tests/test_gait.py", "tests/test_envs.py")),
    # Their relatives elsewhere.
    Mutation("v0_energy_without_ankle", "v0 env's energy reward drops the ankle",
             "bentknee_gym/envs/walker_v0.py",
             "self._reward(dx, w_hip + w_ank, fall is not None)",
             "self._reward(dx, w_hip, fall is not None)",
             (ENV, "tests/test_envs.py")),
    Mutation("eq6_with_relative_hip_rate", "eq. 6 integrates |T2 (dtheta1 + dtheta2)|",
             "bentknee_gym/dynamics.py",
             "dy[Y_E_IN_NET] = y[4] * t2", "dy[Y_E_IN_NET] = (y[3] + y[4]) * t2",
             PHYSICS),
    Mutation("mass_without_hip_mass", "m of eq. 7 and the rewards leaves out the hip mass",
             "bentknee_gym/params.py",
             "return 2.0 * (self.thigh_mass + self.shank_mass) + self.hip_mass",
             "return 2.0 * (self.thigh_mass + self.shank_mass)",
             PHYSICS),
    Mutation("damper_1pct", "knee damper 1% stronger than gamma3",
             "bentknee_gym/dynamics.py",
             "t3 = -p[P_GAMMA3] * (y[5] - y[4])", "t3 = -1.01 * p[P_GAMMA3] * (y[5] - y[4])",
             PHYSICS),
    Mutation("delta_sign", "the next step's ground at -delta instead of +delta",
             "bentknee_gym/simulator.py",
             "hs[HS_OFF_N] + delta, hs[HS_T])", "hs[HS_OFF_N] - delta, hs[HS_T])",
             PHYSICS),
    Mutation("foot_guard_ignores_delta", "heel strike located on the support ground",
             "bentknee_gym/events.py",
             "return fh - delta", "return fh",
             PHYSICS),
    # Caught before issue 14 too (kept as a check that the new tests see physics bugs).
    Mutation("hip_reaction_sign", "hip torque's reaction on the support leg flipped",
             "bentknee_gym/dynamics.py",
             "r0 = t2 + ta - h[0]", "r0 = -t2 + ta - h[0]",
             PHYSICS),
    Mutation("mass_matrix_0.1pct", "swing thigh's inertia term 0.1% high",
             "bentknee_gym/dynamics.py",
             "M[1, 1] = mt * at * at + ms * lt * lt + it",
             "M[1, 1] = 1.001 * (mt * at * at + ms * lt * lt + it)",
             PHYSICS),
    Mutation("knee_lock_impulse_dropped", "knee lock sets dtheta3 = dtheta2, no impulse balance",
             "bentknee_gym/simulator.py",
             "hs[3], hs[4], hs[5] = qd[0], qd[1], qd[2]",
             "hs[3], hs[4], hs[5] = hs[3], hs[4], hs[4]",
             PHYSICS),
    # The hybrid loop's inner loop (simulator._glide) must hand every step that needs the
    # automaton back to it, and share only the current state's sines and cosines.
    # (Dropping its clearance-minimum test is an equivalent mutant: the foot guard's dip test
    # in _may_have_event hands the same step back. It survived; see simulator._glide.)
    Mutation("glide_positive_hip_work_doubled", "inner loop's positive hip work twice its rate",
             "bentknee_gym/simulator.py",
             "y1[Y_W_HIP_POS] = y0[Y_W_HIP_POS] + 0.5 * (abs(d_hip) + d_hip)",
             "y1[Y_W_HIP_POS] = y0[Y_W_HIP_POS] + (abs(d_hip) + d_hip)",
             (DEF, "tests/test_simulator.py")),
    Mutation("glide_stale_trig", "inner loop's force from the first state's sines and cosines",
             "bentknee_gym/simulator.py",
             "        s1, c1, s2, c2, s3, c3 = s1n, c1n, s2n, c2n, s3n, c3n\n", "",
             ("tests/test_contact.py", DEF)),
    Mutation("rk4_wrong_stage", "RK4's fourth stage from k2 instead of k3",
             "bentknee_gym/integrate.py",
             "ys[i] = y0[i] + h * k3[i]", "ys[i] = y0[i] + h * k2[i]",
             PHYSICS),
    # Issue 25: the three that survived the whole suite, the three thin catches.
    Mutation("speed_over_time_walked", "benchmark speed = distance / time walked, not / 20 s",
             "agents/evaluation/episodes.py",
             '"speed": dist / max(sim_time, t_max)', '"speed": dist / sim_time',
             (MORE,)),
    Mutation("front_admits_unstable", "the front of constant-action gaits drops its "
             "stability filter", "agents/controllers/frontier.py",
             "ok = [p for p in points if is_own(p) and math.isfinite(p.cost_of_transport)",
             "ok = [p for p in points if math.isfinite(p.cost_of_transport)",
             (MORE,)),
    Mutation("random_body_inertia_without_mass", "a randomised thigh's inertia ignores its "
             "mass factor", "bentknee_gym/envs/_disturbances.py",
             "thigh_inertia=params.thigh_inertia * fm[0] * fl[0] ** 2",
             "thigh_inertia=params.thigh_inertia * fl[0] ** 2",
             (MORE,)),
    Mutation("time_since_episode_start", "continuous obs 7: time since the episode's start, "
             "not the heel strike", "bentknee_gym/envs/_kernels.py",
             "v = hs[HS_T] - hs[HS_T_STRIKE]", "v = hs[HS_T]",
             (MORE,)),
    Mutation("pushes_twice_the_rate", "push intervals of mean 1 / (2 rate)",
             "bentknee_gym/envs/_disturbances.py",
             "t += self._rng.exponential(1.0 / self.rate)",
             "t += self._rng.exponential(0.5 / self.rate)",
             (MORE,)),
    Mutation("normalise_without_sqrt", "observations over var + epsilon, not its square root",
             "bentknee_gym/runio.py",
             "np.clip((o - self.mean) / np.sqrt(self.var + self.epsilon),",
             "np.clip((o - self.mean) / (self.var + self.epsilon),",
             (MORE,)),
    # The main recipe's teacher and fine-tuning (issue 19).
    Mutation("returns_to_go_across_episodes", "the clone's critic targets run on past an "
             "episode's end", "agents/learning/clones.py",
             "acc = R[t] + gamma * acc * (1.0 - D[t])", "acc = R[t] + gamma * acc",
             ("tests/test_prior.py",)),
    Mutation("mix_never_nominal", "DisturbanceMix never draws the undisturbed walker",
             "agents/learning/priors.py", "self.choices = [{}] + [", "self.choices = [",
             ("tests/test_prior.py",)),
    # Issue 23's new guards.
    Mutation("pickle_loaded_untrusted", "a .pkl of statistics unpickled without trusted",
             "bentknee_gym/runio.py",
             "            raise PolicyFileError(PICKLE_REFUSED.format(path=path))\n",
             "            pass\n",
             ("tests/test_safe_loading.py",)),
    Mutation("pkl_before_npz", "the loader tries each name's .pkl before the next name's .npz",
             "bentknee_gym/policies.py",
             'return [p.with_name(s + suffix) for suffix in (".npz", ".pkl") for s in stems]',
             'return [p.with_name(s + suffix) for s in stems for suffix in (".npz", ".pkl")]',
             ("tests/test_safe_loading.py",)),
    Mutation("resume_ignores_algorithm", "resume takes a checkpoint of another algorithm",
             "bentknee_gym/runio.py", "    if found != algo:", "    if False:",
             ("tests/test_train_runs.py::test_resume_skips_checkpoints_of_another_algorithm_or_env",)),
    Mutation("seed_outlives_parent", "a seed never notices its parent's death",
             "agents/learning/parent_watch.py", "while os.getppid() == parent:",
             "while True:", ("tests/test_seeds.py::test_seeds_end_with_their_parent_and_resume",)),
]

IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", "*.nbi", "*.nbc", "*.pyc",
                                ".pytest_cache", ".hypothesis", "runs", "build", "*.egg-info")


def check_targets(muts) -> list[str]:
    """Every mutation's old text must occur exactly once in its file."""
    errors = []
    for m in muts:
        f = ROOT / m.path
        if not f.is_file():
            errors.append(f"{m.name}: {m.path} does not exist")
            continue
        src = f.read_text()
        n = src.count(m.old)
        if n != 1:
            errors.append(f"{m.name}: target text found {n} times in {m.path} (need exactly 1): "
                          f"{m.old!r}")
        if m.new == m.old:
            errors.append(f"{m.name}: the mutation changes nothing")
        for t in m.tests:
            if not (ROOT / t.split("::")[0]).is_file():
                errors.append(f"{m.name}: test file {t} does not exist")
    return errors


def clear_numba_caches(copy: Path, cache_dir: Path) -> None:
    for pattern in ("*.nbi", "*.nbc"):
        for f in copy.rglob(pattern):
            f.unlink()
    shutil.rmtree(cache_dir, ignore_errors=True)
    cache_dir.mkdir(parents=True)


def run_tests(copy: Path, cache_dir: Path, tests, timeout: float) -> tuple[str, str, float]:
    """(status, detail, seconds): status 'pass', 'fail', 'timeout' or 'error'."""
    env = dict(os.environ, PYTHONPATH=str(copy), NUMBA_CACHE_DIR=str(cache_dir),
               PYTHONDONTWRITEBYTECODE="1")
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider",
           *tests]
    t0 = time.time()
    try:
        p = subprocess.run(cmd, cwd=copy, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", f"no result within {timeout:.0f} s", time.time() - t0
    dt = time.time() - t0
    out = p.stdout + p.stderr
    if p.returncode == 0:
        return "pass", _last(out, r"\d+ passed"), dt
    if p.returncode == 1:
        # A fixture's assertion (ERROR) is a catch too: the mutation broke what it checks.
        failed = re.findall(r"^(?:FAILED|ERROR) (.+)$", out, re.M)  # the id and its reason
        return "fail", failed[0][:400] if failed else _last(out, r"failed|error"), dt
    return "error", f"pytest exit {p.returncode}: {_last(out, r'rror')}", dt


def _last(text: str, pattern: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if re.search(pattern, ln)]
    return lines[-1][:120] if lines else ""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="*", help="mutations to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the mutations and exit")
    ap.add_argument("--timeout", type=float, default=1200.0,
                    help="seconds allowed for one mutation's tests (default 1200)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copy")
    ns = ap.parse_args(argv)
    if ns.list:
        for m in MUTATIONS:
            print(f"{m.name:38s} {m.what}  [{m.path}; {' '.join(m.tests)}]")
        return 0
    known = {m.name: m for m in MUTATIONS}
    unknown = [n for n in ns.names if n not in known]
    if unknown:
        print(f"error: unknown mutation(s) {', '.join(unknown)}; --list shows them",
              file=sys.stderr)
        return 2
    if not (ns.timeout > 0):
        print(f"error: --timeout must be > 0 s, got {ns.timeout}", file=sys.stderr)
        return 2
    muts = [known[n] for n in ns.names] if ns.names else MUTATIONS
    errors = check_targets(muts)
    if errors:
        print("error: the mutations no longer match the code (update scripts/mutation_test.py):",
              file=sys.stderr)
        for e in errors:
            print("  " + e, file=sys.stderr)
        return 2

    tmp = Path(tempfile.mkdtemp(prefix="bentknee-mutants-"))
    copy = tmp / "repo"
    cache = tmp / "numba-cache"
    try:
        shutil.copytree(ROOT, copy, ignore=IGNORE)
        # The unmutated tests must pass, or every mutation would look caught.
        union = sorted({t for m in muts for t in m.tests})
        clear_numba_caches(copy, cache)
        status, detail, dt = run_tests(copy, cache, union, ns.timeout)
        print(f"unmutated: {status} ({detail}, {dt:.0f} s)", flush=True)
        if status != "pass":
            print("error: the unmutated tests do not pass in the copy; fix them first",
                  file=sys.stderr)
            return 2
        rows = []
        for m in muts:
            f = copy / m.path
            original = f.read_text()
            f.write_text(original.replace(m.old, m.new, 1))
            try:
                clear_numba_caches(copy, cache)
                status, detail, dt = run_tests(copy, cache, list(m.tests), ns.timeout)
            finally:
                f.write_text(original)
            verdict = {"fail": "caught", "timeout": "caught (timeout)", "pass": "SURVIVED",
                       "error": "ERROR"}[status]
            rows.append((m.name, verdict, dt, detail))
            print(f"  {m.name:38s} {verdict:16s} {dt:5.0f} s  {detail}", flush=True)
    finally:
        if ns.keep:
            print(f"copy kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)

    print()
    print(f"{'mutation':38s} {'result':16s} {'time':>6s}  first failing test")
    for name, verdict, dt, detail in rows:
        print(f"{name:38s} {verdict:16s} {dt:5.0f} s  {detail if verdict != 'SURVIVED' else ''}")
    survived = sum(v == "SURVIVED" for _, v, _, _ in rows)
    broken = sum(v == "ERROR" for _, v, _, _ in rows)
    print(f"\n{len(rows) - survived - broken} caught, {survived} survived, {broken} errors "
          f"of {len(rows)}")
    if broken:
        return 2
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
