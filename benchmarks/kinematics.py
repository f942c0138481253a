"""Benchmark: the seed aileron linkage's sine sweep, solved every way we can compare.

    python benchmarks/kinematics.py [--samples N] [--c-floor PATH]

On the sweep stick(t) = 15 deg sin(2 pi 0.5 t), t in [0, 2] s, of
examples/aileron.yaml (its amplitude set to 15 deg, the C floor's) this times, in one run:

1. aerolink closed form, ``kin.simulate(times)``, everything (q, qd, qdd and
   X, V, A of every point), best and first of --repeats runs;
2. the same through ``aerolink.simulate(model, times)`` (compile included);
3. the real-time API, ``kin.step(t)``;
4. aerolink's general Newton path (``method="newton"``);
5. a hand-written scipy ``fsolve`` loop (positions only), built here from the
   YAML numbers, not from aerolink;
6. Exudyn (optional extra ``bench``), a kinematic tree closed by distance
   constraints, one static solve per load step (positions only);
7. the plain C program benchmarks/c_floor/limit_full.c (the floor).

It prints us per sample, the ratios to the C floor and to aerolink's closed
form, the agreement checks and the machine.  A script, not a test: nothing is
asserted on time.
"""
from __future__ import annotations

import argparse
import gc
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

import aerolink

REPO = Path(__file__).resolve().parents[1]
SEED = REPO / "examples" / "aileron.yaml"
C_FLOOR = REPO / "benchmarks" / "c_floor" / "limit_full.c"
BODIES = ("stick", "idler", "bellcrank_r", "aileron_r", "bellcrank_l", "aileron_l")
RODS = ("EF", "AB", "CD", "A1B1", "C1D1")
T_CHECK = 0.5              # s: stick at +15 deg
EXUDYN_TOL_DEG = 1e-3      # Exudyn vs aerolink at T_CHECK
C_TOL_DEG = 1e-6           # the C program prints 6 decimals


def say(*args) -> None:
    print(*args, flush=True)


def timed(fn):
    """(seconds, result) of one call, with the garbage collector held off."""
    gc.collect()
    gc.disable()
    try:
        t0 = time.perf_counter()
        out = fn()
        return time.perf_counter() - t0, out
    finally:
        gc.enable()


# ---- the seed linkage from its YAML numbers, independently of aerolink ---------------------------

class Seed:
    """Joint origins and axes, hard points, rods and the stick's sine law, read from the YAML (mm, deg)."""

    def __init__(self, data: dict):
        units = data.get("units", {})
        if units.get("length", "mm") != "mm" or units.get("angle", "deg") != "deg":
            raise SystemExit(f"the benchmark expects a mm/deg model, got {units}")
        b = data["bodies"]
        self.O = np.array([b[n]["joint"]["origin"] for n in BODIES], float)            # (6, 3) mm
        U = np.array([b[n]["joint"]["axis"] for n in BODIES], float)
        self.U = U / np.linalg.norm(U, axis=1)[:, None]                                # (6, 3)
        self.points = {p: (BODIES.index(v["body"]), np.array(v["at"], float)) for p, v in data["points"].items()}
        self.rods = [tuple(data["constraints"][r]["between"]) for r in RODS]
        self.L = np.array([np.linalg.norm(self.points[a][1] - self.points[c][1]) for a, c in self.rods])
        (drv,) = data["drivers"].values()
        m = drv["motion"]
        if drv["coordinate"] != "stick" or m["type"] != "sine" or set(m) - {"type", "amplitude", "frequency"}:
            raise SystemExit(f"the benchmark expects the seed's sine on the stick, got {drv}")
        self.amp = math.radians(m["amplitude"])
        self.omega = 2 * math.pi * m["frequency"]

    def stick(self, t):
        """Stick angle, rad."""
        return self.amp * np.sin(self.omega * t)


def rotation(u, angle):
    """Rotation matrix about unit axis u (Rodrigues)."""
    K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


# ---- aerolink ----------------------------------------------------------------------------------------

