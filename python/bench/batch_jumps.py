"""Throughput of ``pamkit.simulate_batch``: default-scenario jumps per second from Python.

What: runs ``--jumps`` (default 10,000) copies of the default jump (built-in robot, 60° crouch,
65 psi, valves 0–150 ms, μ = 0.9, to the apex) through ``pamkit.simulate_batch`` in its two
forms — ``metrics=["jump_height_m"]`` (a dict of float64 arrays) and no metrics (a list of
summary dicts) — with ``nthread=1`` and ``nthread=2``, and reports jumps/s, µs/jump, the time
the integrator itself reported (summary["integrator"]["wall_time_s"]) and the ratio to the Rust
per-core rate (``--rust-ms-per-jump``, default 1.165 ms/jump: what
``cargo bench -p pamkit --bench jump -- jump_default_scenario`` measured on the 2-core dev
machine; the criterion bench times ``simulate`` alone on one prepared job and workspace).

If ``mujoco`` imports, it also times ``mujoco.rollout`` on a COMPARABLE-SIZE model, not the same
physics: an inline MJCF of a planar 5-link two-legged robot with the built-in robot's link
masses and lengths (models/jumping_robot.sdf: torso 0.883 kg, thighs 0.428 kg, shanks 0.285 kg,
0.55 m links, 0.02 m radius; torso a horizontal bar with the hips at ±0.275 m; planar root
x/z/pitch, 7 DOF), feet as spheres on a plane (μ = 0.9), the same 60° crouch, and four motor
actuators giving a constant 9 N·m toward extension from 0 to 150 ms (the muscles' peak torque in
the pamkit default jump). It jumps to a comparable apex, but it has no muscles, tendons, air or
valves, and a fixed step instead of pamkit's adaptive Dormand–Prince. ``--mj-rollouts``
(default: --jumps) rollouts of 0.5 s at ``--mj-timestep`` (default 1 ms; 0.25 ms is ~5× slower)
with 1 thread (the calling thread) and 2 threads. Without mujoco that part is skipped.

Why: to know what the binding costs over the Rust library (job preparation is serial, under the
GIL; summaries go through JSON), how it scales across cores, and where it stands against a
general-purpose rigid-body simulator's batch API.

Run:

    python python/bench/batch_jumps.py                       # 10,000 jumps per configuration
    python python/bench/batch_jumps.py --jumps 200           # a quick check
    python python/bench/batch_jumps.py --rust-ms-per-jump 1.2 --mj-timestep 0.25e-3
    python python/bench/batch_jumps.py --no-mujoco

(``pip install mujoco`` for the comparison.) The default run takes about 1–2 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

import pamkit

#: The comparable MJCF (see the module docstring). {dt}: timestep, s; {z0}: torso start height, m.
MJCF = """
<mujoco model="planar_5link_jumper">
  <compiler angle="radian"/>
  <option timestep="{dt}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <default>
    <joint damping="0.03"/>
    <geom contype="0" conaffinity="0" density="0"/>
    <motor ctrlrange="-15 15" ctrllimited="true"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1" contype="1" conaffinity="1" friction="0.9 0.005 0.0001"/>
    <body name="torso" pos="0 0 {z0}">
      <joint name="root_x" type="slide" axis="1 0 0"/>
      <joint name="root_z" type="slide" axis="0 0 1"/>
      <joint name="root_pitch" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="-0.275 0 0 0.275 0 0" size="0.02" mass="0.883"/>
      <body name="thigh_r" pos="-0.275 0 0">
        <joint name="hip_r" type="hinge" axis="0 -1 0" range="-1.6 1.6" limited="true"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.55" size="0.02" mass="0.428"/>
        <body name="shank_r" pos="0 0 -0.55">
          <joint name="knee_r" type="hinge" axis="0 -1 0" range="-0.2 3.0" limited="true"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.55" size="0.02" mass="0.285"/>
          <geom name="foot_r" type="sphere" pos="0 0 -0.55" size="0.02" mass="0.001" contype="1" conaffinity="0"/>
        </body>
      </body>
      <body name="thigh_l" pos="0.275 0 0">
        <joint name="hip_l" type="hinge" axis="0 1 0" range="-1.6 1.6" limited="true"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.55" size="0.02" mass="0.428"/>
        <body name="shank_l" pos="0 0 -0.55">
          <joint name="knee_l" type="hinge" axis="0 1 0" range="-0.2 3.0" limited="true"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.55" size="0.02" mass="0.285"/>
          <geom name="foot_l" type="sphere" pos="0 0 -0.55" size="0.02" mass="0.001" contype="1" conaffinity="0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="knee_r" joint="knee_r"/>
    <motor name="hip_r" joint="hip_r"/>
    <motor name="hip_l" joint="hip_l"/>
    <motor name="knee_l" joint="knee_l"/>
  </actuator>
