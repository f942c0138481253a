"""Forward dynamics of the seed linkage: aerolink against Exudyn, wall time, real-time factor and accuracy.

    python benchmarks/dynamics.py [--t-end 10] [--rtol 1e-4 3e-5 1e-5 1e-6 1e-8] [--h 1e-4 1e-3 1e-2]

The seed aileron linkage (examples/aileron.yaml: six bodies on revolute joints to
the wing, five rods, masses, gravity, thin-aerofoil hinge moments) with a
centring torsion spring on the stick (2e5 N mm/rad, 50 N mm s/rad), released at
rest from 5 deg of stick and integrated for --t-end seconds.  The stick angle is
sampled every 0.01 s.  In one run this measures:

1. aerolink ``Dynamics(model).run(times, rtol)`` for each --rtol, on two routes:
   the default, the compiled DOP853 of aerolink.dop853 (the step loop in numba
   around the compiled reduced equations), and ``method="DOP853"``, scipy's
   DOP853 (solve_ivp) on the same right-hand side; best of --repeats wall
   times after a warm-up run, real-time factor (simulated / wall time), the max
   abs stick error against an aerolink reference run (scipy's DOP853 at rtol
   1e-12) and the kernel evaluations of one run;
2. Exudyn ``SolveDynamic`` (generalized-alpha, spectral radius 0.9, Exudyn's
   defaults) at each fixed step --h, on two Exudyn models of the same linkage,
   both built here from the model's numbers in SI units:
   - "rigid bodies": six ObjectRigidBody (Euler parameters) on RevoluteJoints to
     the ground, five DistanceConstraints, gravity as LoadMassProportional, the
     stick spring and the hinge moments as TorsionalSpringDampers;
   - "kinematic tree": one ObjectKinematicTree in the six joint angles (minimal
     coordinates, as benchmarks/kinematics.py builds it, here with masses),
     closed by five DistanceConstraints; springs and constant hinge torques as
     the tree's joint P/D gains and joint force vector;
   wall time of one SolveDynamic each (model building and Assemble excluded),
   real-time factor and the max abs stick error against the same reference.

Hinge moments as aerolink applies them: torque ``sign * H`` about the surface's
hinge axis, ``H = q S c (ch0 + ch_alpha alpha + ch_delta delta)``, ``delta =
sign * theta``, sign from ``aerolink.statics.surface_signs``; that is a constant
torque ``sign q S c (ch0 + ch_alpha alpha)`` plus a torsional spring of stiffness
``-q S c ch_delta`` per rad.  Gravity acts at each centre of mass.  The other
bodies start on the constraints, at aerolink's assembled angles at t = 0.

A benchmark, not a test: it prints numbers and asserts nothing.
"""
from __future__ import annotations

import argparse
import importlib.util
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import aerolink
from aerolink.dynamics import Dynamics
from aerolink.kinematics import Kinematics
from aerolink.statics import surface_signs

ROOT = Path(__file__).resolve().parents[1]
OUTPUT_DT = 0.01           # s, stick angle samples
REF_RTOL = 1e-12           # the aerolink reference
AGREE_DEG = 0.01           # Exudyn at the smallest h must match the reference to this


