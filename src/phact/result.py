"""Simulation results: time series of every state and force, summaries of many runs, exports."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from phact.files import atomic_path

_UNIT_SUFFIX = {
    "s": "s",
    "m": "m",
    "m/s": "m_per_s",
    "Pa": "pa",
    "A": "a",
    "N": "n",
    "": "",
}


def column_name(name: str, unit: str) -> str:
    """CSV column ``quantity_unit`` in SI, e.g. ``velocity_m_per_s``, ``damping_n_s_per_m``,
    ``piston_area_m2`` (a plain identifier for any unit pint writes)."""
    suffix = _UNIT_SUFFIX.get(unit)
    if suffix is None:
        suffix = unit.replace("**", "").replace("/", "_per_").replace("*", "_").lower()
        suffix = "".join(c for c in suffix if c.isalnum() or c == "_")
    return f"{name}_{suffix}" if suffix else name


@dataclass(frozen=True)
class SimulationResult:
    """Recorded channels (SI) of one run; ``result["velocity"]`` gives a NumPy array.

    Attributes
    ----------
    channels : dict of str to numpy.ndarray
        Each recorded channel's samples, SI, by name (``time`` in s first).
    units : dict of str to str
        Each channel's SI unit.
    simulation : Simulation or None
        The simulation that ran it (None: built from rows alone).
    solver : Solver or None
        The solver it ran with.
    """

    channels: dict[str, np.ndarray]
    units: dict[str, str]
    # The Simulation that ran it (phact.simulation, a layer above this one: named, not imported).
    simulation: Any = field(default=None, repr=False, compare=False)
    solver: object = field(default=None, repr=False, compare=False)

    @classmethod
    def from_rows(cls, rows: np.ndarray, names: Sequence[str], units: Sequence[str],
                  simulation: Any = None, solver: object = None) -> SimulationResult:
        """Build from an (n_samples, n_channels) array of recorded outputs."""
        # One copy, channel by channel contiguous: each channel a row of it.
        columns = np.array(np.asarray(rows).T, order="C")
        channels = {name: columns[i] for i, name in enumerate(names)}
        return cls(channels, dict(zip(names, units, strict=True)), simulation, solver)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    @property
    def time(self) -> np.ndarray:
        """Sample times, s."""
        return self.channels["time"]

    def to_dataframe(self) -> pd.DataFrame:
        """All channels as a DataFrame with ``quantity_unit`` SI column names."""
        return pd.DataFrame(
            {column_name(n, self.units[n]): v for n, v in self.channels.items()}
        )

    def to_csv(self, path: str | Path, dimensionless: bool = False) -> Path:
        """Write all channels to ``path`` as CSV (SI, ``quantity_unit`` headers); with
        ``dimensionless``, the Table 3-I variables follow as extra columns."""
        path = Path(path)
        frame = self.to_dataframe()
        if dimensionless:
            frame = pd.concat([frame, self.dimensionless()], axis=1)
        with atomic_path(path) as partial:  # whole or not at all
            frame.to_csv(partial, index=False, float_format="%.9g")
        return path

    def dimensionless(self) -> pd.DataFrame:
        """The run in the dimensionless variables of Table 3-I (tau, s_x, s_v, p_L, ...)."""
        from phact.parameters.reference import reference_variables

        ref = reference_variables(self.simulation.actuator)
        force = ref.force
        c = self.channels
        return pd.DataFrame(
            {
                "tau": c["time"] * ref.natural_frequency,
                "s_x": c["position"] / ref.position,
                "s_v": c["velocity"] / ref.velocity,
                "p_L": c["pressure_left"] / ref.pressure,
                "p_R": c["pressure_right"] / ref.pressure,
                "a_s": c["spool_position"] / ref.spool_position,
                "i_s": c["current"] / ref.current,
                "f_piston": c["piston_force"] / force,
                "f_sensor": c["sensor_force"] / force,
                "f_coul": c["friction_force"] / force,
            }
        )


@dataclass(frozen=True)
class SummaryTable:
    """The summaries of many runs, one row each: SI columns named ``quantity_unit``.

    ``table["peak_abs_position_m"]`` gives a NumPy array over the runs; ``statuses`` says how
    each run ended in words (``ok``, ``end stop`` if the ram met one, or the failure that
    stopped it); ``to_dataframe()`` and ``to_csv()`` give every column.
    """

    columns: dict[str, np.ndarray]
    status_words: dict[float, str] = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    @property
    def statuses(self) -> list[str]:
        """How each run ended, in words."""
        words = []
        for code, stop in zip(self.columns["status"], self.columns["end_stop"], strict=True):
            if code == 0.0:
                words.append("end stop" if stop == 1.0 else "ok")
            else:
                words.append(self.status_words.get(float(code), f"failed ({code:g})"))
        return words

    def to_dataframe(self) -> pd.DataFrame:
        """Every column, with ``status`` in words and ``steps`` as an integer."""
        frame = pd.DataFrame({n: v for n, v in self.columns.items() if n != "status"})
        frame["steps"] = frame["steps"].astype("int64")
        frame["end_stop"] = frame["end_stop"].astype(bool)
        frame["status"] = self.statuses
        return frame

    def to_csv(self, path: str | Path) -> Path:
        """Write every column to ``path`` as CSV (SI, ``quantity_unit`` headers)."""
        path = Path(path)
        with atomic_path(path) as partial:  # whole or not at all
            self.to_dataframe().to_csv(partial, index=False, float_format="%.9g")
        return path
