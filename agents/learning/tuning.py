"""The Zoo's Optuna search, and its best trial as a hyperparams entry (issue 20).

The search is RL Baselines3 Zoo's own, from a hyperparams file's entry (the values it does
not sample stay the file's); trials from any number of processes or machines share one study
through --storage (SQLite on one machine, a server database across several):

    python -m rl_zoo3.train --algo ppo --env BentKneeWalker-v0 --gym-packages bentknee_gym \\
        --conf-file hyperparams/ppo_scratch.yml -optimize --n-trials 20 --n-jobs 1 \\
        --storage sqlite:///runs/tune.db --study-name ppo_v0 --sampler tpe --pruner median \\
        -n 50000 --n-evaluations 5 --eval-episodes 10
    python -m agents.learning.tuning --storage sqlite:///runs/tune.db --study-name ppo_v0 \\
        --algo ppo --env-id BentKneeWalker-v0 --hyperparams-file hyperparams/ppo_scratch.yml

A new SQLite study is created once before the processes start (two processes creating the
same database at once collide on its schema):
``python -c "import optuna; optuna.create_study(storage='sqlite:///runs/tune.db',
study_name='ppo_v0', direction='maximize')"``. The last command prints the file's entry with the best trial's values in (converted as the Zoo
converts them, its ``HYPERPARAMS_CONVERTER``), in the Zoo's format and with a comment saying
where they came from, to paste into a hyperparams file.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from agents.learning.hyperparams import ACTIVATIONS, load_hyperparams
from agents.learning.options import ALGOS, ENV_IDS, OptionError


def render_policy_kwargs(kwargs: dict) -> str:
    """policy_kwargs as the Zoo's files write them, "dict(...)", activations as nn.NAME."""
    parts = []
    for k, v in kwargs.items():
        if isinstance(v, type) and v.__name__ in ACTIVATIONS:
            parts.append(f"{k}=nn.{v.__name__}")
        else:
            parts.append(f"{k}={v!r}")
    return f"dict({', '.join(parts)})"


def best_entry(storage: str, study_name: str, algo: str, env_id: str,
               hyperparams_file: str | None = None) -> tuple[dict, dict]:
    """(the file's entry with the study's best trial in, the trial's summary)."""
    import optuna
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER

    try:
        study = optuna.load_study(storage=storage, study_name=study_name)
    except KeyError:
        raise OptionError(f"--study-name {study_name}: no such study in {storage}") from None
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not done:
        raise OptionError(f"--study-name {study_name}: no completed trial in {storage}")
    best = study.best_trial
    tuned = HYPERPARAMS_CONVERTER[algo](dict(best.params))
    entry = load_hyperparams(env_id, algo, {}, hyperparams_file)
    policy_kwargs = {**entry.get("policy_kwargs", {}), **tuned.pop("policy_kwargs", {})}
    entry.update(tuned)
    if policy_kwargs:
        entry["policy_kwargs"] = render_policy_kwargs(policy_kwargs)
    return entry, {"trial": best.number, "value": best.value, "completed": len(done),
                   "trials": len(study.trials)}


def as_yaml(env_id: str, entry: dict, info: dict, storage: str, study_name: str) -> str:
    import yaml

    head = (f"# Tuned by RL Baselines3 Zoo's Optuna search: study {study_name} in {storage}, "
            f"best of {info['completed']} completed trials ({info['trials']} in all): trial "
            f"{info['trial']}, mean evaluation reward {info['value']:.4g}.\n")
    return head + yaml.safe_dump({env_id: entry}, sort_keys=False, width=1000)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m agents.learning.tuning",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--storage", required=True, help="the study's database, e.g. sqlite:///x.db")
    ap.add_argument("--study-name", required=True)
    ap.add_argument("--algo", required=True, choices=ALGOS)
    ap.add_argument("--env-id", required=True, choices=ENV_IDS)
    ap.add_argument("--hyperparams-file", default=None,
                    help="the file the search started from (default hyperparams/ALGO.yml)")
    a = ap.parse_args(argv)
    try:
        entry, info = best_entry(a.storage, a.study_name, a.algo, a.env_id, a.hyperparams_file)
    except OptionError as e:
        print(f"python -m agents.learning.tuning: error: {e}", file=sys.stderr)
        return 2
    print(as_yaml(a.env_id, entry, info, a.storage, a.study_name), end="")
    return 0


if __name__ == "__main__":
    from bentknee_gym.cli import run_guarded

    sys.exit(run_guarded("python -m agents.learning.tuning", main, None))
