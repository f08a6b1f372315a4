"""Fitting the linear model v/I of thesis eqs. 4.6/4.7 to a frequency response (sec. 4.3).

The thesis holds the piston area A_p, total mass M_T, mean air compliance C_air (and the spool
time constant T) at their values from the non-linear analysis and fits the flow gain G_o, the
viscous damping B_o and, optionally, the leakage coefficient C_1 (Table 4-I holds C_1 = 0).

Inside, the fit works on three rates of comparable size, all in SI::

    b0 = G_o / (C_air M_T)  [(m/s)/A / s^2],  beta = B_o / M_T  [1/s],  lam = C_1 / C_air  [1/s]

so that eq. 4.7 reads v/I = b0 / (s^2 + (beta + lam) s + beta lam + A_p^2/(C_air M_T)). The
response is symmetric in beta and lam: from v/I alone B_o/M_T and C_1/C_air can be swapped.
Of the two mirror solutions the fit reports the one where damping dominates
(B_o/M_T >= C_1/C_air), as the thesis argues after Table 4-I.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np
from scipy.optimize import least_squares

from phact.analysis.linear.frf_data import FrequencyResponseData
from phact.errors import ParameterError
from phact.validation import positive

__all__ = ["PARAMETER_UNITS", "FrequencyResponseFit", "fit_velocity_response"]

#: SI units of the fitted parameters, by name.
PARAMETER_UNITS: dict[str, str] = {
    "flow_gain": "m**5/(s*A)",
    "damping": "N*s/m",
    "leakage": "m**5/(N*s)",
}
_KNOWN_UNITS = {
    "piston_area": "m**2",
    "total_mass": "kg",
    "air_compliance": "m**5/N",
    "spool_time_constant": "s",
}
_NAMES = ("flow_gain", "damping", "leakage")
# Below this ratio of the smallest to the largest singular value of the (column-normalised)
# Jacobian, J^T J has a condition number beyond 1/eps in double precision and its inverse,
# the covariance, is meaningless.
_RANK_TOLERANCE = math.sqrt(np.finfo(float).eps)
# Sanathanan-Koerner iterations: they settle in a handful of steps on data the model fits.
_SK_ITERATIONS = 30
_SK_TOLERANCE = 1e-12


@dataclass(frozen=True)
class _LinearModel:
    """Eqs. 4.6/4.7 with the known values, as a function of the rates (b0, beta, lam)."""

    piston_area: float
    total_mass: float
    air_compliance: float
    spool_time_constant: float | None

    @property
    def stiffness(self) -> float:
        """A_p^2/(C_air M_T), 1/s^2: the air-spring term of the denominator (eq. 4.7)."""
        return self.piston_area**2 / (self.air_compliance * self.total_mass)

    @property
    def to_physical(self) -> np.ndarray:
        """Factors taking (b0, beta, lam) to (G_o, B_o, C_1)."""
        return np.array(
            [self.air_compliance * self.total_mass, self.total_mass, self.air_compliance]
        )

    def spool_lag(self, s: np.ndarray) -> np.ndarray:
        """1/(1 + sT), the spool's first-order lag (eq. 4.6 over eq. 4.7); 1 without spool."""
        if self.spool_time_constant is None:
            return np.ones_like(s)
        return 1.0 / (1.0 + s * self.spool_time_constant)

    def quadratic(self, rates: np.ndarray) -> np.ndarray:
        """[1, a1, a0] of the second-order denominator of eq. 4.7."""
        _, beta, lam = rates
        return np.array([1.0, beta + lam, beta * lam + self.stiffness])

    def response(self, rates: np.ndarray, s: np.ndarray) -> np.ndarray:
        """v/I at the complex frequencies ``s``, (m/s)/A (eq. 4.7, or eq. 4.6 with T)."""
        return rates[0] / np.polyval(self.quadratic(rates), s) * self.spool_lag(s)

    def jacobian(self, rates: np.ndarray, s: np.ndarray) -> np.ndarray:
        """d(v/I)/d(b0, beta, lam) at ``s``, shape (len(s), 3)."""
        b0, beta, lam = rates
        quadratic = np.polyval(self.quadratic(rates), s)
        unit_gain = self.spool_lag(s) / quadratic  # v/I per unit b0, also fine at b0 -> 0
        h = b0 * unit_gain
        return np.column_stack([unit_gain, -h * (s + lam) / quadratic, -h * (s + beta) / quadratic])