def bench_closed_form(model, times, repeats):
    kin = aerolink.Kinematics(model)
    if kin.method != "closed-form":
        raise SystemExit(f"aerolink chose {kin.method} for the seed, expected closed-form")
    warm, _ = timed(lambda: kin.simulate(times[:1000]))
    runs, check = [], None
    n, npt, N = len(kin.cm.coordinates), len(kin.cm.point_names), times.size
    for r in range(repeats):
        dt, res = timed(lambda: kin.simulate(times))
        runs.append(dt)
        if check is None:
            shapes = {k: getattr(res, k).shape for k in ("q", "qd", "qdd", "X", "V", "A")}
            want = {"q": (N, n), "qd": (N, n), "qdd": (N, n), "X": (N, npt, 3), "V": (N, npt, 3), "A": (N, npt, 3)}
            if shapes != want or not all(np.isfinite(getattr(res, k)).all() for k in want):
                raise SystemExit(f"aerolink's closed form returned {shapes}, expected finite {want}")
            j, i = res.coordinates.index("aileron_r"), N // 4
            check = (res.q[i, j], res.qd[i, j], res.qdd[i, j])
        del res
        say(f"  kin.simulate run {r + 1}: {dt:.3f} s")
    return kin, warm, runs, check


def bench_module_simulate(model, times, repeats):
    runs = []
    for _ in range(repeats):
        dt, res = timed(lambda: aerolink.simulate(model, times))
        runs.append(dt)
        del res
    return runs


def bench_step(kin_model, steps, repeats):
    kin = aerolink.Kinematics(kin_model)
    kin.step(0.0)                    # load the compiled kernel outside the timing
    ts = [float(x) for x in np.linspace(0.0, 2.0, steps)]
    runs = []
    for _ in range(repeats):
        kin.reset()

        def loop():
            for t in ts:
                kin.step(t)

        runs.append(timed(loop)[0])
    kin.reset()
    for t in ts:
        if t > T_CHECK:
            break
        s = kin.step(t)
    return runs, s


def bench_newton(model, times, kin_cf):
    kin = aerolink.Kinematics(model, method="newton")
    if kin.method != "newton":
        raise SystemExit("aerolink did not take the Newton path")
    dt, res = timed(lambda: kin.simulate(times))
    ref = kin_cf.simulate(times)
    diff = {k: float(np.max(np.abs(getattr(res, k) - getattr(ref, k)))) for k in ("q", "qd", "qdd", "X", "V", "A")}
    return dt, diff


# ---- scipy fsolve ------------------------------------------------------------------------------------

def bench_fsolve(seed: Seed, times, xtol):
    """The five rod-length equations in the five unknown angles, one fsolve per sample from the last.

    The unknowns are the angles' increments from the previous sample: fsolve's finite-difference
    step is relative to the unknowns, and absolute angles pass through zero at t = 1 s, where the
    Jacobian would come from steps of 1e-12 rad and fsolve stalls (0.3 deg off in a trial run).
    """
    from scipy.optimize import fsolve

    pts = seed.points

    def position(q, name):
        b, p = pts[name]
        return seed.O[b] + rotation(seed.U[b], q[b]) @ (p - seed.O[b])

    def closure(x, q_stick):
        q = np.r_[q_stick, x]
        return [np.linalg.norm(position(q, a) - position(q, c)) - L for (a, c), L in zip(seed.rods, seed.L)]

    out = np.empty((times.size, len(BODIES)))
    bad = []

    def loop():
        x = np.zeros(len(BODIES) - 1)            # the design position
        for k, t in enumerate(times):
            q1 = float(seed.stick(t))
            dx, _, ier, _ = fsolve(lambda d: closure(x + d, q1), np.zeros_like(x), xtol=xtol, full_output=True)
            if ier != 1:
                bad.append(float(t))
            x = x + dx
            out[k, 0], out[k, 1:] = q1, x

    dt = timed(loop)[0]
    return dt, np.degrees(out), bad


# ---- Exudyn --------------------------------------------------------------------------------------------

