"""Agents for bentknee-gym, in layers whose imports run one way (down):

1. :mod:`agents.paths` and :mod:`agents.evaluation`: the measuring stick (episodes,
   conditions, statistics, the energy front's check). Imports no controller.
2. :mod:`agents.controllers`: the non-learned controllers, designed from the model: the
   paper's and constant actions (``fixed``), the search for constant actions (``frontier``),
   the continuous env's kick profiles (``kick_profile``), the LQR along a chain of gaits
   (``gait_chain_lqr``), within-step profile gaits (``profile_gaits``) and the LQR on them
   (``profile_lqr``).
3. :mod:`agents.learning`: what starts, trains and keeps a Stable-Baselines3 policy (loading,
   priors, behaviour clones, the training run behind train.py, seeds, export).
4. The commands on top: :mod:`agents.benchmark` (with :mod:`agents.reports`),
   :mod:`agents.video` and :mod:`agents.gain_schedule_figure`.

``agents/policies/`` holds the committed policies, each with a card NAME.md; ``agents/results/``
what the benchmark wrote. tests/test_layers.py keeps the arrows pointing down.
"""
