"""Errors raised by :mod:`pawjump.analysis`; all are ``ValueError`` so callers can catch bad input uniformly."""

from __future__ import annotations


class AnalysisError(ValueError):
    """An analysis cannot run on the data or options given; the message names the field at fault."""


class TooFewTrialsError(AnalysisError):
    """A study has fewer successful trials than a fit needs."""

    def __init__(self, message: str, *, have: int, need: int) -> None:
        super().__init__(message)
        self.have = have
        self.need = need


class DegenerateResponseError(AnalysisError):
    """The response has zero variance (e.g. every trial's height equal): there is nothing to fit."""


class UnknownStudyError(AnalysisError):
    """The storage holds no study of that name (or the storage itself does not exist)."""


class UnknownParameterError(AnalysisError):
    """A parameter name is not a column of the data."""


# Sizes an analysis accepts: checked before any study is read, so a huge value is one line, not an
# out-of-memory error after the fits (a Sobol sample holds n * (p + 2) rows; a GP costs ~ n^3).
MAX_FOLDS = 100
SOBOL_N_RANGE = (16, 65536)
GP_POINTS_RANGE = (10, 5000)


def check_sizes(*, folds: int | None = None, sobol_n: int | None = None, gp_max_points: int | None = None) -> None:
    """Raise AnalysisError naming the option and its allowed range for a size out of range."""
    if folds is not None and not (isinstance(folds, int) and 2 <= folds <= MAX_FOLDS):
        raise AnalysisError(f"--folds: must be an integer in [2, {MAX_FOLDS}], got {folds!r}")
    low, high = SOBOL_N_RANGE
    if sobol_n is not None and not (isinstance(sobol_n, int) and low <= sobol_n <= high and not sobol_n & (sobol_n - 1)):
        raise AnalysisError(f"--sobol-n: must be a power of two in [{low}, {high}], got {sobol_n!r}")
    low, high = GP_POINTS_RANGE
    if gp_max_points is not None and not (isinstance(gp_max_points, int) and low <= gp_max_points <= high):
        raise AnalysisError(f"--gp-max-points: must be an integer in [{low}, {high}], got {gp_max_points!r}")
