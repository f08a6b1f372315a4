"""Simulation results: time series of every state and force, with units, and their exports."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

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
    """CSV column ``quantity_unit`` in SI, e.g. ``velocity_m_per_s``."""
    suffix = _UNIT_SUFFIX.get(unit, unit.replace("/", "_per_").lower())
    return f"{name}_{suffix}" if suffix else name


@dataclass(frozen=True)
class SimulationResult:
    """Recorded channels (SI) of one run; ``result["velocity"]`` gives a NumPy array."""

    channels: dict[str, np.ndarray]
    units: dict[str, str]
    simulation: object = field(default=None, repr=False, compare=False)
    solver: object = field(default=None, repr=False, compare=False)

    @classmethod
    def from_rows(cls, rows, names, units, simulation=None, solver=None) -> SimulationResult:
        """Build from an (n_samples, n_channels) array of recorded outputs."""
        channels = {name: np.array(rows[:, i]) for i, name in enumerate(names)}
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
        frame.to_csv(path, index=False, float_format="%.9g")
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
