"""The experiment store: Optuna RDB studies (store), the writer lease, the evaluation record, provenance
and tables.

Imports ``robot`` and ``parameters`` only: a store holds results, it never simulates.
"""
