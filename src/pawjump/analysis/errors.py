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
