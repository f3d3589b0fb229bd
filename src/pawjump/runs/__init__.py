"""Runs: the thesis jump (jump), scene runs (scene), the stand-up and standing jump (manoeuvres), the belt
rig, replay, edge timing and perturbed runs. Everything that starts a simulation lives here.

Imports ``metrics``, ``behaviours``, ``plant``, ``robot`` and ``parameters``.
"""
