"""Design studies (thesis ch. 6): parameter sweeps and particle swarms over the jumping robot's
design, and the knee-exoskeleton lever study, as ``pamkit design`` runs them.

>>> import pamkit
>>> sweep = pamkit.design.sweep("stiffness", points=11, progress=lambda done, total: None)
>>> sweep["columns"]["jump_height_m"].max()
"""

from __future__ import annotations

import csv
import io
from typing import Any, Callable, Optional

import numpy as np

from . import _pamkit

#: The built-in sweep studies.
SWEEPS = ("stiffness", "timing", "pulley")
#: The built-in swarm studies.
SWARMS = ("cam", "combined")

Progress = Optional[Callable[[int, int], Any]]


def _table(text: str) -> dict[str, Any]:
    """A CSV table as a dict of float64 arrays (its header's names)."""
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    return {h: np.array([float(r[k]) if r[k] != "" else np.nan for r in body]) for k, h in enumerate(header)}


def sweep(study: str, points: int = 21, progress: Progress = None) -> dict[str, Any]:
    """A built-in sweep: "stiffness" (hip × knee tendon stiffness, Fig. 6.7), "timing" (hip
    activation offset, Fig. 6.10) or "pulley" (pulley radius, Fig. 6.15), ``points`` per axis.
    ``progress(done, total)`` is called after each batch of jumps; Ctrl-C stops the study.
    Returns ``columns`` (the CLI's CSV as arrays), ``csv`` (its text) and ``findings``.

    >>> s = pamkit.design.sweep("pulley", points=5)
    >>> s["columns"]["jump_height_m"]
    """
    out = _pamkit.design_sweep(study, points, progress)
    out["columns"] = _table(out["csv"])
    return out


def pso(
    study: Any,
    particles: Optional[int] = None,
    iterations: Optional[int] = None,
    seed: Optional[int] = None,
    progress: Progress = None,
) -> dict[str, Any]:
    """A particle swarm: a study file (path or TOML text), a dict in the study file's form, or
    the built-in "cam" (Table 6.1) or "combined" (§6.3.3) study. ``particles``, ``iterations``
    and ``seed`` override the study's swarm settings; ``progress(iteration, iterations)`` is
    called after each iteration. The same seed gives the same result on any thread count.

    >>> best = pamkit.design.pso({"variable": [{"parameter": "pulley_radius", "joints": "all",
    ...                                         "min": "1 cm", "max": "4 cm"}],
    ...                           "swarm": {"particles": 20, "iterations": 5}})
    >>> best["best"]["jump_height_m"]
    """
    return _pamkit.design_pso(study, particles, iterations, seed, progress)


def knee_exo(pressure: str = "150 kPa") -> dict[str, Any]:
    """The knee exoskeleton's assistance torque against flexion for a pulley and levers at several
    mounting angles and lengths (thesis §6.1, Fig. 6.4), at a muscle pressure (gauge unless
    absolute).

    >>> exo = pamkit.design.knee_exo("150 kPa")
    >>> exo["best"]["design"]
    """
    return _pamkit.design_knee_exo(pressure)
