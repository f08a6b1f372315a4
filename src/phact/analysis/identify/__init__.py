"""Identification: physical parameters of the non-linear model fitted to measured data.

Records are time series (:mod:`.records`, replayed by :mod:`.time_series`) or frequency
responses in the ``fit-frf`` format (:mod:`.frequency`); the parameters freed are fields of
the set or keys of its parts (:mod:`.free`); the fit is least squares with the covariance of
the estimates (:mod:`.fit`); the fitted set is written back as a parameter file whose sources
say where the values come from (:mod:`.output`). docs/identify.md describes the method.
"""

from phact.analysis.identify.fit import (
    CORRELATION_LIMIT,
    Experiment,
    Identification,
    identified_source,
    identify,
)
from phact.analysis.identify.free import FreeParameter, free_parameters, known_names
from phact.analysis.identify.frequency import FrequencyExperiment, frequency_experiment
from phact.analysis.identify.output import file_units, identified_set_toml, write_identified_set
from phact.analysis.identify.records import (
    MEASURED_CHANNELS,
    MIN_SAMPLES,
    MeasuredRecord,
    is_frequency_response,
    read_time_series,
)
from phact.analysis.identify.time_series import (
    RecordSetup,
    TimeSeriesExperiment,
    time_series_experiment,
)

__all__ = [
    "CORRELATION_LIMIT",
    "MEASURED_CHANNELS",
    "MIN_SAMPLES",
    "Experiment",
    "FreeParameter",
    "FrequencyExperiment",
    "Identification",
    "MeasuredRecord",
    "RecordSetup",
    "TimeSeriesExperiment",
    "file_units",
    "free_parameters",
    "frequency_experiment",
    "identified_set_toml",
    "identified_source",
    "identify",
    "is_frequency_response",
    "known_names",
    "read_time_series",
    "time_series_experiment",
    "write_identified_set",
]
