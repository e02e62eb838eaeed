"""Thesis Fig. 6.7: jump height over hip × knee series-tendon stiffness (10–10,000 N/cm).

What: sweeps the hip and knee tendon stiffness of the built-in jumping robot on a log grid
(``--points`` × ``--points``, default 21 × 21 = 441 jumps), runs every jump in one
``pamkit.simulate_batch`` call (a list of robots from ``Robot.with_tendon_stiffness`` and one
scenario), prints the highest point and the thesis' four Fig. 6.7 findings, and saves a filled
contour with log axes (x = hip, y = knee, N/cm) as a PNG.

Why: it shows the Python face of the design-study workflow: build many robot variants cheaply,
hand them to the parallel, GIL-free batch simulator, and get numpy arrays back.

Run (from the repository root, in an environment with pamkit installed):

    python python/examples/stiffness_contour.py                      # 21 × 21, stiffness_contour.png
    python python/examples/stiffness_contour.py --points 5 --out /tmp/fig6_7.png
    python python/examples/stiffness_contour.py --check              # compare with the CLI's study
    python python/examples/stiffness_contour.py --setup default      # the plain default jump

matplotlib is optional (``pip install matplotlib``); without it the script says so, skips the
PNG and still prints the best point and the findings.

The set-up (``--setup thesis``, the default) mimics ``pamkit design stiffness``
(crates/pamkit/src/design/thesis_setup.rs, design/studies/stiffness.rs, thesis §6.3.1):

* start crouch with the torso 7 cm above the ground: θ = acos(0.07 m / standing height)
  (1.507 rad ≈ 86.35° for the built-in robot), passed to ``Scenario(crouch=θ)`` in radians;
* source tank 550 kPa gauge (``source="550 kPa"``);
* feet pinned to the ground until liftoff (``friction="pinned"``);
* every valve open 0–150 ms, dopri5 (rtol 1e-5, max step 20 ms), end at the apex: these are
  the default scenario's values, the same as the study's;
* 4.5 cm pulleys at every joint;
* the grid: 10–10,000 N/cm, log-spaced, the same stiffness on both hips and both knees; a
  point that never lifts off counts as "no jump" (NaN), as the study's findings do.

What differs from the CLI, and why:

* How the variants are made: the CLI prepares one jump at 10,000 N/cm and changes each worker's
  copy of it in place (design::variables::apply_design); here every grid point is its own Robot
  and simulate_batch prepares one job per robot (serially, under the GIL, before the parallel
  part). The physics is the same: ``--check`` runs ``pamkit.design.sweep("stiffness")`` on the
  same grid and reports the largest difference (7e-14 m at 21 × 21 on this machine).
* The CLI also writes a CSV, an SVG and summary.json; this script writes only the PNG (and the
  grid to a CSV with ``--csv``).

``--setup default`` runs the default scenario instead (60° crouch, the robot's 65 psi tank,
Coulomb friction μ = 0.9, 4 cm pulleys): lower jumps and a different landscape.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

import pamkit

#: Study constants of crates/pamkit/src/design/thesis_setup.rs.
STUDY_TORSO_HEIGHT_M = 0.07
STUDY_SOURCE = "550 kPa"  # gauge
STUDY_PULLEY = "4.5 cm"
K_MIN_N_M, K_MAX_N_M = 1e3, 1e6  # 10 and 10,000 N/cm

def study_robot() -> tuple[pamkit.Robot, str]:
    """The built-in robot with the study's 4.5 cm pulleys, and a note."""
    robot = pamkit.Robot.builtin().with_pulley_radius(all=STUDY_PULLEY)
    radii = {a["transmission"].get("radius_m") for a in robot.to_dict()["actuators"]}
    return robot, f"robot: built in, with {STUDY_PULLEY} pulleys (radii {sorted(radii)} m)"


