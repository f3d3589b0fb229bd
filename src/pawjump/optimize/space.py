"""The search space: an ordered list of searched variables, each a `pawjump.parameters.Parameter`
(name, unit, lower and upper bound; no default).

The default space is the eight jump parameters of the registry (``pawjump.parameters``) with their
Table 5.4 bounds. Design runs (issue 6) extend it with more variables (d, l, k, m) through
:meth:`SearchSpace.extended`; nothing here is specific to the eight names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

import numpy as np

from pawjump.parameters import JUMP_PARAMETERS, PARAMETERS_BY_NAME, Parameter, ParameterError


class OptimizeError(ValueError):
    """A bad optimization setting; the message names the field and what is allowed."""


def Variable(name: str, lower: float, upper: float, unit: str = "") -> Parameter:   # noqa: N802 (the API's name)
    """One searched variable with its bounds (SI units, radians): a `pawjump.parameters.Parameter` without
    a default; OptimizeError (naming the bound) for a bound that is not a finite number or out of order."""
    try:
        return Parameter(name, unit, lower, upper)
    except ParameterError as exc:
        raise OptimizeError(str(exc)) from None


@dataclass(frozen=True)
class SearchSpace:
    """Ordered variables; vectors are in this order."""

    variables: tuple[Parameter, ...]

    def __post_init__(self) -> None:
        if not self.variables:
            raise OptimizeError("space: needs at least one variable")
        names = [v.name for v in self.variables]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise OptimizeError(f"space: variable {duplicates[0]!r} appears twice")

    @classmethod
    def from_triples(cls, triples: Iterable[Sequence]) -> "SearchSpace":
        variables = []
        for triple in triples:
            if len(triple) != 3:
                raise OptimizeError(f"space: expected (name, lower, upper), got {tuple(triple)!r}")
            variables.append(Variable(str(triple[0]), triple[1], triple[2]))
        return cls(tuple(variables))

    # -- views
    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def lower(self) -> np.ndarray:
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self) -> np.ndarray:
        return np.array([v.upper for v in self.variables])

    @property
    def bounds(self) -> dict[str, tuple[float, float]]:
        return {v.name: (v.lower, v.upper) for v in self.variables}

    def __len__(self) -> int:
        return len(self.variables)

    def as_triples(self) -> list[list]:
        """JSON-able form, stored in the study's config."""
        return [[v.name, v.lower, v.upper] for v in self.variables]

    # -- conversions
    def vector(self, values: Mapping[str, float]) -> np.ndarray:
        missing = [n for n in self.names if n not in values]
        if missing:
            raise OptimizeError(f"parameters: missing {', '.join(missing)}")
        return np.array([float(values[n]) for n in self.names])

    def mapping(self, vector: Sequence[float]) -> dict[str, float]:
        return {n: float(x) for n, x in zip(self.names, vector, strict=True)}

    def to_unit(self, vector: np.ndarray) -> np.ndarray:
        return (np.asarray(vector, dtype=float) - self.lower) / (self.upper - self.lower)

    def from_unit(self, unit: np.ndarray) -> np.ndarray:
        return self.lower + np.asarray(unit, dtype=float) * (self.upper - self.lower)

    def clip(self, vector: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(vector, dtype=float), self.lower, self.upper)

    # -- derived spaces
    def with_bounds(self, overrides: Mapping[str, tuple[float, float]]) -> "SearchSpace":
        """The same variables with some bounds replaced; unknown names are an error."""
        unknown = sorted(set(overrides) - set(self.names))
        if unknown:
            raise OptimizeError(f"bound: unknown parameter {unknown[0]!r}; allowed: {', '.join(self.names)}")
        for name, (lower, upper) in overrides.items():   # a jump parameter's bounds stay inside what it may be
            p = PARAMETERS_BY_NAME.get(name)
            if p is None:
                continue
            low, high = p.allowed_range
            if float(lower) <= float(upper) and not (low <= float(lower) and float(upper) <= high):   # order: Variable
                raise OptimizeError(f"bound {name}: {lower:g}:{upper:g} {p.unit} is outside {name}'s allowed range "
                                    f"[{low:g}, {high:g}] {p.unit} (Table 5.4: {p.lower:g}:{p.upper:g}; 'wide': "
                                    "parameters.WIDE_BOUNDS)")
        return SearchSpace(tuple(
            Variable(v.name, *overrides[v.name], v.unit) if v.name in overrides else v for v in self.variables
        ))

    def extended(self, triples: Iterable[Sequence]) -> "SearchSpace":
        """This space followed by more variables (e.g. the design variables d, l, k, m of issue 6)."""
        return SearchSpace(self.variables + SearchSpace.from_triples(triples).variables)


def default_space() -> SearchSpace:
    """The eight jump parameters with the Table 5.4 bounds, in registry order."""
    return SearchSpace(tuple(Variable(p.name, p.lower, p.upper, p.unit) for p in JUMP_PARAMETERS))


def parse_bound(text: str) -> tuple[str, tuple[float, float]]:
    """Parse ``NAME=LOWER:UPPER`` (the CLI's ``--bound``)."""
    name, sep, rest = text.partition("=")
    low, sep2, high = rest.partition(":")
    if not sep or not sep2 or not name.strip():
        raise OptimizeError(f"bound: expected NAME=LOWER:UPPER, got {text!r}")
    try:
        return name.strip(), (float(low), float(high))
    except ValueError as exc:
        raise OptimizeError(f"bound {name.strip()}: LOWER and UPPER must be numbers, got {rest!r}") from exc