@dataclass(frozen=True)
class FrequencyResponseFit:
    """The linear model v/I fitted to a frequency response; all values SI.

    ``covariance`` is over ``free_parameters`` in that order (units of
    :data:`PARAMETER_UNITS`); a parameter held fixed has a standard error of 0.0.
    """

    flow_gain: float
    damping: float
    leakage: float
    flow_gain_std: float
    damping_std: float
    leakage_std: float
    covariance: np.ndarray = field(compare=False, repr=False)
    free_parameters: tuple[str, ...]
    piston_area: float
    total_mass: float
    air_compliance: float
    spool_time_constant: float | None
    order: int
    rms_relative_error: float
    points: int
    label: str = ""

    @property
    def _model(self) -> _LinearModel:
        return _LinearModel(
            self.piston_area, self.total_mass, self.air_compliance, self.spool_time_constant
        )

    @property
    def _rates(self) -> np.ndarray:
        values = np.array([self.flow_gain, self.damping, self.leakage])
        return values / self._model.to_physical

    @property
    def numerator(self) -> np.ndarray:
        """Numerator of v/I, highest power first: [G_o/(C_air M_T)] (4.7), or over T (4.6)."""
        b0 = self._rates[0]
        if self.spool_time_constant is None:
            return np.array([b0])
        return np.array([b0 / self.spool_time_constant])

    @property
    def denominator(self) -> np.ndarray:
        """Denominator of v/I, highest power first: eq. 4.7's quadratic, times (s + 1/T) (4.6)."""
        quadratic = self._model.quadratic(self._rates)
        if self.spool_time_constant is None:
            return quadratic
        return np.polymul([1.0, 1.0 / self.spool_time_constant], quadratic)

    @property
    def poles(self) -> np.ndarray:
        """Open-loop poles, rad/s: the second-order pair (Fig. 4-6), then -1/T if order 3."""
        _, a1, a0 = self._model.quadratic(self._rates)
        root = np.sqrt(complex(a1**2 / 4.0 - a0))
        pair = [-a1 / 2.0 + root, -a1 / 2.0 - root]
        if self.spool_time_constant is not None:
            pair.append(complex(-1.0 / self.spool_time_constant))
        return np.array(pair, dtype=complex)

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency of the second-order pair, sqrt(a0), rad/s."""
        return math.sqrt(self._model.quadratic(self._rates)[2])

    @property
    def damping_ratio(self) -> float:
        """Damping ratio of the second-order pair, a1 / (2 sqrt(a0))."""
        _, a1, a0 = self._model.quadratic(self._rates)
        return float(a1 / (2.0 * math.sqrt(a0)))

    def transfer_function(self) -> control.TransferFunction:
        """The fitted v/I as a python-control transfer function, current [A] to velocity [m/s]."""
        return control.tf(self.numerator, self.denominator, inputs="current", outputs="velocity")

    def response(self, frequency_hz: np.ndarray | float) -> np.ndarray:
        """The fitted v/I at ``frequency_hz`` [Hz], complex (m/s)/A."""
        s = 2j * np.pi * np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        return self._model.response(self._rates, s)

    def as_dict(self) -> dict:
        """The fit as plain SI numbers, JSON-ready: values with std and unit, poles, known."""
        fitted = {
            name: {
                "value": getattr(self, name),
                "std": getattr(self, f"{name}_std"),
                "unit": PARAMETER_UNITS[name],
                "free": name in self.free_parameters,
            }
            for name in _NAMES
        }
        known = {
            name: {"value": getattr(self, name), "unit": unit}
            for name, unit in _KNOWN_UNITS.items()
            if getattr(self, name) is not None
        }
        return {
            "label": self.label,
            "order": self.order,
            "equation": "4.6" if self.order == 3 else "4.7",
            "parameters": fitted,
            "known": known,
            "covariance": {
                "parameters": list(self.free_parameters),
                "matrix": self.covariance.tolist(),
            },
            "poles": {
                "value": [[float(p.real), float(p.imag)] for p in self.poles],
                "unit": "rad/s",
            },
            "natural_frequency": {"value": self.natural_frequency, "unit": "rad/s"},
            "damping_ratio": float(self.damping_ratio),
            "rms_relative_error": self.rms_relative_error,
            "points": self.points,
        }


def fit_velocity_response(
    data: FrequencyResponseData,
    *,
    piston_area: float,
    total_mass: float,
    air_compliance: float,
    spool_time_constant: float | None = None,
    fit_leakage: bool = False,
    weights: np.ndarray | None = None,
) -> FrequencyResponseFit:
    """Fit eq. 4.7 (or eq. 4.6 when ``spool_time_constant`` is given) to ``data``.

    Free: G_o [m^5/(s A)] and B_o [N s/m], plus C_1 [m^5/(N s)] with ``fit_leakage`` (else
    C_1 = 0 as in Table 4-I). A Sanathanan-Koerner iteration of the rational model gives the
    start; bounded non-linear least squares (G_o > 0, B_o >= 0, C_1 >= 0) refines it. Standard
    errors come from s^2 (J^T J)^-1 with s^2 = SSR/(2N - p); at an active bound they are only
    indicative.

    Parameters
    ----------
    data : FrequencyResponseData
        The measured response, from :func:`read_frequency_response`.
    piston_area : float
        A_p, m^2 (known).
    total_mass : float
        M_T, kg (known).
    air_compliance : float
        C_air, m^5/N (known).
    spool_time_constant : float, optional
        T, s; None (default): no spool dynamics, second order.
    fit_leakage : bool, optional
        Fit C_1 too (default False: C_1 = 0).
    weights : numpy.ndarray, optional
        One >= 0 per frequency (default 1), multiplying the relative residuals
        (H_model - H_data)/|H_data|.

    Returns
    -------
    FrequencyResponseFit
        The fitted G_o, B_o, C_1 with their standard errors and covariance, the known values,
        the model's order and the rms relative error.

    Raises
    ------
    ParameterError
        For data that is no FrequencyResponseData, a bad known value or weight, too few
        weighted points, a response of the wrong sign, parameters the data cannot tell apart,
        or a model that fits no better than zero (rms relative error >= 1).
    """
    if not isinstance(data, FrequencyResponseData):
        raise ParameterError(
            "data", type(data).__name__,
            "must be a FrequencyResponseData (read_frequency_response reads one from a CSV)",
        )
    model = _known_model(piston_area, total_mass, air_compliance, spool_time_constant)
    free = [0, 1, 2] if fit_leakage else [0, 1]
    weight = _checked_weights(weights, data, len(free))
    s = 2j * np.pi * data.frequency
    start = _linear_start(model, s, data.response, weight, bool(fit_leakage))
    rates, jacobian, ssr = _refine(model, s, data.response, weight, start, free)
    return _result(model, data, weight, free, rates, _covariance(jacobian, ssr, weight, free))


def _known_model(
    piston_area: float, total_mass: float, air_compliance: float, spool: float | None
) -> _LinearModel:
    return _LinearModel(
        _positive("piston_area", piston_area, "m^2"),
        _positive("total_mass", total_mass, "kg"),
        _positive("air_compliance", air_compliance, "m^5/N"),
        None if spool is None else _positive("spool_time_constant", spool, "s"),
    )


def _result(
    model: _LinearModel, data: FrequencyResponseData, weight: np.ndarray, free: list[int],
    rates: np.ndarray, covariance_rates: np.ndarray,
) -> FrequencyResponseFit:
    """The fit in physical units, its covariance mapped from the rates (a diagonal scaling)."""
    scale = model.to_physical[free]
    covariance = covariance_rates * np.outer(scale, scale)
    std = np.zeros(3)
    std[free] = np.sqrt(np.diag(covariance))
    used = weight > 0.0
    s = 2j * np.pi * data.frequency[used]
    relative = (model.response(rates, s) - data.response[used]) / np.abs(data.response[used])
    rms = float(np.sqrt(np.mean(np.abs(relative) ** 2)))
    _check_quality(rms, data)
    # The three rates' values and their three deviations, in the fields' order.
    return FrequencyResponseFit(  # type: ignore[call-arg]
        *map(float, rates * model.to_physical), *map(float, std),  # type: ignore[arg-type]
        covariance,
        tuple(_NAMES[i] for i in free), model.piston_area, model.total_mass,
        model.air_compliance, model.spool_time_constant,
        2 if model.spool_time_constant is None else 3, rms, int(used.sum()), data.label,
    )


def _positive(name: str, value: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise ParameterError(name, value, f"must be a number in SI, {unit}")
    return positive(name, float(value), f"must be a finite value > 0, {unit}")


def _checked_weights(
    weights: np.ndarray | None, data: FrequencyResponseData, parameters: int
) -> np.ndarray:
    """Weights as an array, one >= 0 per frequency, with enough positive ones to fit."""
    if weights is None:
        return np.ones(data.frequency.size)
    weight = np.asarray(weights, dtype=float)
    if weight.shape != data.frequency.shape:
        raise ParameterError(
            "weights", weight.shape, f"need one weight per frequency, {data.frequency.shape}"
        )
    if not np.all(np.isfinite(weight)) or np.any(weight < 0.0):
        raise ParameterError("weights", weights, "must be finite and >= 0")
    # N complex points give 2N real residuals, but a point per parameter plus one keeps the
    # fit from passing exactly through every point of a noisy response.
    if np.count_nonzero(weight) < parameters + 1:
        raise ParameterError(
            "weights", weights,
            f"need at least {parameters + 1} points of non-zero weight for {parameters} "
            "parameters",
        )
    return weight


def _linear_start(
    model: _LinearModel, s: np.ndarray, h: np.ndarray, weight: np.ndarray, fit_leakage: bool
) -> np.ndarray:
    """Starting rates (b0, beta, lam) from a Sanathanan-Koerner fit of b0/(s^2 + a1 s + a0).

    The known spool lag is divided out first (eq. 4.6 = eq. 4.7 / (1 + sT)). With C_1 held
    at 0, a0 = A_p^2/(C_air M_T) is known and only (b0, a1) are solved for.
    """
    target = h / model.spool_lag(s)
    coefficients = _sanathanan_koerner(s, target, weight, None if fit_leakage else model.stiffness)
    b0, a1, a0 = coefficients
    if not np.all(np.isfinite(coefficients)):
        raise ParameterError(
            "response", coefficients.tolist(), "no rational fit of eq. 4.7 exists for these data"
        )
    if b0 <= 0.0:
        raise ParameterError(
            "response", f"G_o/(C_air M_T) estimate {b0:.3g} (m/s)/A/s^2",
            "G_o must be > 0: a low-frequency phase near 180 deg means the current or the "
            "velocity has the wrong sign (reverse one); otherwise the data are not eq. 4.7",
        )
    return np.array([b0, *_split_damping(a1, a0 - model.stiffness)])


def _sanathanan_koerner(
    s: np.ndarray, h: np.ndarray, weight: np.ndarray, a0: float | None
) -> np.ndarray:
    """[b0, a1, a0] of b0/(s^2 + a1 s + a0) fitted to ``h`` (a0 held when given).

    Each pass solves the linear problem b0 - (a1 s + a0) h = s^2 h, each row divided by the
    previous pass's |denominator| (so the error tends to the output error) and by |h| (so it
    is relative, as in the final fit).
    """
    denominator = np.ones_like(s)
    coefficients = np.zeros(3)
    for _ in range(_SK_ITERATIONS):
        row = weight / (np.abs(denominator) * np.abs(h))
        if not np.all(np.isfinite(row)):
            break  # a pole exactly on a data frequency: keep the last finite pass
        columns = [np.ones_like(h), -s * h] + ([] if a0 is not None else [-h])
        rhs = (s**2 + (0.0 if a0 is None else a0)) * h
        solution = _weighted_solve(np.column_stack(columns), rhs, row)
        previous = coefficients
        coefficients = np.array([*solution[:2], solution[2] if a0 is None else a0])
        denominator = np.polyval([1.0, *coefficients[1:]], s)
        if np.allclose(coefficients, previous, rtol=_SK_TOLERANCE, atol=0.0):
            break
    return coefficients


def _weighted_solve(matrix: np.ndarray, rhs: np.ndarray, row: np.ndarray) -> np.ndarray:
    """Real least-squares solution of ``row * (matrix x - rhs) = 0`` (complex rows split)."""
    a = matrix * row[:, None]
    b = rhs * row
    a_real = np.vstack([a.real, a.imag])
    b_real = np.concatenate([b.real, b.imag])
    # Columns differ by orders of magnitude (s h against 1); normalising keeps lstsq honest.
    norms = np.linalg.norm(a_real, axis=0)
    norms[norms == 0.0] = 1.0
    try:
        solution, *_ = np.linalg.lstsq(a_real / norms, b_real, rcond=None)
    except np.linalg.LinAlgError as exc:
        raise ParameterError("response", str(exc), "no rational fit of eq. 4.7 exists") from exc
    return solution / norms


def _split_damping(a1: float, product: float) -> tuple[float, float]:
    """(beta, lam) >= 0 with beta + lam = a1 and beta lam = product, damping dominating.

    Where no such pair exists (product <= 0, or complex roots) the start is beta = a1 (at
    least 0), lam = 0: the thesis's C_1 = 0, off the mirror line beta = lam.
    """
    discriminant = a1**2 - 4.0 * product
    if product <= 0.0 or discriminant <= 0.0 or a1 <= 0.0:
        return max(a1, 0.0), 0.0
    root = math.sqrt(discriminant)
    return (a1 + root) / 2.0, (a1 - root) / 2.0


def _refine(
    model: _LinearModel, s: np.ndarray, h: np.ndarray, weight: np.ndarray,
    start: np.ndarray, free: list[int],
) -> tuple[np.ndarray, np.ndarray, float]:
    """Bounded least squares on the free rates; returns rates, Jacobian (free) and SSR."""
    scale = weight / np.abs(h)

    def rates_of(x: np.ndarray) -> np.ndarray:
        rates = np.zeros(3)
        rates[free] = x
        return rates

    def residuals(x: np.ndarray) -> np.ndarray:
        error = (model.response(rates_of(x), s) - h) * scale
        return np.concatenate([error.real, error.imag])

    def jacobian(x: np.ndarray) -> np.ndarray:
        return _stack(model.jacobian(rates_of(x), s)[:, free] * scale[:, None])

    try:
        # Tolerances near round-off: a noise-free response must come back to 1e-6 and better.
        solution = least_squares(
            residuals, start[free], jac=jacobian, bounds=(0.0, np.inf), x_scale="jac",
            ftol=1e-14, xtol=1e-14, gtol=1e-14, method="trf",
        )
    except ValueError as exc:  # scipy's word for residuals that are not finite at the start
        raise ParameterError(
            "response", str(exc), "eq. 4.7 cannot be evaluated at the starting parameters"
        ) from exc
    if solution.status <= 0 or solution.x[0] <= 0.0:
        raise ParameterError(
            "response", solution.message,
            "the least-squares fit did not converge to G_o > 0; check the data's sign and units",
        )
    rates = rates_of(solution.x)
    if rates[2] > rates[1]:
        # The mirror solution (beta <-> lam) has the same response; report damping dominant.
        rates[1], rates[2] = rates[2], rates[1]
    ssr = float(np.sum(residuals(rates[free]) ** 2))
    return rates, jacobian(rates[free]), ssr


def _stack(complex_rows: np.ndarray) -> np.ndarray:
    return np.vstack([complex_rows.real, complex_rows.imag])


def _covariance(
    jacobian: np.ndarray, ssr: float, weight: np.ndarray, free: list[int]
) -> np.ndarray:
    """s^2 (J^T J)^-1 with s^2 = SSR/(2N - p) over the N weighted points; raises if the
    parameters cannot be told apart."""
    dof = 2 * np.count_nonzero(weight) - len(free)
    norms = np.linalg.norm(jacobian, axis=0)
    if np.any(norms == 0.0):
        raise ParameterError(
            "fit", [_NAMES[i] for i in free], "a parameter has no effect on the response"
        )
    _, singular, vt = np.linalg.svd(jacobian / norms, full_matrices=False)
    if singular[-1] < _RANK_TOLERANCE * singular[0]:
        raise ParameterError(
            "fit", [_NAMES[i] for i in free],
            "the data cannot tell these parameters apart (B_o/M_T and C_1/C_air are "
            "interchangeable in v/I); fit with fit_leakage=False",
        )
    inverse = (vt.T / singular**2) @ vt
    return ssr / dof * inverse / np.outer(norms, norms)


def _check_quality(rms: float, data: FrequencyResponseData) -> None:
    # A model that is identically zero has a relative error of exactly 1 at every point;
    # a fit no better than that describes nothing in the data.
    if not math.isfinite(rms) or rms >= 1.0:
        raise ParameterError(
            "response", data.label or "data",
            f"the fitted model misses the data by {rms:.3g} rms relative error; check the "
            "known A_p, M_T, C_air, T and the data's units and sign",
        )