def exudyn_model(seed: Seed, exu, steps: int):
    """A kinematic tree of six revolute links on the ground (minimal coordinates, SI units), closed by
    five DistanceConstraints, the stick driven by a CoordinateConstraint whose offset user function is
    the sine law; one static (kinematic) solve per load step, load-step time = t."""
    from exudyn.itemInterface import (CoordinateConstraint, DistanceConstraint, MarkerKinematicTreeRigid,
                                      MarkerNodeCoordinate, NodeGenericODE2, NodePointGround,
                                      ObjectKinematicTree, SensorNode)

    mm = 1e-3
    axis_type = {(1, 0, 0): exu.JointType.RevoluteX, (0, 1, 0): exu.JointType.RevoluteY,
                 (0, 0, 1): exu.JointType.RevoluteZ}
    try:
        types = [axis_type[tuple(int(round(c)) for c in u)] for u in seed.U]
    except KeyError:
        raise RuntimeError("a joint axis is not a global axis (the Exudyn model takes only x, y, z)") from None
    O = seed.O * mm
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    n = len(BODIES)
    node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n, initialCoordinates=[0.0] * n,
                                       initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    tree = mbs.AddObject(ObjectKinematicTree(
        nodeNumber=node, jointTypes=types, linkParents=[-1] * n,
        jointTransformations=exu.Matrix3DList([np.eye(3)] * n), jointOffsets=exu.Vector3DList(list(O)),
        linkInertiasCOM=exu.Matrix3DList([1e-3 * np.eye(3)] * n), linkCOMs=exu.Vector3DList([np.zeros(3)] * n),
        linkMasses=[1.0] * n))
    marker = {name: mbs.AddMarker(MarkerKinematicTreeRigid(objectNumber=tree, linkNumber=b,
                                                           localPosition=list(p * mm - O[b])))
              for name, (b, p) in seed.points.items()}
    for (a, c), L in zip(seed.rods, seed.L):
        mbs.AddObject(DistanceConstraint(markerNumbers=[marker[a], marker[c]], distance=L * mm))
    ground = mbs.AddNode(NodePointGround())
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    m_stick = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=BODIES.index("stick")))
    amp, omega = seed.amp, seed.omega
    mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m_stick],
                                       offsetUserFunction=lambda mbs, t, item, off: amp * math.sin(omega * t)))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False,
                                      outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = 0.0          # every load step
    s.show.computationTime = False
    s.show.statistics = False
    st = s.staticSolver
    st.numberOfLoadSteps = steps
    st.loadStepDuration = 2.0
    st.verboseMode = 0
    st.newton.relativeTolerance = 1e-10
    st.newton.absoluteTolerance = 1e-10
    return mbs, s, sensor


def bench_exudyn(seed: Seed, steps: int, repeats: int):
    """(version, runs, data (steps+1, 7) time + angles in deg) or raise ImportError / RuntimeError."""
    import exudyn as exu

    mbs, settings, sensor = exudyn_model(seed, exu, steps)
    runs = []
    for _ in range(repeats):
        dt, ok = timed(lambda: mbs.SolveStatic(settings))
        if not ok:
            raise RuntimeError("SolveStatic did not converge")
        runs.append(dt)
    data = np.array(mbs.GetSensorStoredData(sensor))
    if data.shape != (steps + 1, len(BODIES) + 1):
        raise RuntimeError(f"sensor data has shape {data.shape}, expected {(steps + 1, len(BODIES) + 1)}")
    data[:, 1:] = np.degrees(data[:, 1:])
    return exu.__version__, runs, data


# ---- the C floor --------------------------------------------------------------------------------------

def bench_c(path: Path, n: int, repeats: int):
    """(runs in s per config, (angle, rate, acc) of aileron_r at sample n//4) or raise RuntimeError."""
    gcc = shutil.which("gcc")
    if gcc is None:
        raise RuntimeError("gcc not found")
    if not path.is_file():
        raise RuntimeError(f"{path} not found")
    pin = ["taskset", "-c", "0"] if shutil.which("taskset") else []
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "limit_full"
        cc = subprocess.run([gcc, "-O2", str(path), "-o", str(exe), "-lm"], capture_output=True, text=True)
        if cc.returncode:
            raise RuntimeError(f"gcc failed: {cc.stderr.strip()[:200]}")
        runs, vals = [], None
        for _ in range(repeats):
            out = subprocess.run(pin + [str(exe), str(n)], capture_output=True, text=True, check=True).stdout
            m = re.search(r"aileron_r (\S+) deg, rate (\S+) deg/s, acc (\S+) deg/s\^2", out)
            ns = re.search(r"c-closed-form: (\S+) ns/config", out)
            if not (m and ns):
                raise RuntimeError(f"unexpected output: {out!r}")
            runs.append(float(ns.group(1)) * 1e-9)
            vals = tuple(float(x) for x in m.groups())
    return runs, vals, bool(pin)


