"""Behaviours: the thesis jump's profile and every other behaviour's (profiles), the behaviour registry
(registry) and the behaviour presets (presets).

Imports ``plant``, ``robot`` and ``parameters``.
"""
