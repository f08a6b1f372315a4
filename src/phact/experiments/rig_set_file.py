"""The identified rig set as a parameter file: thesis1983.toml with the fitted values in place.

``rig_set_text`` writes what ``python -m phact.experiments.rig_calibration --write PATH`` saves
(and ``thesis1983_rig.toml`` is): every fitted value in SI with its uncertainty and the
identification as its source, a [calibration] table for the sine tests' drive amplitude, and
the rig's parts' tables (the two-stage valve, ISO 6358 edges, polytropic chambers, the lines),
each value's source saying where it came from.
"""

from __future__ import annotations

import re
from importlib.resources import files
from typing import TYPE_CHECKING

from phact.lines import LumpedLine
from phact.parameters import ActuatorParameters
from phact.units import si_unit

if TYPE_CHECKING:  # the fit imports this module to write its result, not the other way
    from phact.experiments.rig_calibration import Calibration

FIELD_UNITS = {"viscous_damping": "N*s/m", "damper_discharge_coefficient": ""}
"""The units the set's fitted actuator fields are written in."""

__all__ = ["FIELD_UNITS", "LINE_SOURCES", "rig_set_text"]


def _thesis_text() -> str:
    return files("phact.parameters").joinpath("sets/thesis1983.toml").read_text()


_IDENTIFIED = ("identified (phact.experiments.rig_calibration): fitted jointly so that the "
               "thesis's tests run on the model give Table 4-I's G_o and B_o, the 80 % null "
               "pressure and f_out = 0.82 of Sec. 3.3.5.2, the 8 Hz bandwidth and 20 Hz halting "
               "of Sec. 4.3, the 16 SCFM of Sec. 6.2.1 and Fig. 3-14's position loop at rest")

LINE_SOURCES = {
    "length": "assumed: 1 m between the valve and each cylinder port (the thesis gives no "
              "length; Sec. 4.4.2 blames 'transport delay in the air supply lines'); carried "
              "as an uncertainty over 0.3-3 m (docs/rig.md)",
    "diameter": "assumed: 4 mm bore (6 mm outside) tube, a common size for a valve of 16 SCFM; "
                "carried as an uncertainty over 3-6 mm (docs/rig.md)",
    "segments": "chosen: 2 segments put the first resonance within 3 % of c/(4L) "
                "(docs/model.md)",
    "exponent": "default: adiabatic waves in the line (k = 1.4)",
    "viscosity": "default: air at 15-20 degC",
}


def _entry(value: float | str, unit: str, source: str, sigma: float | None = None) -> str:
    text = value if isinstance(value, str) else f"{f'{value:.6g} {unit}'.strip()}"
    also = "" if sigma is None else f', uncertainty = "{f"{sigma:.2g} {unit}".strip()}"'
    return f'{{ value = "{text}"{also}, source = "{source}" }}'


def _table(name: str, kind: str, rows: list[tuple[str, str]]) -> str:
    return f"\n[{name}]\nkind = \"{kind}\"\n" + "".join(f"{k} = {v}\n" for k, v in rows)


def rig_set_text(calibration: Calibration, base: ActuatorParameters, *, name: str,
                 edge: str) -> str:
    """thesis1983.toml renamed ``name``, with the fitted fields (SI, uncertainty and source)
    in place of the thesis's, a [calibration] table for the drive amplitude, and the rig's
    parts' tables (its valve's edges of kind ``edge``)."""
    text = _thesis_text()
    text = text.replace("# The 1983 MIT thesis rig:", "# The 1983 MIT thesis rig, identified "
                        "(phact.experiments.rig_calibration writes this file):", 1)
    text = text.replace('name = "thesis1983"', f'name = "{name}"')
    text = re.sub(r'description = """\\\n.*?"""', _description(), text, count=1, flags=re.S)
    e, s = calibration.estimates, calibration.sigmas
    for field, unit in FIELD_UNITS.items():
        found = re.search(rf'^{field} = \{{ value = "([^"]+)"', text, flags=re.M)
        was = f"{found.group(1)} in thesis1983" if found else "not in thesis1983"
        entry = f"{field} = " + _entry(e[field], unit, f"{_IDENTIFIED}; was {was}", s[field])
        text = re.sub(rf"^{field} = .*$", lambda _m, row=entry: row, text, count=1, flags=re.M)
    text += ("\n[calibration]\nsine_test_amplitude = "
             + _entry(e["amplitude"] * 1e3, "mA", "identified with the set: the current "
                      "amplitude of the thesis's sine tests (Sec. 4.3), which it does not "
                      "print", s["amplitude"] * 1e3) + "\n")
    pa = "Pa"
    text += _table("valve", "two_stage", [
        ("null_opening", _entry(e["valve.null_opening"], "m", f"{_IDENTIFIED}: each metering "
                                "edge of the spool open at null by this much (Sec. 3.3.5.4: "
                                "'servovalve leakage past the spool near the null position')",
                                s["valve.null_opening"])),
        ("edge", _entry(edge, "", "chosen by the identification: an edge open at null passes "
                        "flow on both sides of it, the doubled flow gain at null Table 4-I "
                        "needs (docs/rig.md)")),
        ("pilot_rated_supply", _entry(base.supply_pressure, pa, "Sec. 6.2.1: the standard "
                                      "valve's pilot is fed from the supply; its lag T (Table "
                                      "4-I) is taken as rated at the thesis's supply, 125 psia")),
        ("pilot_vent_pressure", _entry(base.atmospheric_pressure, pa, "the jet pipe vents to "
                                       "the atmosphere (Table 3-IV p_atm)")),
    ])
    text += _table("orifice", "iso6358", [
        ("sonic_conductance", _entry(e["orifice.sonic_conductance"], "m**3/(s*Pa)",
                                     f"{_IDENTIFIED}: each metering edge at the spool's rated "
                                     "travel w z*", s["orifice.sonic_conductance"])),
        ("critical_pressure_ratio", _entry(e["orifice.critical_pressure_ratio"], "",
                                           _IDENTIFIED, s["orifice.critical_pressure_ratio"])),
        ("subsonic_index", _entry(0.5, "", "ISO 6358:1989's m = 0.5")),
    ])
    text += _table("chamber", "polytropic", [
        ("exponent", _entry(base.heat_capacity_ratio, "", "adiabatic, as eq. 3.16 (k = 1.4, "
                            "Table 3-IV), at the chamber's own pressure (errata item 42)")),
        ("dead_volume", _entry(0.0, "m**3", "none beyond V* +- A_p x: the line holds its own")),
    ])
    line = calibration.line
    if isinstance(line, LumpedLine):
        rows = []
        for key in ("length", "diameter", "segments", "exponent", "viscosity"):
            spec = next(k for k in type(line).KEYS if k.name == key)
            unit = si_unit(spec.quantity.dimension) if spec.quantity else ""
            rows.append((key, _entry(float(getattr(line, spec.target)), unit,
                                     LINE_SOURCES[key])))
        text += _table("line", "lumped", rows)
    return text


def _description() -> str:
    return ('description = """\\\nThe 1983 thesis\'s rig identified: thesis1983 with the '
            "rig's two-stage servovalve (its spool open at null, ISO 6358 edges), chambers at "
            "their own pressure and lines, identified jointly from Table 4-I, Secs. 3.3.5.2, "
            '4.3 and 6.2.1 (phact.experiments.rig_calibration; docs/rig.md)."""')
