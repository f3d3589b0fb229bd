"""Measurements on a trace: flight and contact detection (flight), the thesis jump metrics (jump), scene
outcomes (outcome) and the two height conventions (conventions).

Imports ``plant``, ``robot`` and ``parameters``; never runs a simulation.
"""