def c_geometry_model(data: dict):
    """The seed with C and C1 where the C program puts them: 80 mm from the bellcrank pivot at -40 deg
    (the YAML rounds them to 0.001 mm)."""
    d0 = math.radians(-40.0)
    data = yaml.safe_load(yaml.safe_dump(data))
    data["points"]["C"]["at"] = [80 * math.sin(d0), 2500 + 80 * math.cos(d0), -120.0]
    data["points"]["C1"]["at"] = [80 * math.sin(d0), -2500 - 80 * math.cos(d0), -120.0]
    return aerolink.model_from_dict(data)


# ---- the report --------------------------------------------------------------------------------------

def machine(pinned: bool) -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = [f"Python {platform.python_version()}", f"numpy {np.__version__}"]
    for mod in ("numba", "scipy", "exudyn"):
        try:
            versions.append(f"{mod} {__import__(mod).__version__}")
        except ImportError:
            versions.append(f"{mod} not installed")
    gcc = shutil.which("gcc")
    if gcc:
        versions.append(subprocess.run([gcc, "-dumpfullversion"], capture_output=True, text=True).stdout.strip()
                        .join(("gcc ", "")))
    try:
        rev = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "src"], capture_output=True,
                               text=True).stdout.strip()
        versions.append(f"aerolink {aerolink.__version__} @ {rev}{' + uncommitted src changes' if dirty else ''}")
    except OSError:
        pass
    where = "Python and C pinned to CPU 0" if pinned else "not pinned"
    return f"{cpu}, {os.cpu_count()} cores ({where}); {', '.join(versions)}; {platform.system()} {platform.release()}"


