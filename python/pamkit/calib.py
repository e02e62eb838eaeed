"""Calibration and estimation (thesis ch. 2–3): fit force, volume and sensor models to test
data, and estimate a 2-DOF arm's state from its muscles' sensors.

Data come as a pandas DataFrame, a dict of arrays, or a CSV path, with the columns pamkit's CSV
files use: a name and a unit, e.g. ``pressure_kPa`` (plain kPa/psi are gauge), ``contraction_mm``,
``force_N``, ``volume_cm3``, ``length_sensor_V``.

>>> import pandas as pd, pamkit
>>> df = pd.read_csv("bench/mesh_blocked_force.csv")  # from `pamkit calib synth --out bench`
>>> fit = pamkit.calib.fit_force(df, terms="eq4.17")
>>> fit.metrics["r_squared"] > 0.99
"""

from __future__ import annotations

import csv
import os
from typing import Any, Mapping

import numpy as np
import numpy.typing as npt

from . import _pamkit
from ._pamkit import InputError


def _columns(data: Any) -> list[tuple[str, list[float]]]:
    """(header, values) pairs from a DataFrame, a mapping of arrays, or a CSV path."""
    if isinstance(data, (str, os.PathLike)):
        path = os.fspath(data)
        try:
            with open(path, newline="") as f:
                rows = list(csv.reader(f))
        except OSError as e:
            raise _pamkit.FileError(f"cannot read {path}: {e}") from e
        if not rows:
            raise _pamkit.FileError(f"{path}: the file is empty: expected a header row")
        header, body = rows[0], rows[1:]
        cols: list[tuple[str, list[float]]] = []
        for k, name in enumerate(header):
            values = []
            for r, row in enumerate(body, start=2):
                try:
                    values.append(float(row[k]))
                except (ValueError, IndexError) as e:
                    raise _pamkit.FileError(f"{path}: line {r}, column {name}: expected a number") from e
            cols.append((name.strip(), values))
        return cols
    if hasattr(data, "columns") and hasattr(data, "__getitem__") and not isinstance(data, Mapping):
        return [(str(c), np.asarray(data[c], dtype=np.float64).tolist()) for c in data.columns]
    if isinstance(data, Mapping):
        return [(str(k), np.asarray(v, dtype=np.float64).tolist()) for k, v in data.items()]
    raise InputError(f"data: expected a DataFrame, a dict of arrays or a CSV path, got {type(data).__name__}")


class SurfaceFit:
    """A fitted polynomial surface z = Σ c·xⁱ·yʲ in SI units, with its quality metrics."""

    def __init__(self, result: dict[str, Any]):
        self._result = result
        #: [(i, j, coefficient)] in SI.
        self.coefficients = [tuple(t) for t in result["coefficients_SI"]]
        #: R², RMSE, largest error, condition number and warnings.
        self.metrics = result["metrics"]

    def predict(self, x: npt.ArrayLike, y: npt.ArrayLike) -> Any:
        """The surface at x, y (arrays or numbers, SI)."""
        x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
        return sum(c * x**i * y**j for i, j, c in self.coefficients)

    def to_dict(self) -> dict[str, Any]:
        """Everything the fit returned (coefficients in SI and thesis units, metrics, data)."""
        return dict(self._result)

    def __repr__(self) -> str:
        return f"SurfaceFit({len(self.coefficients)} terms, R² = {self.metrics['r_squared']:.5f})"


def fit_force(data: Any, terms: str = "cubic") -> SurfaceFit:
    """Fit the blocked-force surface F(c, p_gauge) as ``pamkit calib fit-force`` does.

    ``terms``: "cubic" (all cⁱpʲ with i+j ≤ 3), "eq4.17" (thesis), "I,J", "tensor I,J" or digit
    pairs "00 10 01 …". ``predict(contraction_m, pressure_Pa_gauge)`` gives newtons.

    >>> fit = pamkit.calib.fit_force({"pressure_kPa": p, "contraction_mm": c, "force_N": f})
    >>> fit.predict(0.01, 300e3)
    """
    name = os.fspath(data) if isinstance(data, (str, os.PathLike)) else "DataFrame"
    return SurfaceFit(_pamkit.fit_force(_columns(data), terms, name))


class CurveFit:
    """A fitted polynomial y = Σ cₖ·xᵏ in SI units, with its quality metrics."""

    def __init__(self, result: dict[str, Any]):
        self._result = result
        #: Coefficients c₀, c₁, … in SI.
        self.coefficients = list(result["coefficients_SI"])
        #: R², RMSE, largest error, condition number and warnings.
        self.metrics = result["metrics"]

    def predict(self, x: npt.ArrayLike) -> Any:
        """The curve at x (array or number, SI)."""
        x = np.asarray(x, dtype=np.float64)
        return sum(c * x**k for k, c in enumerate(self.coefficients))

    def to_dict(self) -> dict[str, Any]:
        """Everything the fit returned."""
        return dict(self._result)

    def __repr__(self) -> str:
        return f"CurveFit(degree {len(self.coefficients) - 1}, R² = {self.metrics['r_squared']:.5f})"


def fit_volume(data: Any, degree: int = 3) -> CurveFit:
    """Fit the muscle volume V(c) as ``pamkit calib fit-volume`` does (thesis Table 4.1: cubic).

    >>> v = pamkit.calib.fit_volume({"contraction_cm": c, "volume_cm3": v})
    >>> v.predict(0.02)  # m³ at 2 cm contraction
    """
    name = os.fspath(data) if isinstance(data, (str, os.PathLike)) else "DataFrame"
    return CurveFit(_pamkit.fit_volume(_columns(data), degree, name))


def fit_sensor(muscles: Mapping[str, Any], terms: str = "3,3") -> dict[str, Any]:
    """Fit each sensorized muscle's contraction and force from its length- and pressure-sensor
    voltages, as ``pamkit calib fit-sensor`` (thesis §3.1.4). ``muscles`` maps a muscle name to
    its data (columns length_sensor_V, pressure_sensor_V, contraction_<unit>, force_<unit>).
    Returns the metrics per muscle and ``calibration_toml``, the calibration file's text for
    :func:`estimate_arm`.

    >>> cal = pamkit.calib.fit_sensor({"m1": df1, "m2": df2, "m3": df3, "m4": df4})
    >>> cal["muscles"]["m1"]["force"]["r_squared"]
    """
    return _pamkit.fit_sensor([(str(k), _columns(v)) for k, v in muscles.items()], terms)


def estimate_arm(
    log: Any,
    calibration: str,
    arm: str | None = None,
    baseline: float = 5.0,
    smooth: int = 100,
    baseline_forces: bool = True,
) -> dict[str, Any]:
    """The 2-DOF arm's joint angles, end-effector position, torques and forces from a sensor log,
    as ``pamkit estimate arm`` (thesis §3.2). ``calibration`` is a calibration file's path or
    text (``fit_sensor(...)["calibration_toml"]``); ``arm`` an arm file's path or text (default
    the built-in arm); ``baseline`` the nominal-pose window, s. Returns a dict of float64 arrays.

    >>> est = pamkit.calib.estimate_arm("arm_log.csv", cal["calibration_toml"])
    >>> est["q1_rad"][:5]
    """

    def text(x: str) -> str:
        if os.path.exists(x):
            with open(x) as f:
                return f.read()
        return x

    arm_text = None if arm is None else text(arm)
    return _pamkit.estimate_arm(_columns(log), text(calibration), arm_text, float(baseline), smooth, baseline_forces)