def _sibling(name: str):
    """benchmarks/<name>.py as a module (benchmarks/ is not a package)."""
    spec = importlib.util.spec_from_file_location(f"_bench_{name}", Path(__file__).with_name(f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


bench_kin = _sibling("kinematics")          # rotation(), timed(), machine()


def say(*args) -> None:
    print(*args, flush=True)


def model():
    d = aerolink.load(ROOT / "examples" / "aileron.yaml").to_dict()
    d["elements"] = {"centring": {"type": "torsion_spring", "coordinate": "stick", "stiffness": 2.0e5,
                                  "damping": 50.0}}
    d["initial"] = {"stick": {"q": 5.0, "qd": 0.0}}
    return aerolink.model_from_dict(d)


# ---- aerolink ------------------------------------------------------------------------------------------

def bench_aerolink(dyn: Dynamics, times, rtols, repeats):
    """The reference run (scipy's DOP853, rtol 1e-12) and, per rtol and route (compiled DOP853
    "aerolink.dop853", scipy "DOP853"): (rtol, route, best and first wall time, max |stick error|
    deg, kernel evaluations of one run)."""
    dyn.run(times[:3], REF_RTOL)                         # warm-up (numba kernel load)
    dyn.run(times[:3], REF_RTOL, "DOP853")
    t_ref, ref = bench_kin.timed(lambda: dyn.run(times, REF_RTOL, "DOP853"))
    stick_ref = ref.kinematics.coordinate("stick")
    rows = []
    for rtol in rtols:
        for route, method in (("aerolink.dop853", None), ("scipy DOP853", "DOP853")):
            r = dyn.run(times, rtol, method)             # warm-up at this tolerance
            runs = []
            for _ in range(repeats):
                dt, r = bench_kin.timed(lambda rtol=rtol, method=method: dyn.run(times, rtol, method))
                runs.append(dt)
            rows.append((rtol, route, min(runs), runs[0],
                         float(np.abs(r.kinematics.coordinate("stick") - stick_ref).max()),
                         evaluations(dyn, times, rtol, method)))
    return ref, t_ref, rows


def evaluations(dyn: Dynamics, times, rtol, method) -> int:
    """Kernel evaluations (right-hand sides, dense-output stages, event evaluations) of one run."""
    import aerolink.dop853 as dop853

    c, count = dyn.compiled, [0]
    if c is None:
        return -1
    if method is None:
        solve = dop853.solve

        def counted(*a, **kw):
            s = solve(*a, **kw)
            count[0] += s.nfev
            return s

        dop853.solve = counted
        try:
            dyn.run(times, rtol)
        finally:
            dop853.solve = solve
        return count[0]
    derivative = c.derivative

    def counted(*a, **kw):
        count[0] += 1
        return derivative(*a, **kw)

    c.derivative = counted
    try:
        dyn.run(times, rtol, method)
    finally:
        del c.derivative
    return count[0] - len(times)                        # (less the outputs' evaluations in _result)


# ---- the linkage in SI numbers, for Exudyn --------------------------------------------------------------

@dataclass
class Linkage:
    """Everything the Exudyn models need, SI units (m, kg, N, rad), bodies in the model's order."""

    names: list            # body names
    O: np.ndarray          # (n, 3) joint origins
    U: np.ndarray          # (n, 3) unit joint axes
    mass: np.ndarray       # (n,)
    com: np.ndarray        # (n, 3) centres of mass, global, design position
    inertia: np.ndarray    # (n, 3, 3) about the centre of mass, global axes at the design position
    points: dict           # name -> (body index, (3,) global at the design position)
    rods: list             # (point, point, length)
    k: np.ndarray          # (n,) joint spring stiffness, N m/rad: torque -k theta on the body
    d: np.ndarray          # (n,) joint damping, N m s/rad: torque -d theta_t
    tau0: np.ndarray       # (n,) constant joint torque, N m, positive about the axis
    gravity: np.ndarray    # (3,) m/s^2
    q0: np.ndarray         # (n,) rad, initial joint angles (aerolink's assembled configuration at t = 0)


def linkage(m, q0_deg: dict) -> Linkage:
    """The model's numbers in SI.  Hinge moments and torsion springs become joint springs and torques."""
    u = m.units
    if (u.length, u.angle, u.force, u.mass) != ("mm", "deg", "N", "kg"):
        raise RuntimeError(f"the Exudyn models expect mm, deg, N, kg; got {u}")
    mm, Nmm = 1e-3, 1e-3
    names = list(m.bodies)
    idx = {b: i for i, b in enumerate(names)}
    n = len(names)
    O, U, mass, com, inertia = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
    for i, b in enumerate(names):
        body = m.bodies[b]
        if body.joint.type != "revolute" or body.joint.parent != m.ground:
            raise RuntimeError(f"body {b}: the Exudyn models take revolute joints to the ground only")
        O[i] = np.asarray(body.joint.origin) * mm
        U[i] = np.asarray(body.joint.axis) / np.linalg.norm(body.joint.axis)
        mass[i] = body.mass
        com[i] = np.asarray(body.com) * mm
        Ixx, Iyy, Izz, Ixy, Ixz, Iyz = body.inertia
        inertia[i] = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]) * mm * mm   # as aerolink reads it
    points = {p: (idx[v.body], np.asarray(v.at) * mm) for p, v in m.points.items()}
    rods = []
    for name, c in m.constraints.items():
        if c.type != "rod" or c.mass is not None:
            raise RuntimeError(f"constraint {name}: the Exudyn models take massless rods only")
        a, b = c.between
        rods.append((a, b, (c.length if c.length is not None else m.design_distance(a, b)) * mm))
    k, d, tau0 = np.zeros(n), np.zeros(n), np.zeros(n)
    for name, el in m.elements.items():
        if el.type != "torsion_spring" or el.free_play:
            raise RuntimeError(f"element {name}: the Exudyn models take torsion springs without free play only")
        j = idx[el.coordinate]
        k[j] += el.stiffness * Nmm
        d[j] += el.damping * Nmm
        tau0[j] += el.stiffness * math.radians(el.neutral) * Nmm
    for name, sign in surface_signs(Kinematics(m)).items():
        s = m.surfaces[name]
        hm = s.hinge_moment
        if hm.constant is not None or hm.table is not None:
            raise RuntimeError(f"surface {name}: the Exudyn models take coefficient hinge moments only")
        qSc = hm.q * hm.S * hm.c                     # N mm
        j = idx[s.body]
        tau0[j] += sign * qSc * ((hm.ch0 or 0.0) + (hm.ch_alpha or 0.0) * math.radians(hm.alpha)) * Nmm
        k[j] += -qSc * hm.ch_delta * Nmm             # torque qSc ch_delta theta = -k theta
    if m.drivers and any(dr.force is not None for dr in m.drivers.values()):
        raise RuntimeError("the Exudyn models take released drivers without force laws only")
    if m.loads:
        raise RuntimeError("the Exudyn models take no loads")
    g = np.zeros(3) if m.gravity is None else np.asarray(m.gravity) * mm
    q0 = np.radians([q0_deg[b] for b in names])
    return Linkage(names, O, U, mass, com, inertia, points, rods, k, d, tau0, g, q0)


