"""A measured frequency response as an experiment to fit: the sine test it asks for, its misfit.

The data are a velocity-per-current response v/I in the ``fit-frf`` format
(:mod:`phact.analysis.linear.frf_data`). The non-linear model is put through the same sine
test at the data's frequencies and the current amplitude the data were taken at
(:func:`~phact.analysis.testbench.frequency_test.simulate_frequency_response`, Section 4.3:
the response is amplitude dependent, so the amplitude must be the measurement's). The misfit
of each frequency is the complex logarithm of simulated over measured response: its real
part the magnitude error in nepers (a relative error), its imaginary part the phase error in
radians, two channels each divided by its scale (1 to start; the fit then measures the
scatter of each).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from phact.analysis.linear.frf_data import FrequencyResponseData
from phact.analysis.testbench.frequency_test import simulate_frequency_response
from phact.control import OpenLoop
from phact.engine import RK4
from phact.errors import ParameterError, PhysicalRangeError
from phact.loads import Load
from phact.parameters import ActuatorParameters
from phact.signals import Sine
from phact.simulation import InitialState, Simulation

__all__ = ["FrequencyExperiment", "frequency_experiment"]


@dataclass(frozen=True, eq=False)
class FrequencyExperiment:
    """A measured v/I response, the load and sine amplitude (A) it was taken with, the solver
    every trial runs, and the scales of its two channels (log magnitude, phase in rad)."""

    data: FrequencyResponseData
    load: Load
    amplitude: float
    solver: RK4
    scales: np.ndarray
    label: str = ""

    channels = ("log_magnitude", "phase")
    known_noise = (False, False)
    """Neither channel's scatter is given: the fit measures both."""

    @property
    def channel_labels(self) -> tuple[str, ...]:
        """``file: channel`` of its two channels."""
        return tuple(f"{self.label}: {name}" for name in self.channels)

    @property
    def channel_units(self) -> tuple[str, ...]:
        """Nepers (a relative magnitude error) and radians."""
        return ("", "rad")

    @property
    def sizes(self) -> tuple[int, ...]:
        """One residual per frequency in each channel."""
        return (self.data.frequency.size,) * 2

    def with_scales(self, scales: Sequence[float]) -> FrequencyExperiment:
        """The same experiment with its channels divided by ``scales`` instead."""
        return dataclasses.replace(self, scales=np.asarray(scales, dtype=float))

    nuisance = ()
    """No state of its own is fitted: each run starts at the balance pressure and settles."""

    def residuals(
        self,
        actuators: Sequence[ActuatorParameters],
        states: Sequence[Sequence[float]] | None = None,
    ) -> list[np.ndarray | None]:
        """[log|H/H_m| / s_mag, arg(H/H_m) / s_phase] per actuator; None where its parameters
        are refused or a run fails (``states``: none to give)."""
        out: list[np.ndarray | None] = []
        for actuator in actuators:
            try:
                simulated = simulate_frequency_response(
                    actuator, self.load, self.data.frequency, self.amplitude,
                    solver=self.solver, label=self.label,
                )
            except (ParameterError, PhysicalRangeError):
                out.append(None)
                continue
            ratio = _log_ratio(simulated.response, self.data.response)
            out.append(np.concatenate([ratio.real / self.scales[0],
                                       ratio.imag / self.scales[1]]))
        return out


HALTED_MISFIT = complex(np.log(1e-3), np.pi / 2)
"""The misfit of a frequency where the simulated ram is halted by static friction (no
response, so no logarithm): a response a thousand times too small, a quarter period off.
Finite, so that a start far from the data still has a way out of the halted region."""


def _log_ratio(simulated: np.ndarray, measured: np.ndarray) -> np.ndarray:
    """log(H / H_m) per frequency, HALTED_MISFIT where H is zero."""
    halted = simulated == 0.0
    ratio = np.where(halted, 1.0, simulated) / measured
    return np.where(halted, HALTED_MISFIT, np.log(ratio))


def frequency_experiment(
    data: FrequencyResponseData,
    actuator: ActuatorParameters,
    load: Load,
    amplitude: float,
) -> FrequencyExperiment:
    """The sine test of ``data`` on ``load`` at ``amplitude`` A, with ``actuator`` as its start.

    Parameters
    ----------
    data : FrequencyResponseData
        The measured response, from :func:`read_frequency_response`.
    actuator : ActuatorParameters
        The set the fit starts from, SI.
    load : Load
        What the ram carried; not an immobilized ram (a locked ram has no velocity).
    amplitude : float
        The servo current's amplitude the response was measured at, A, in (0, rated current].

    Returns
    -------
    FrequencyExperiment
        The experiment, to give :func:`identify`.

    Raises
    ------
    ParameterError
        For an immobilized load or an amplitude out of range.
    """
    if load.locked:
        raise ParameterError(
            "--load", type(load).__name__,
            f"a frequency response ({data.label}) measures the ram's velocity; an immobilized "
            "ram has none: give the payload it was measured with, --load payload:MASS",
        )
    if not np.isfinite(amplitude) or amplitude <= 0.0 or amplitude > actuator.rated_current:
        raise ParameterError(
            "--amplitude", amplitude,
            f"must be the servo current amplitude the response was measured at, in (0, "
            f"{actuator.rated_current:.6g} A] (the rated current), e.g. \"2 mA\"",
        )
    start = Simulation(actuator, load, OpenLoop(Sine(amplitude, 1.0)),
                       InitialState.at_null(actuator))
    # One step for every trial, so that no trial's discretisation differs from another's.
    solver = RK4(step=start.default_step())
    return FrequencyExperiment(data, load, float(amplitude), solver, np.ones(2),
                               data.label)

