"""Analysis of jump studies (thesis chapter 6): response surface with t ratios, surrogates compared by
cross-validated R^2, Sobol and one-at-a-time sensitivity, failure modes from the trace, battery sweep.

Every function works on plain arrays / DataFrames; :mod:`pawjump.analysis.data` reads a study into them.
The entry points: :func:`study_response_surface` (a stored study's response surface, ``fit_warnings`` on
it), :func:`surrogate_sensitivity`, :func:`one_at_a_time` (the thesis's one-at-a-time sensitivity on the
co-simulation) and :func:`battery_sweep`; :func:`load_study` reads a study's successful trials.
"""

from pawjump.analysis.data import StudyData, load_study, successful, trials_dataframe
from pawjump.analysis.errors import (
    AnalysisError,
    DegenerateResponseError,
    TooFewTrialsError,
    UnknownParameterError,
    UnknownStudyError,
)
from pawjump.analysis.failure_modes import (
    MODES,
    Diagnosis,
    FailureCriteria,
    TraceEvents,
    classify_failure,
    criteria_from_reference,
    measure_events,
)
from pawjump.analysis.global_sensitivity import SobolResult, data_bounds, sensitivity_table, sobol_indices
from pawjump.analysis.response_surface import (
    QuadraticModel,
    ResponseSurfaceResult,
    fit_response_surface,
    fit_warnings,
    quadratic_terms,
    required_trials,
)
from pawjump.analysis.sensitivity import (
    BatterySweepResult,
    OneAtATimeResult,
    SweepPoint,
    battery_sweep,
    one_at_a_time,
)
from pawjump.analysis.study import SurrogateSensitivityResult, study_response_surface, surrogate_sensitivity
from pawjump.analysis.surrogates import (
    AdditiveSplineModel,
    GaussianProcessModel,
    SurrogateComparison,
    compare_surrogates,
)
from pawjump.analysis.validation import cross_val_r2, r2_score

__all__ = [
    "AdditiveSplineModel", "AnalysisError", "BatterySweepResult", "DegenerateResponseError", "Diagnosis", "FailureCriteria",
    "GaussianProcessModel", "MODES", "OneAtATimeResult", "QuadraticModel", "ResponseSurfaceResult",
    "SobolResult", "StudyData", "SurrogateComparison", "SurrogateSensitivityResult", "SweepPoint",
    "TooFewTrialsError", "TraceEvents", "UnknownParameterError", "UnknownStudyError", "battery_sweep",
    "classify_failure", "compare_surrogates", "criteria_from_reference", "cross_val_r2", "data_bounds",
    "fit_response_surface", "fit_warnings", "load_study", "measure_events", "one_at_a_time", "quadratic_terms",
    "r2_score", "required_trials", "sensitivity_table", "sobol_indices", "study_response_surface",
    "successful", "surrogate_sensitivity", "trials_dataframe",
]