# ---- Exudyn ---------------------------------------------------------------------------------------------

def exudyn_settings(exu, t_end: float, h: float):
    s = exu.SimulationSettings()
    s.solution.file.write = False
    s.solution.sensors.writePeriod = OUTPUT_DT
    s.show.computationTime = False
    s.show.statistics = False
    ti = s.timeIntegration
    ti.endTime = t_end
    ti.numberOfSteps = round(t_end / h)
    ti.verboseMode = 0
    # solverType GeneralizedAlpha, spectralRadius 0.9, Newton tolerances: Exudyn's defaults
    return s


def exudyn_rigid(exu, L: Linkage):
    """Six rigid bodies (reference point at the centre of mass, design pose as reference, initial pose
    turned about the joint axis by q0), revolute joints, distance constraints, gravity, joint
    TorsionalSpringDampers.  Returns (SystemContainer, mbs, sensor, reader: sensor data -> stick angle deg)."""
    from exudyn.itemInterface import SensorBody
    from exudyn.utilities import RigidBodyInertia

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.CreateGround()
    bodies = []
    for i in range(len(L.names)):
        R = bench_kin.rotation(L.U[i], L.q0[i])
        c, o = L.com[i], L.O[i]
        b = mbs.CreateRigidBody(
            referencePosition=list(c), inertia=RigidBodyInertia(L.mass[i], L.inertia[i], [0.0, 0.0, 0.0],
                                                                inertiaTensorAtCOM=True),
            initialDisplacement=list(o + R @ (c - o) - c), initialRotationMatrix=R, gravity=list(L.gravity),
            nodeType=exu.NodeType.RotationEulerParameters, show=False)
        bodies.append(b)
        mbs.CreateRevoluteJoint(itemNumbers=[ground, b], position=list(o), axis=list(L.U[i]), show=False)
        if L.k[i] or L.d[i] or L.tau0[i]:
            if L.k[i] > 0:       # restoring torque -k (theta - offset): the constant part as an offset
                extra = {"offset": L.tau0[i] / L.k[i]}
            else:                # Exudyn's constant torque enters like the spring torque: -torque on the body
                extra = {"torque": -L.tau0[i]}
            mbs.CreateTorsionalSpringDamper(itemNumbers=[ground, b], position=list(o), axis=list(L.U[i]),
                                            stiffness=L.k[i], damping=L.d[i], show=False, **extra)
    for a, c, length in L.rods:
        (ia, pa), (ic, pc) = L.points[a], L.points[c]
        mbs.CreateDistanceConstraint(itemNumbers=[bodies[ia], bodies[ic]], localPosition0=list(pa - L.com[ia]),
                                     localPosition1=list(pc - L.com[ic]), distance=length, show=False)
    j = L.names.index("stick")
    sensor = mbs.AddSensor(SensorBody(bodyNumber=bodies[j], storeInternal=True, writeToFile=False,
                                      outputVariableType=exu.OutputVariableType.RotationMatrix))
    mbs.Assemble()
    u = L.U[j]

    def stick(data):            # angle about the stick axis from the rotation matrix (design pose = identity)
        R = data[:, 1:].reshape(-1, 3, 3)
        s = 0.5 * np.einsum("k,Nk->N", u, np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0],
                                                     R[:, 1, 0] - R[:, 0, 1]], axis=1))
        c = 0.5 * (np.einsum("Nii->N", R) - 1.0)
        return np.degrees(np.arctan2(s, c))

    return SC, mbs, sensor, stick