def table(rows, c_us, cf_us) -> list[str]:
    head = ("method", "samples", "us/sample", "x C floor", "x aerolink CF", "note")
    cells = [head]
    for name, n, us, note in rows:
        if us is None:
            cells.append((name, "-", "-", "-", "-", note))
            continue
        cells.append((name, f"{n:,}", f"{us:.3f}" if us < 100 else f"{us:.1f}",
                      "-" if c_us is None else f"{us / c_us:.2f}", f"{us / cf_us:.2f}", note))
    width = [max(len(r[k]) for r in cells) for k in range(len(head))]
    fmt = lambda r: "  ".join(c.ljust(w) if k in (0, 5) else c.rjust(w) for k, (c, w) in enumerate(zip(r, width)))
    return [fmt(cells[0]), "  ".join("-" * w for w in width)] + [fmt(r).rstrip() for r in cells[1:]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", type=int, default=1_000_000, help="closed-form samples (default 10^6)")
    ap.add_argument("--c-floor", type=Path, default=C_FLOOR, help=f"the C program (default {C_FLOOR})")
    ap.add_argument("--repeats", type=int, default=3, help="runs of the fast methods; best and first reported")
    ap.add_argument("--steps", type=int, default=20_001, help="kin.step calls")
    ap.add_argument("--newton-samples", type=int, default=401)
    ap.add_argument("--fsolve-samples", type=int, default=1_001)
    ap.add_argument("--fsolve-xtol", type=float, default=1.49012e-08, help="fsolve xtol (default scipy's)")
    ap.add_argument("--exudyn-samples", type=int, default=500, help="Exudyn load steps")
    ap.add_argument("--no-pin", action="store_true", help="do not pin this process (and the C run) to CPU 0")
    args = ap.parse_args(argv)
    if args.samples < 8 or args.repeats < 1:
        ap.error("--samples must be at least 8 and --repeats at least 1")

    pinned = False
    if not args.no_pin and hasattr(os, "sched_setaffinity") and 0 in os.sched_getaffinity(0):
        os.sched_setaffinity(0, {0})
        pinned = True

    data = yaml.safe_load(SEED.read_text())
    # the C floor's motion is fixed at 15 deg amplitude; the example file's differs (it stays inside the stops)
    data["drivers"]["roll_input"]["motion"]["amplitude"] = 15.0
    seed = Seed(data)
    model = aerolink.model_from_dict(data)
    N = args.samples
    times = np.linspace(0.0, 2.0, N)
    rows, checks = [], []
    say(f"seed: {SEED.relative_to(REPO)}, stick(t) = 15 deg sin(2 pi 0.5 t), t in [0, 2] s")

    # aerolink at exactly T_CHECK: the reference for fsolve and Exudyn
    kin_ref = aerolink.Kinematics(model)
    j_ail = kin_ref.cm.coordinates.index("aileron_r")

    say(f"[1] aerolink closed form, kin.simulate, {N:,} samples x {args.repeats}")
    kin, warm, runs, ail_c_sample = bench_closed_form(model, times, args.repeats)
    cf_us = min(runs) / N * 1e6
    rows.append(("aerolink kin.simulate (closed form, all outputs)", N, cf_us,
                 f"best of {len(runs)}; first {runs[0] / N * 1e6:.3f}; warm-up call (1000) {warm:.2f} s"))

    say(f"[2] aerolink.simulate(model, times), {N:,} samples x {args.repeats}")
    ms_runs = bench_module_simulate(model, times, args.repeats)
    rows.append(("aerolink.simulate(model, times) (compile incl.)", N, min(ms_runs) / N * 1e6,
                 f"best of {len(ms_runs)}; first {ms_runs[0] / N * 1e6:.3f}"))

    say(f"[3] aerolink kin.step, {args.steps:,} steps x {args.repeats}")
    step_runs, step_half = bench_step(model, args.steps, args.repeats)
    rows.append(("aerolink kin.step(t) (all outputs)", args.steps, min(step_runs) / args.steps * 1e6,
                 f"best of {len(step_runs)}; first {step_runs[0] / args.steps * 1e6:.2f}"))
    th = step_half.time
    ref = kin_ref.simulate(np.linspace(0.0, th, 101)) if th > 0 else None
    d = max(float(np.max(np.abs(getattr(step_half, k) - (getattr(ref, k)[-1] if ref else 0.0))))
            for k in ("q", "qd", "qdd", "X", "V", "A")) if ref else float("nan")
    checks.append(f"kin.step({th:g}) vs kin.simulate at the same t: max abs diff over q, qd, qdd, X, V, A {d:.1e} "
                  f"{'OK' if d <= 1e-9 else 'MISMATCH'}; aileron_r {step_half.q[j_ail]:.6f} deg")

    say(f"[4] aerolink Newton path, {args.newton_samples} samples")
    tn = np.linspace(0.0, 2.0, args.newton_samples)
    dt, diff = bench_newton(model, tn, kin)
    rows.append(('aerolink method="newton" (all outputs)', tn.size, dt / tn.size * 1e6, "1 run"))
    worst = max(diff.values())
    checks.append("Newton vs closed form, max abs diff over the sweep: "
                  + ", ".join(f"{k} {v:.1e}" for k, v in diff.items())
                  + f" {'OK' if worst <= 1e-9 else 'ABOVE 1e-9'} (deg, deg/s, deg/s^2, mm, mm/s, mm/s^2)")

    say(f"[5] scipy fsolve loop, {args.fsolve_samples} samples")
    tf = np.linspace(0.0, 2.0, args.fsolve_samples)
    dt, qf, bad = bench_fsolve(seed, tf, args.fsolve_xtol)
    rows.append(("scipy fsolve loop (positions only)", tf.size, dt / tf.size * 1e6,
                 f"1 run, xtol {args.fsolve_xtol:g}, finite-difference Jacobian, increments from last sample"))
    dq = np.max(np.abs(qf - kin.simulate(tf).q))
    i = int(np.argmin(np.abs(tf - T_CHECK)))
    checks.append(f"fsolve vs aerolink: max |dq| over the sweep {dq:.1e} deg {'OK' if dq <= 1e-6 else 'MISMATCH'} "
                  f"(tol 1e-06); aileron_r at t = {tf[i]:g} s {qf[i, j_ail]:.6f} deg; "
                  f"{len(bad)} of {tf.size} samples short of fsolve's own convergence test")

    say(f"[6] Exudyn, {args.exudyn_samples} load steps x {args.repeats}")
    try:
        ver, ex_runs, ex = bench_exudyn(seed, args.exudyn_samples, args.repeats)
    except ImportError:
        rows.append(("Exudyn", 0, None, "not installed (pip install -e '.[bench]')"))
        checks.append("Exudyn: not installed")
    except Exception as e:  # noqa: BLE001 - any failure of the optional comparison is reported, not fatal
        rows.append(("Exudyn", 0, None, f"not measured ({type(e).__name__}: {e})"))
        checks.append(f"Exudyn: not measured ({type(e).__name__}: {e})")
    else:
        te = ex[:, 0]
        k = int(np.argmin(np.abs(te - T_CHECK)))
        ex_ail = ex[k, 1 + j_ail]
        ref_ail = float(kin.simulate(np.linspace(0.0, te[k], 101)).q[-1, j_ail]) if te[k] > 0 else 0.0
        d = abs(ex_ail - ref_ail)
        dq = np.max(np.abs(ex[:, 1:] - kin.simulate(te).q))
        checks.append(f"Exudyn {ver} aileron_r at t = {te[k]:g} s: {ex_ail:.6f} deg vs aerolink {ref_ail:.6f}: "
                      f"diff {d:.1e} deg {'OK' if d <= EXUDYN_TOL_DEG else 'MISMATCH'} (tol {EXUDYN_TOL_DEG:g}); "
                      f"max |dq| over the sweep {dq:.1e} deg")
        n_ex = args.exudyn_samples
        if d <= EXUDYN_TOL_DEG:
            rows.append((f"Exudyn {ver} static solve per step (positions)", n_ex, min(ex_runs) / n_ex * 1e6,
                         f"best of {len(ex_runs)}; first {ex_runs[0] / n_ex * 1e6:.1f}; kinematic tree + "
                         "DistanceConstraints"))
        else:
            rows.append(("Exudyn", 0, None, f"not measured (disagrees with aerolink by {d:.1e} deg)"))

    say(f"[7] C floor {args.c_floor}, {N:,} samples x {args.repeats}")
    c_us = None
    try:
        c_runs, c_vals, c_pinned = bench_c(args.c_floor, N, args.repeats)
    except (RuntimeError, OSError, subprocess.CalledProcessError) as e:
        rows.insert(0, ("C floor (limit_full.c)", 0, None, f"not measured ({e})"))
        checks.append(f"C floor: not measured ({e})")
    else:
        c_us = min(c_runs) * 1e6
        rows.insert(0, ("C floor (limit_full.c, gcc -O2)", N, c_us,
                        f"best of {len(c_runs)}; first {c_runs[0] * 1e6:.3f}; "
                        f"{'taskset -c 0' if c_pinned else 'not pinned'}"))
        t_c = 2.0 * (N // 4) / (N - 1)
        names = ("angle (deg)", "rate (deg/s)", "acc (deg/s^2)")
        kc = aerolink.Kinematics(c_geometry_model(data))
        rc = kc.simulate(np.linspace(0.0, t_c, 1001))
        jc = rc.coordinates.index("aileron_r")
        got = (rc.q[-1, jc], rc.qd[-1, jc], rc.qdd[-1, jc])
        ok = all(abs(g - c) <= C_TOL_DEG for g, c in zip(got, c_vals))
        d = abs(ail_c_sample[0] - c_vals[0])
        line = [f"aerolink aileron_r vs the C program's printed values, at its sample t = {t_c:.7f} s:",
                f"  seed YAML:  aerolink {ail_c_sample[0]:.6f} deg vs C {c_vals[0]:.6f} deg: diff {d:.1e} deg "
                f"{'OK' if d <= C_TOL_DEG else 'DIFFERS'} (tol {C_TOL_DEG:g})",
                "  C's points: (C, C1 at 80 mm from the pivot at -40 deg, as limit_full.c computes them; the YAML "
                "rounds them to 0.001 mm): " + ", ".join(f"{n} {g:.6f} vs {c:.6f}" for n, g, c in zip(names, got, c_vals))
                + f" {'OK' if ok else 'DIFFERS'} (tol {C_TOL_DEG:g})"]
        checks.append("\n".join(line))

    say("")
    say("Seed aileron linkage, sine sweep over t in [0, 2] s; us per sample (per step for kin.step)")
    for line in table(rows, c_us, cf_us):
        say(line)
    say("")
    say("Checks:")
    for c in checks:
        say("- " + c)
    say("")
    say("Machine: " + machine(pinned))
    return 0


if __name__ == "__main__":
    sys.exit(main())