def log_interp_diag(axis: np.ndarray, diag: np.ndarray, k: float) -> float:
    """The diagonal height at stiffness k, interpolated in log k (as StiffnessStudy::analyze)."""
    i = int(np.searchsorted(axis, k * (1 - 1e-9)))
    if i >= len(axis):
        return math.nan
    if i == 0 or abs(axis[i] - k) < 1e-9 * k:
        return float(diag[i])
    w = (math.log(k) - math.log(axis[i - 1])) / (math.log(axis[i]) - math.log(axis[i - 1]))
    return float(diag[i - 1] + w * (diag[i] - diag[i - 1]))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--points", type=int, default=21, help="grid lines per axis (default 21)")
    ap.add_argument("--setup", choices=("thesis", "default"), default="thesis",
                    help="thesis: mimic `pamkit design stiffness` (default); default: the default scenario")
    ap.add_argument("--nthread", type=int, default=None, help="threads for simulate_batch (default: every core)")
    ap.add_argument("--out", default="stiffness_contour.png", help="PNG to write (default stiffness_contour.png)")
    ap.add_argument("--csv", default=None, help="also write the grid (hip, knee, height) to this CSV")
    ap.add_argument("--check", action="store_true",
                    help="also run pamkit.design.sweep('stiffness') on the same grid and compare")
    args = ap.parse_args()
    n = args.points
    if n < 2:
        ap.error("--points: at least 2 (the grid's two ends)")

    t0 = time.perf_counter()
    if args.setup == "thesis":
        base, note = study_robot()
        crouch = math.acos(min(1.0, STUDY_TORSO_HEIGHT_M / base.standing_height))
        scenario = pamkit.Scenario(crouch=crouch, source=STUDY_SOURCE, friction="pinned")
        setup = (f"thesis §6.3 set-up: crouch {math.degrees(crouch):.2f}° (torso {STUDY_TORSO_HEIGHT_M * 100:.0f} cm up), "
                 f"{STUDY_SOURCE} gauge, pinned feet, valves 0–150 ms")
    else:
        base, note = pamkit.Robot.builtin(), "robot: built-in (4 cm pulleys)"
        scenario = pamkit.Scenario()
        setup = "default scenario: 60° crouch, 65 psi, μ = 0.9, valves 0–150 ms"
    axis = np.geomspace(K_MIN_N_M, K_MAX_N_M, n)  # N/m
    # Hip varies slowest, as the CLI's grid: index i * n + j = (hip axis[i], knee axis[j]).
    robots = [base.with_tendon_stiffness(hip=float(kh), knee=float(kk)) for kh in axis for kk in axis]
    t_build = time.perf_counter() - t0

    t0 = time.perf_counter()
    out = pamkit.simulate_batch(robots, scenario, nthread=args.nthread,
                                metrics=["jump_height_m", "lifted_off"])
    t_sim = time.perf_counter() - t0
    lifted = out["lifted_off"] > 0.5
    height = np.where(lifted, out["jump_height_m"], np.nan).reshape(n, n)  # [hip, knee]

    print(note)
    print(setup)
    print(f"{n} × {n} = {n * n} jumps: built the robots in {t_build:.3f} s; simulate_batch "
          f"(nthread={args.nthread or 'all cores'}, {os.cpu_count()} CPUs) {t_sim:.3f} s "
          f"= {n * n / t_sim:,.0f} jumps/s")

    n_cm = axis / 100.0
    if n <= 11:
        print("\njump height, m (rows: hip, columns: knee tendon stiffness, N/cm; '-' = no liftoff)")
        print("hip \\ knee " + " ".join(f"{k:>8.4g}" for k in n_cm))
        for i in range(n):
            cells = " ".join("       -" if math.isnan(h) else f"{h:8.3f}" for h in height[i])
            print(f"{n_cm[i]:>10.4g} " + cells)

    if np.isfinite(height).any():
        i, j = np.unravel_index(np.nanargmax(height), height.shape)
        print(f"\nbest: hip {n_cm[i]:.0f} N/cm, knee {n_cm[j]:.0f} N/cm: jump height {height[i, j]:.3f} m")
    else:
        i = j = None
        print("\nbest: no design lifts off")

    diag = np.diag(height)
    ratio = log_interp_diag(axis, diag, 1e6) / log_interp_diag(axis, diag, 1e4)
    monotone = all(math.isnan(a) or b >= a - 1e-9 for a, b in zip(diag[:-1], diag[1:]))
    print("findings (thesis Fig. 6.7 → ours):")
    print("  highest jump at 10,000 N/cm at both → "
          + ("yes" if i is not None and i == n - 1 and j == n - 1 else "no"))
    print("  height at 10,000 over 100 N/cm (diagonal): 2.4 → "
          + ("none (a no-liftoff point on the interpolation)" if not np.isfinite(ratio) else f"{ratio:.2f}"))
    print(f"  no liftoff with 10 N/cm tendons → {'does not lift off' if not lifted[0] else 'lifts off'}")
    print(f"  height never decreases along the diagonal → {'monotone' if monotone else 'not monotone'}")

    if args.csv:
        with open(args.csv, "w") as f:
            f.write("hip_tendon_stiffness_N_m,knee_tendon_stiffness_N_m,lifted_off,jump_height_m\n")
            for a in range(n):
                for b in range(n):
                    f.write(f"{axis[a]!r},{axis[b]!r},{int(lifted[a * n + b])},{out['jump_height_m'][a * n + b]!r}\n")
        print(f"wrote {args.csv}")

    if args.check:
        if args.setup != "thesis":
            print("--check compares the thesis set-up only: skipped")
        else:
            t0 = time.perf_counter()
            cli = pamkit.design.sweep("stiffness", points=n)["columns"]
            t_cli = time.perf_counter() - t0
            ok_grid = np.allclose(cli["hip_tendon_stiffness_N_m"], np.repeat(axis, n), rtol=1e-12) and \
                np.allclose(cli["knee_tendon_stiffness_N_m"], np.tile(axis, n), rtol=1e-12)
            diff = np.nanmax(np.abs(cli["jump_height_m"] - out["jump_height_m"]))
            same_lift = np.array_equal(cli["lifted_off"] > 0.5, lifted)
            print(f"check: pamkit.design.sweep('stiffness', points={n}) in {t_cli:.3f} s; same grid: {ok_grid}; "
                  f"same liftoff: {same_lift}; largest |height difference| = {diff:.3g} m")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.colors import Normalize
    except ImportError:
        print("matplotlib is not installed (pip install matplotlib): no PNG written")
        return 0
    fig, ax = plt.subplots(figsize=(6.4, 5.2), layout="constrained")
    z = np.ma.masked_invalid(height.T)  # rows: knee (y), columns: hip (x)
    cs = ax.contourf(n_cm, n_cm, z, levels=20, cmap="viridis",
                     norm=Normalize(vmin=np.nanmin(height), vmax=np.nanmax(height)))
    ax.contour(n_cm, n_cm, z, levels=10, colors="k", linewidths=0.4, alpha=0.5)
    if not lifted.all():
        hh, kk = np.meshgrid(n_cm, n_cm, indexing="ij")
        mask = ~lifted.reshape(n, n)
        ax.plot(hh[mask], kk[mask], "x", color="0.3", ms=5, clip_on=False, label="no liftoff")
    if i is not None:
        ax.plot(n_cm[i], n_cm[j], "r*", ms=14, clip_on=False, label=f"maximum {height[i, j]:.2f} m")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("hip tendon stiffness (N/cm)")
    ax.set_ylabel("knee tendon stiffness (N/cm)")
    ax.set_title(f"Jump height over tendon stiffness ({args.setup} set-up, {n}×{n})", fontsize=10)
    fig.colorbar(cs, ax=ax, label="jump height (m)")
    ax.legend(loc="lower right", fontsize=8)
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