def exudyn_tree(exu, L: Linkage):
    """An ObjectKinematicTree of six revolute links on the ground in the joint angles (link frames: joint
    origin, global axes at the design position), closed by DistanceConstraints; joint springs, dampers
    and constant torques as the tree's P and D gains and joint force vector.  Returns as exudyn_rigid."""
    from exudyn.itemInterface import (DistanceConstraint, MarkerKinematicTreeRigid, NodeGenericODE2,
                                      ObjectKinematicTree, SensorNode)

    axis_type = {(1, 0, 0): exu.JointType.RevoluteX, (0, 1, 0): exu.JointType.RevoluteY,
                 (0, 0, 1): exu.JointType.RevoluteZ}
    try:
        types = [axis_type[tuple(round(c) for c in u)] for u in L.U]
    except KeyError:
        raise RuntimeError("a joint axis is not a global axis (the kinematic tree takes only x, y, z)") from None
    n = len(L.names)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    node = mbs.AddNode(NodeGenericODE2(referenceCoordinates=[0.0] * n, initialCoordinates=list(L.q0),
                                       initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    tree = mbs.AddObject(ObjectKinematicTree(
        nodeNumber=node, jointTypes=types, linkParents=[-1] * n, gravity=list(L.gravity),
        jointTransformations=exu.Matrix3DList([np.eye(3)] * n), jointOffsets=exu.Vector3DList(list(L.O)),
        linkInertiasCOM=exu.Matrix3DList(list(L.inertia)), linkCOMs=exu.Vector3DList(list(L.com - L.O)),
        linkMasses=list(L.mass), jointForceVector=list(L.tau0), jointPControlVector=list(L.k),
        jointDControlVector=list(L.d), jointPositionOffsetVector=[0.0] * n, jointVelocityOffsetVector=[0.0] * n, visualization={"show": False, "showLinks": False, "showJoints": False,
                                                      "color": [-1.0] * 4, "graphicsDataList": []}))
    marker = {p: mbs.AddMarker(MarkerKinematicTreeRigid(objectNumber=tree, linkNumber=b,
                                                        localPosition=list(x - L.O[b])))
              for p, (b, x) in L.points.items()}
    for a, c, length in L.rods:
        mbs.AddObject(DistanceConstraint(markerNumbers=[marker[a], marker[c]], distance=length))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False,
                                      outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()
    j = L.names.index("stick")
    return SC, mbs, sensor, lambda data: np.degrees(data[:, 1 + j])


def bench_exudyn(exu, build, L: Linkage, t_end: float, h: float):
    """(wall time of SolveDynamic, sensor times (N,), stick angle deg (N,)) or raise RuntimeError."""
    _sc, mbs, sensor, stick = build(exu, L)         # the SystemContainer must outlive the solve
    s = exudyn_settings(exu, t_end, h)
    dt, ok = bench_kin.timed(lambda: mbs.SolveDynamic(s))
    if not ok:
        raise RuntimeError("SolveDynamic did not finish")
    data = np.array(mbs.GetSensorStoredData(sensor))
    return dt, data[:, 0], stick(data)


def stick_error(t_ex, stick_ex, times, stick_ref, dyn: Dynamics):
    """Max abs stick difference (deg) at Exudyn's sample times, against the reference: at the matching
    reference samples, or (if Exudyn's times are off the output grid) a reference run at Exudyn's times."""
    k = np.rint(t_ex / OUTPUT_DT).astype(int)
    on_grid = (k >= 0) & (k < times.size)
    on_grid[on_grid] &= np.abs(times[k[on_grid]] - t_ex[on_grid]) < 1e-9
    if on_grid.all():
        ref = stick_ref[k]
    else:
        ref = dyn.run(t_ex, REF_RTOL, "DOP853").kinematics.coordinate("stick")
    return float(np.abs(stick_ex - ref).max())


def exudyn_section(m, q0: dict, T: float, hs, times, stick_ref, dyn: Dynamics):
    """Both Exudyn models at every h: table rows and check lines ("Exudyn: not installed" without it)."""
    try:
        import exudyn as exu
    except ImportError:
        say("Exudyn: not installed")
        return [("Exudyn", "-", "-", "-", "not installed (pip install -e '.[bench]')")], ["Exudyn: not installed"]
    try:
        L = linkage(m, q0)
    except RuntimeError as e:
        return [("Exudyn", "-", "-", "-", f"not measured ({e})")], [f"Exudyn: not measured ({e})"]
    rows, checks, got = [], [], {}
    checks.append("Exudyn initial angles (aerolink assembled at t = 0): "
                  + ", ".join(f"{b} {math.degrees(q):.6g}" for b, q in zip(L.names, L.q0)) + " deg; hinge moments "
                  + "; ".join(f"{b} {L.tau0[i]:.6g} N m - {L.k[i]:.6g} N m/rad theta"
                              for i, b in enumerate(L.names) if b != "stick" and L.k[i]))
    hs = sorted(hs)
    for label, build in (("rigid bodies", exudyn_rigid), ("kinematic tree", exudyn_tree)):
        for h in hs:
            tag = f"Exudyn {exu.__version__} {label}, h {h:g}"
            say(f"  {tag}")
            try:
                dt, t_ex, stick_ex = bench_exudyn(exu, build, L, T, h)
                err = stick_error(t_ex, stick_ex, times, stick_ref, dyn)
            except Exception as e:  # noqa: BLE001 - a failing Exudyn run is reported, not fatal
                msg = " ".join(str(e).split())
                rows.append((tag, "-", "-", "-", f"failed ({type(e).__name__}: {msg[:160]})"))
                continue
            got[label, h] = (t_ex, stick_ex, err)
            rows.append((tag, f"{dt:.3f}", f"{T / dt:.2f}x", f"{err:.1e}",
                         f"1 run, {round(T / h)} steps, {t_ex.size} samples to t = {t_ex[-1]:g} s"))
        if (label, hs[0]) in got:
            t_ex, stick_ex, err = got[label, hs[0]]
            line = (f"Exudyn {label} at h {hs[0]:g} vs aerolink reference: max |stick diff| {err:.1e} deg "
                    f"{'OK' if err <= AGREE_DEG else 'MISMATCH'} (tol {AGREE_DEG:g} deg); stick at t = {t_ex[-1]:g} s "
                    f"{stick_ex[-1]:.6g} deg vs {stick_ref[-1]:.6g}")
            if len(hs) > 1 and (label, hs[1]) in got:
                order = math.log(got[label, hs[1]][2] / err) / math.log(hs[1] / hs[0])
                line += f"; error order from h {hs[1]:g} to {hs[0]:g}: {order:.2f}"
            checks.append(line)
    a, b = got.get(("rigid bodies", hs[0])), got.get(("kinematic tree", hs[0]))
    if a is not None and b is not None and a[0].shape == b[0].shape and np.allclose(a[0], b[0]):
        checks.append(f"Exudyn rigid bodies vs kinematic tree at h {hs[0]:g}: max |stick diff| "
                      f"{np.abs(a[1] - b[1]).max():.1e} deg")
    return rows, checks


# ---- the report -----------------------------------------------------------------------------------------

def table(rows) -> list[str]:
    head = ("tool / setting", "wall time s", "real-time factor", "max |stick error| deg", "note")
    cells = [head] + [tuple(r) for r in rows]
    width = [max(len(r[k]) for r in cells) for k in range(len(head))]
    line = lambda r: "| " + " | ".join(c.ljust(w) if k in (0, 4) else c.rjust(w)
                                       for k, (c, w) in enumerate(zip(r, width))) + " |"
    rule = "|" + "|".join(("-" * (w + 1) + ":") if k not in (0, 4) else "-" * (w + 2)
                          for k, w in enumerate(width)) + "|"
    return [line(cells[0]), rule] + [line(r) for r in cells[1:]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=10.0, help="simulated time, s (default 10)")
    ap.add_argument("--rtol", type=float, nargs="+", default=[1e-4, 3e-5, 1e-5, 1e-6, 1e-8], help="aerolink tolerances")
    ap.add_argument("--repeats", type=int, default=3, help="timed aerolink runs per rtol (best reported)")
    ap.add_argument("--h", type=float, nargs="+", default=[1e-4, 1e-3, 1e-2], help="Exudyn step sizes, s")
    ap.add_argument("--no-pin", action="store_true", help="do not pin this process to CPU 0")
    args = ap.parse_args(argv)
    if args.t_end <= 0 or args.repeats < 1:
        ap.error("--t-end must be positive and --repeats at least 1")

    pinned = False
    if not args.no_pin and hasattr(os, "sched_setaffinity") and 0 in os.sched_getaffinity(0):
        os.sched_setaffinity(0, {0})
        pinned = True

    T = args.t_end
    m = model()
    dyn = Dynamics(m)
    times = np.linspace(0.0, T, round(T / OUTPUT_DT) + 1)
    say(f"seed linkage with masses, gravity, hinge moments and a centring spring, released from 5 deg of stick; "
        f"{T:g} s simulated, stick sampled every {OUTPUT_DT:g} s")
    rows, checks = [], []

    say(f"[1] aerolink Dynamics.run (route {dyn.route}), reference rtol {REF_RTOL:g}, then rtol "
        f"{', '.join(f'{r:g}' for r in args.rtol)} x {args.repeats}")
    ref, t_ref, al_rows = bench_aerolink(dyn, times, args.rtol, args.repeats)
    stick_ref = ref.kinematics.coordinate("stick")
    for rtol, route, best, first, err, nfev in al_rows:
        rows.append((f"aerolink rtol {rtol:g}, {route}", f"{best:.3f}", f"{T / best:.2f}x", f"{err:.1e}",
                     f"best of {args.repeats} after a warm-up; first {first:.3f} s; {nfev} kernel evaluations"))
    rows.append((f"aerolink rtol {REF_RTOL:g}, scipy DOP853 (reference)", f"{t_ref:.3f}", f"{T / t_ref:.2f}x",
                 "0 (ref.)", "1 run"))
    r10 = dyn.run(times, 1e-10, "DOP853")
    n10 = dyn.run(times, 1e-10)
    checks.append(f"aerolink reference: rtol 1e-10 vs {REF_RTOL:g}, max |stick diff| "
                  f"{np.abs(r10.kinematics.coordinate('stick') - stick_ref).max():.1e} deg (scipy DOP853), "
                  f"{np.abs(n10.kinematics.coordinate('stick') - stick_ref).max():.1e} deg (aerolink.dop853); "
                  f"the two routes at rtol 1e-10: "
                  f"{np.abs(n10.kinematics.coordinate('stick') - r10.kinematics.coordinate('stick')).max():.1e} deg")
    E = ref.kinetic + ref.potential + ref.dissipated - ref.applied
    checks.append(f"aerolink reference energy balance (kinetic + potential + dissipated - applied): drift "
                  f"{np.abs(E - E[0]).max():.2g} N mm over the run (kinetic energy peaks at {ref.kinetic.max():.3g} N mm)")
    checks.append(f"aerolink stick: {stick_ref[0]:g} deg at t = 0, {stick_ref[-1]:.6g} deg at t = {T:g} s, "
                  f"range [{stick_ref.min():.4g}, {stick_ref.max():.4g}] deg")

    q0 = dict(zip(ref.kinematics.coordinates, ref.kinematics.q[0]))
    freq, _ = dyn.modes()                              # about the design position (stick 0)
    checks.append("aerolink natural frequency about the neutral stick: "
                  + ", ".join(f"{f:.4g} Hz (period {1 / f:.4g} s)" for f in np.atleast_1d(freq)))
    say("[2] Exudyn SolveDynamic (generalized-alpha), h = " + ", ".join(f"{h:g}" for h in args.h))
    ex_rows, ex_checks = exudyn_section(m, q0, T, args.h, times, stick_ref, dyn)
    rows += ex_rows
    checks += ex_checks

    say("")
    say(f"Seed linkage, forward dynamics over {T:g} s; wall time s, real-time factor = simulated / wall time, "
        f"stick error against aerolink rtol {REF_RTOL:g} at the {OUTPUT_DT:g} s samples")
    say("")
    for line in table(rows):
        say(line)
    say("")
    say("Checks:")
    for c in checks:
        say("- " + c)
    say("")
    say("Machine: " + bench_kin.machine(pinned).replace("Python and C pinned", "pinned"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