</mujoco>
"""
FOOT_RADIUS = 0.02
LEG = 0.55
CROUCH = math.radians(60.0)
PUSH_TORQUE = 9.0  # N·m toward extension: knees negative, hips positive (as the muscles drive)
PUSH_TIME = 0.15  # s
DURATION = 0.5  # s


def bench_pamkit(n: int, threads: list[int], rust_ms: float | None) -> None:
    robot = pamkit.Robot.builtin()
    scenario = pamkit.Scenario()
    scenarios = [scenario] * n  # one Scenario object repeated: simulate_batch has no "n copies" argument
    warm = pamkit.simulate_batch(robot, scenarios[: min(n, 50)], nthread=1, metrics=["jump_height_m"])
    h0 = float(warm["jump_height_m"][0])
    print(f"pamkit {pamkit.__version__}: {n:,} default-scenario jumps per run, built-in robot, "
          f"jump height {h0:.4f} m; {os.cpu_count()} CPUs")
    rows = []
    for form in ("metrics", "summaries"):
        for t in threads:
            t0 = time.perf_counter()
            if form == "metrics":
                out = pamkit.simulate_batch(robot, scenarios, nthread=t,
                                            metrics=["jump_height_m", "integrator.wall_time_s"])
                heights = out["jump_height_m"]
                integ = float(out["integrator.wall_time_s"].sum())
            else:
                out = pamkit.simulate_batch(robot, scenarios, nthread=t)
                heights = np.array([s["jump_height_m"] for s in out])
                integ = sum(s["integrator"]["wall_time_s"] for s in out)
            wall = time.perf_counter() - t0
            if not np.all(heights == h0):
                print(f"  WARNING: {form}, nthread={t}: heights differ from the first jump's "
                      f"(max |Δ| {np.max(np.abs(heights - h0)):.3g} m)")
            rows.append((form, t, wall, integ))
    print(f"\n  {'form':<30} {'nthread':>7} {'wall s':>8} {'jumps/s':>9} {'µs/jump':>8} "
          f"{'×1 thread':>9}  {'integrator µs/jump':>18}  {'overhead':>8}" + (f"  {'vs Rust':>8}" if rust_ms else ""))
    base = {}
    for form, t, wall, integ in rows:
        label = 'metrics=["jump_height_m"]' if form == "metrics" else "list of summaries"
        per = wall / n
        base.setdefault(form, wall)  # the first thread count listed is the reference
        speedup = base[form] / wall
        integ_s = f"{integ / n * 1e6:18.0f}  {(wall * t / integ - 1) * 100:7.1f}%"
        # Rust criterion time is per core: compare with the per-core cost (wall × threads / n).
        vs = f"  {per * t * 1e3 / rust_ms:7.2f}×" if rust_ms else ""
        print(f"  {label:<30} {t:>7} {wall:8.3f} {n / wall:9,.0f} {per * 1e6:8.0f} {speedup:8.2f}×  {integ_s}{vs}")
    if rust_ms:
        print(f"\n  'vs Rust' = per-core cost (wall × nthread / jumps) over the Rust criterion time "
              f"{rust_ms:g} ms/jump ({1e3 / rust_ms:,.0f} jumps/s per core), measured at another time.")
    print("  'integrator' = the mean of summary['integrator']['wall_time_s'], the time of the Rust simulate call\n"
          "  inside each worker; 'overhead' = per-core wall time over it, minus one: what the binding costs\n"
          "  (job preparation, the summary, Python objects), measured in the same run, so immune to the\n"
          "  machine's speed drifting between runs.")


def bench_mujoco(n: int, threads: list[int], dt: float, chunk: int) -> None:
    try:
        import mujoco
        from mujoco import rollout
    except ImportError as e:
        print(f"\nmujoco comparison skipped: cannot import mujoco ({e}); pip install mujoco")
        return
    z0 = 2 * LEG * math.cos(CROUCH) + FOOT_RADIUS
    model = mujoco.MjModel.from_xml_string(MJCF.format(dt=repr(dt), z0=repr(z0)))
    data = mujoco.MjData(model)
    for j, q in (("hip_r", -CROUCH), ("knee_r", 2 * CROUCH), ("hip_l", -CROUCH), ("knee_l", 2 * CROUCH)):
        data.joint(j).qpos = q
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    s0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, s0, spec)
    nstep = int(round(DURATION / dt))
    ctrl = np.zeros((nstep, model.nu))
    push = int(round(PUSH_TIME / dt))
    ctrl[:push] = [-PUSH_TORQUE, PUSH_TORQUE, PUSH_TORQUE, -PUSH_TORQUE]  # knee_r, hip_r, hip_l, knee_l

    # One rollout for the jump it makes (torso z = z0 + the root_z slide, state[2]).
    st, _ = rollout.rollout(model, data, s0[None], ctrl[None])
    z = z0 + st[0, :, 2]
    stand = 2 * LEG + FOOT_RADIUS
    k = int(np.argmax(z))
    print(f"\nmujoco {mujoco.__version__} rollout: a COMPARABLE-SIZE model, NOT the same physics "
          f"(planar 5-link biped, {model.nq} DOF, {model.body_mass.sum():.3f} kg, {model.nu} torque motors "
          f"{PUSH_TORQUE:g} N·m for 0–{PUSH_TIME * 1e3:.0f} ms, no muscles/air/valves)")
    print(f"  {DURATION:g} s at a fixed {dt * 1e3:g} ms step = {nstep} steps per rollout; its torso apex "
          f"{z[k] - stand:.3f} m above standing at {st[0, k, 0]:.3f} s (pamkit's default jump: apex at the end "
          f"condition, ~0.47 s)")
    state = np.empty((min(chunk, n), nstep, s0.size))
    sens = np.empty((min(chunk, n), nstep, model.nsensordata))
    init = np.tile(s0, (min(chunk, n), 1))
    controls = np.tile(ctrl, (min(chunk, n), 1, 1))
    results = []
    for t in threads:
        datas = [mujoco.MjData(model) for _ in range(t)]
        # nthread=0: no pool, the calling thread; else a pool of t threads (one MjData each).
        with rollout.Rollout(nthread=0 if t == 1 else t) as r:
            t0 = time.perf_counter()
            done = 0
            while done < n:
                b = min(chunk, n - done)
                r.rollout(model, datas, init[:b], controls[:b], state=state[:b], sensordata=sens[:b])
                done += b
            wall = time.perf_counter() - t0
        results.append((t, wall))
        if not np.allclose(state[: min(chunk, n), -1], st[0, -1]):
            print(f"  WARNING: nthread={t}: final states differ from the single rollout's")
    print(f"  {'nthread':>7} {'wall s':>8} {'rollouts/s':>10} {'µs/rollout':>10} {'µs/step':>8} {'×1 thread':>9}")
    for t, wall in results:
        print(f"  {t:>7} {wall:8.3f} {n / wall:10,.0f} {wall / n * 1e6:10.0f} {wall / n / nstep * 1e6:8.2f} "
              f"{results[0][1] / wall:8.2f}×")
    print(f"  ({n:,} rollouts per run, in chunks of {min(chunk, n)}, full state recorded every step)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jumps", type=int, default=10_000, help="jumps per configuration (default 10,000)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts to time (default 1 2)")
    ap.add_argument("--rust-ms-per-jump", type=float, default=1.165,
                    help="Rust criterion time per jump, ms (default 1.165; 0 to leave out the ratio)")
    ap.add_argument("--no-mujoco", action="store_true", help="skip the mujoco comparison")
    ap.add_argument("--mj-rollouts", type=int, default=None, help="mujoco rollouts per run (default: --jumps)")
    ap.add_argument("--mj-timestep", type=float, default=1e-3, help="mujoco timestep, s (default 1e-3)")
    ap.add_argument("--mj-chunk", type=int, default=500, help="rollouts per mujoco call (bounds memory; default 500)")
    args = ap.parse_args()
    if args.jumps < 1 or any(t < 1 for t in args.threads):
        ap.error("--jumps and --threads must be at least 1")
    bench_pamkit(args.jumps, args.threads, args.rust_ms_per_jump or None)
    if args.no_mujoco:
        print("\nmujoco comparison skipped (--no-mujoco)")
    else:
        bench_mujoco(args.mj_rollouts or args.jumps, args.threads, args.mj_timestep, args.mj_chunk)
    return 0


if __name__ == "__main__":
    sys.exit(main())
