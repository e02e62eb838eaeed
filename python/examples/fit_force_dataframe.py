"""Fit a muscle's blocked-force surface F(c, p) from a pandas DataFrame (thesis Eq. 4.17).

What: reads a blocked-force CSV into a pandas DataFrame, fits the force surface with
``pamkit.calib.fit_force(df, terms=...)`` (the same fit as ``pamkit calib fit-force``), prints
R², RMSE, the largest error and the coefficients (SI and thesis units: c in cm, p in kPa gauge),
and optionally plots measured against fitted force.

Why: it shows that calibration data can be cleaned, filtered or merged in pandas and handed to
pamkit directly, without writing a CSV for the CLI. The columns are pamkit's CSV columns: a
name and a unit (``pressure_kPa`` — plain kPa/psi are gauge —, ``contraction_cm`` or
``contraction_mm``, ``force_N``); other columns (time_s, sensor voltages) are ignored.

Run:

    pamkit calib synth --out bench             # synthetic bench data, incl. bench/mesh_blocked_force.csv
    python python/examples/fit_force_dataframe.py bench/mesh_blocked_force.csv
    python python/examples/fit_force_dataframe.py bench/mesh_blocked_force.csv --terms eq4.17
    python python/examples/fit_force_dataframe.py bench/mesh_blocked_force.csv --max-pressure 400 \\
        --plot force_fit.png
    python python/examples/fit_force_dataframe.py bench/muscle1_blocked_force.csv   # a sensorized muscle

(``pamkit`` is the CLI binary: ``cargo run --release -q -- calib synth --out bench`` from the
repository, or target/release/pamkit.) Without a path the script only prints these steps.
``--plot`` needs matplotlib (``pip install matplotlib``).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

import pamkit

HOW_TO = """\
No blocked-force CSV given. Make synthetic bench data with the pamkit CLI, then pass a file:

    pamkit calib synth --out bench      # or: cargo run --release -q -- calib synth --out bench
    python {script} bench/mesh_blocked_force.csv

bench/mesh_blocked_force.csv has columns pressure_kPa, contraction_cm, force_N;
bench/muscle<N>_blocked_force.csv add time_s and the sensor voltages (ignored by the fit)."""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", nargs="?", help="blocked-force CSV (e.g. bench/mesh_blocked_force.csv)")
    ap.add_argument("--terms", default="cubic",
                    help='"cubic" (default), "eq4.17", "I,J", "tensor I,J" or digit pairs "00 10 01 ..."')
    ap.add_argument("--max-pressure", type=float, default=None, metavar="KPA",
                    help="keep only rows at or below this gauge pressure, kPa (a pandas filter; needs pressure_kPa)")
    ap.add_argument("--plot", default=None, metavar="PNG", help="save measured vs fitted force to this PNG")
    args = ap.parse_args()
    if args.csv is None:
        print(HOW_TO.format(script=sys.argv[0]))
        return 0

    df = pd.read_csv(args.csv)
    print(f"{args.csv}: {len(df)} rows, columns {', '.join(df.columns)}")
    if args.max_pressure is not None:
        if "pressure_kPa" not in df.columns:
            print("--max-pressure needs a pressure_kPa column", file=sys.stderr)
            return 2
        df = df[df["pressure_kPa"] <= args.max_pressure]
        print(f"kept {len(df)} rows with pressure_kPa <= {args.max_pressure:g}")

    fit = pamkit.calib.fit_force(df, terms=args.terms)
    m = fit.metrics
    print(f"\n{fit!r}  terms={args.terms!r}")
    print(f"R² = {m['r_squared']:.5f}, RMSE = {m['rmse']:.3f} N, max |error| = {m['max_abs_error']:.3f} N, "
          f"{m['points']} points, {m['parameters']} coefficients, condition {m['condition']:.3g}")
    for w in m["warnings"]:
        print(f"warning: {w}")

    cm_kpa = fit.to_dict()["coefficients_cm_kPa_N"]
    print("\n  i j   coefficient (SI: N / m^i Pa^j)   (c in cm, p in kPa gauge: N / cm^i kPa^j)")
    for (i, j, c_si), (_, _, c_th) in zip(fit.coefficients, cm_kpa):
        print(f"  {i} {j}   {c_si:+.6e}                  {c_th:+.6e}")

    # The data the fit used, in SI (contraction m, gauge pressure Pa), and the surface there.
    d = fit.to_dict()
    c, p, f = (np.asarray(d[k]) for k in ("contraction_m", "pressure_Pa_gauge", "force_N"))
    pred = fit.predict(c, p)
    print(f"\nrecomputed from SurfaceFit.predict: RMSE = {np.sqrt(np.mean((pred - f) ** 2)):.3f} N")
    print(f"data range: contraction {c.min() * 100:.2f}–{c.max() * 100:.2f} cm, "
          f"pressure {p.min() / 1e3:.1f}–{p.max() / 1e3:.1f} kPa gauge, force {f.min():.1f}–{f.max():.1f} N")
    # One point inside the data (a polynomial surface is meaningless far outside it).
    probe_c, probe_p = float(np.median(c)), float(np.median(p))
    print(f"F(c = {probe_c * 100:.3g} cm, p = {probe_p / 1e3:.4g} kPa gauge) = {float(fit.predict(probe_c, probe_p)):.2f} N "
          f"(the data's medians)")

    if args.plot:
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("--plot needs matplotlib (pip install matplotlib): no plot written")
            return 0
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2), layout="constrained")
        a1.scatter(f, pred, s=3, alpha=0.5)
        lim = [min(f.min(), pred.min()), max(f.max(), pred.max())]
        a1.plot(lim, lim, "k--", lw=0.8)
        a1.set_xlabel("measured force (N)")
        a1.set_ylabel("fitted force (N)")
        a1.set_title(f"{args.terms}: R² = {m['r_squared']:.4f}, RMSE = {m['rmse']:.1f} N", fontsize=10)
        sc = a2.scatter(c * 100, f, c=p / 1e3, s=3, cmap="viridis", label="measured")
        step = 100.0 if p.max() > 200e3 else 10.0  # kPa between the fitted lines
        for pk in np.unique(np.round(p / 1e3 / step) * step):
            near = np.abs(p / 1e3 - pk) <= step / 2  # each line only over its pressure band's contractions
            cc = np.linspace(c[near].min(), c[near].max(), 50)
            pm = float(p[near].mean())  # the band's mean pressure, Pa
            a2.plot(cc * 100, fit.predict(cc, pm), color=sc.cmap(sc.norm(pm / 1e3)), lw=1)
        a2.set_xlabel("contraction (cm)")
        a2.set_ylabel("force (N)")
        a2.set_title(f"data (dots) and fitted surface every {step:g} kPa, over the data (lines)", fontsize=10)
        fig.colorbar(sc, ax=a2, label="pressure (kPa gauge)")
        fig.savefig(args.plot, dpi=120)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
