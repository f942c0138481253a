"""Command line: ``aerolink check | simulate | sweep | loads | travel | equations | report``.

A thin layer over the library.

Exit codes: 0 success, 2 bad input (the model file or the arguments), 3 a
linkage that cannot be solved (assembly, convergence, toggle).  Errors are one
line on stderr; output files are written whole or not at all.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
from pathlib import Path

import numpy as np

from . import __version__
from .errors import ModelError, SolveError
from .tables import FORMATS

TABLES = set(FORMATS)
"""Extensions of the table files the commands write."""
from .yamlio import load


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="aerolink", description="Kinematics of aircraft control linkages (MBS min).")
    p.add_argument("--version", action="version", version=f"aerolink {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    c = sub.add_parser("check", help="structural analysis: Table 1, mobility, redundant equations")
    c.add_argument("model", help="model file (YAML)")
    c.add_argument("--json", action="store_true", help="print JSON instead of text")

    s = _timed(sub.add_parser("simulate", help="positions, velocities, accelerations along the drivers' motion"))
    _outputs(s)
    w = _swept(sub.add_parser("sweep", help="quasi-static sweep of one driver; derivatives are with respect to its value"))
    _outputs(w)
    ld = _swept(sub.add_parser("loads", help="statics along a sweep: driver efforts, rod forces, joint reactions"))
    ld.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")
    pc = ld.add_argument_group("pilot-force case (instead of hinge moments and loads)")
    pc.add_argument("--grip", metavar="POINT", help="point the pilot's force acts at")
    pc.add_argument("--pilot-force", metavar="F|PRESET",
                    help="grip force in the model's force unit along the grip's motion, or a preset: "
                         "far23-aileron-stick (67 lbf), far23-elevator-stick (167), far23-elevator-wheel (200), "
                         "far23-rudder (200), far25-aileron-stick (100), far25-elevator-stick (250), far25-rudder (300)")
    pc.add_argument("--lock", metavar="BODY", help="body held fixed to react the force (a surface horn, a stop)")

    eq = sub.add_parser("equations", help="the constraint equations and point kinematics, written out (SymPy)")
    eq.add_argument("model")
    fmt = eq.add_mutually_exclusive_group()
    fmt.add_argument("--latex", action="store_true", help="LaTeX (default)")
    fmt.add_argument("--text", action="store_true", help="plain text")

    rp = sub.add_parser("report", help="a self-contained HTML report: structure, plots, 3-D animation, equations")
    rp.add_argument("model")
    rp.add_argument("-o", "--output", required=True, metavar="OUT.html")
    rp.add_argument("--t-end", type=float, default=2.0, metavar="T", help="simulated time, s (default 2)")
    rp.add_argument("--dt", type=float, default=0.02, metavar="DT", help="time step, s (default 0.02)")
    rp.add_argument("--study", metavar="STUDY.yaml", help="run this study file and add its histograms and tornado "
                                                          "charts")

    iv = _timed(sub.add_parser("inverse", help="inverse dynamics along the drivers' motion: efforts, rod forces, "
                                               "reactions"))
    iv.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")

    dy = _timed(sub.add_parser("dynamics", help="forward dynamics with the drivers released (or their force laws)"))
    dy.add_argument("--rtol", type=float, default=1e-8, metavar="R",
                    help="integrator relative tolerance (default 1e-8: positions to about 1e-7 relative)")
    dy.add_argument("--method", choices=["DOP853", "RK45", "Radau", "BDF", "LSODA"], default="DOP853",
                    help="scipy.integrate.solve_ivp method (default DOP853; Radau or BDF for stiff models)")
    dy.add_argument("--stiff", action="store_true", help="same as --method Radau")
    dy.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")

    mo = sub.add_parser("modes", help="natural frequencies about a position, drivers free (or --lock)")
    mo.add_argument("model")
    mo.add_argument("--at", type=float, nargs="*", metavar="INPUT", help="value of each driver (default 0)")
    mo.add_argument("--lock", metavar="DRIVER[,DRIVER]", help="hold these drivers fixed (e.g. the stick, for the "
                                                               "surfaces against the control-system stiffness)")
    mo.add_argument("--json", action="store_true")

    sd = sub.add_parser("study", help="tolerance Monte Carlo over the travel (batched closed form)")
    sd.add_argument("model")
    sd.add_argument("study", help="study file (YAML)")
    sd.add_argument("-o", "--output", required=True, metavar="SAMPLES.parquet", help="one row per sample")
    sd.add_argument("--summary", metavar="SUMMARY.json", help="write the summary as JSON")
    sd.add_argument("--report", metavar="STUDY.html", help="histograms and tornado charts (self-contained HTML)")
    where = sd.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="run on a local Dask cluster of N worker processes")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask cluster")

    op = sub.add_parser("optimize", help="hard-point optimisation: targets and constraints on responses")
    op.add_argument("model")
    op.add_argument("opt", help="optimisation file (YAML)")
    op.add_argument("-o", "--output", required=True, metavar="OPTIMISED.yaml", help="the optimised model")
    op.add_argument("--json", action="store_true")

    rg = sub.add_parser("rig", help="solve adjustable rod lengths that put coordinates at values, drivers at zero")
    rg.add_argument("model")
    rg.add_argument("--hold", required=True, metavar="BODY=VALUE,...", help="e.g. aileron_r=0,aileron_l=0")
    rg.add_argument("--adjust", required=True, metavar="ROD,...", help="e.g. CD,C1D1")
    rg.add_argument("--json", action="store_true")
    rg.add_argument("-o", "--output", metavar="RIGGED.yaml", help="write the rigged model")

    tr = sub.add_parser("travel", help="travel summary: deflections, gearing, differential, transmission angles")
    tr.add_argument("model")
    tr.add_argument("--driver", metavar="NAME", help="the driver (default: the model's only one)")
    tr.add_argument("--threshold", type=float, default=30.0, metavar="DEG",
                    help="warn below this transmission angle (default 30 deg)")
    tr.add_argument("--json", action="store_true", help="print JSON instead of text")
    return p


def _timed(p):
    p.add_argument("model", help="model file (YAML)")
    p.add_argument("--t-end", type=float, required=True, metavar="T", help="end time, s")
    p.add_argument("--dt", type=float, required=True, metavar="DT", help="time step, s")
    return p


def _swept(p):
    p.add_argument("model", help="model file (YAML)")
    p.add_argument("--driver", required=True, metavar="NAME")
    p.add_argument("--from", dest="start", type=float, required=True, metavar="A", help="first value, driver's unit")
    p.add_argument("--to", dest="stop", type=float, required=True, metavar="B", help="last value, driver's unit")
    p.add_argument("--steps", type=int, required=True, metavar="N", help="number of values, A to B inclusive")
    return p


def _outputs(p):
    p.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")
    p.add_argument("--columns", metavar="C1,C2", help="columns to write, e.g. q:aileron_r,q:aileron_l (default: all)")
    p.add_argument("--plot", metavar="OUT.png", help="plot the coordinates to this image file")
    p.add_argument("--method", choices=("auto", "closed-form", "newton"), default="auto",
                   help="closed form where the linkage allows (auto, default), or Newton-Raphson")


def _writable(path: str | None, option: str, formats: set[str] | None = None) -> None:
    """Refuse an output path before any work is done, so nothing is half written."""
    if path is None:
        return
    p = Path(path)
    if not path:
        raise ModelError(option, "needs a file name")
    if p.is_dir():
        raise ModelError(option, f"'{path}' is a directory")
    if not p.resolve().parent.is_dir():
        raise ModelError(option, f"directory of '{path}' does not exist")
    if formats is not None and p.suffix.lower().lstrip(".") not in formats:
        raise ModelError(option, f"cannot write '{p.suffix or path}' files; use one of {', '.join(sorted(formats))}")


def _plot_formats() -> set[str]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return set(FigureCanvasAgg(Figure()).get_supported_filetypes())


def _times(t_end: float, dt: float) -> np.ndarray:
    if not (math.isfinite(t_end) and t_end >= 0):
        raise ModelError("--t-end", f"must be a finite time >= 0 s, got {t_end:g}")
    if not (math.isfinite(dt) and dt > 0):
        raise ModelError("--dt", f"must be a positive time step, got {dt:g}")
    n = int(math.floor(t_end / dt + 1e-9)) + 1
    if n > 10_000_000:
        raise ModelError("--dt", f"{n} samples is too many for one run")
    return np.arange(n) * dt


def _column_list(text: str | None, names: list[str]) -> list[str]:
    """The columns to write: the variable first, then the chosen ones in the given order."""
    if text is None:
        return names
    chosen = [c.strip() for c in text.split(",") if c.strip()]
    unknown = [c for c in chosen if c not in names]
    if unknown or not chosen:
        raise ModelError("--columns", f"unknown column(s) {', '.join(unknown) or '(none given)'}; "
                         f"available: {', '.join(names[1:8])}, ... (see the CSV header of a full run)")
    return [names[0]] + [c for c in dict.fromkeys(chosen) if c != names[0]]


class _Summary:
    """Running extremes of a streamed run, for the lines printed at the end."""

    def __init__(self):
        self.count, self.qmin, self.qmax, self.residual, self.ratio = 0, None, None, 0.0, {}

    def add(self, r) -> None:
        self.count += len(r)
        lo, hi = r.q.min(axis=0), r.q.max(axis=0)
        self.qmin = lo if self.qmin is None else np.minimum(self.qmin, lo)
        self.qmax = hi if self.qmax is None else np.maximum(self.qmax, hi)
        self.residual = max(self.residual, float(r.residual.max(initial=0.0)))
        for rod, x in (r.toggle_ratio or {}).items():
            self.ratio[rod] = max(self.ratio.get(rod, 0.0), float(x.max(initial=0.0)))
        self.first = getattr(self, "first", r.values[0])
        self.last, self.r = r.values[-1], r

    def text(self, kin) -> str:
        r, model = self.r, kin.model
        var = "t" if r.variable == "time" else r.driver
        lines = [f"{self.count} samples, {var} from {self.first:g} to {self.last:g} ({kin.method}); "
                 f"largest constraint residual {self.residual:.2g} {model.units.length}",
                 f"{'coordinate':<16} {'min':>12} {'max':>12}  unit"]
        for j, name in enumerate(r.coordinates):
            unit = model.units.angle if r.is_angle[j] else model.units.length
            lines.append(f"{name:<16} {self.qmin[j]:>12.6g} {self.qmax[j]:>12.6g}  {unit}")
        if self.ratio:
            lines.append("closest approach to dead centre, max |d|/sqrt(a^2+b^2) (1 = toggle): "
                         + ", ".join(f"{k} {v:.4f}" for k, v in self.ratio.items()))
        for j, name in enumerate(r.coordinates):
            joint = model.bodies[name].joint
            unit = model.units.angle if r.is_angle[j] else model.units.length
            if getattr(joint, "max", None) is not None and self.qmax[j] > joint.max:
                lines.append(f"warning: {name} passes its stop max {joint.max:g} {unit} (reaches {self.qmax[j]:.6g})")
            if getattr(joint, "min", None) is not None and self.qmin[j] < joint.min:
                lines.append(f"warning: {name} passes its stop min {joint.min:g} {unit} (reaches {self.qmin[j]:.6g})")
        return "\n".join(lines)


def _progress(total: int, kin):
    """A progress bar on a terminal for runs that take more than a second or two, else nothing."""
    import contextlib

    slow = total > (300_000 if kin.method == "closed-form" else 400)
    if not (slow and sys.stderr.isatty()):
        return contextlib.nullcontext(None)
    from rich.console import Console
    from rich.progress import Progress

    return Progress(console=Console(stderr=True), transient=True)


def _run_motion(args, model) -> int:
    from .kinematics import CHUNK, Kinematics, KinematicsResult
    from .tables import TableWriter

    kin = Kinematics(model, args.method)
    if args.command == "simulate":
        values, driver = _times(args.t_end, args.dt), None
    else:
        values, driver = _sweep_values(args, model), args.driver
    variable = "time" if driver is None else "input"
    columns = _column_list(args.columns, KinematicsResult.column_names(variable, kin.cm.coordinates,
                                                                       kin.cm.point_names))
    stride = max(1, len(values) // 20_000)               # plot at most about 20000 points
    summary, shown = _Summary(), []
    writer = TableWriter(args.output) if args.output else contextlib.nullcontext(None)
    with writer as out, _progress(len(values), kin) as bar:
        task = bar.add_task("solving", total=len(values)) if bar is not None else None
        done = 0
        for chunk in kin.chunks(values, driver, max(stride, CHUNK // stride * stride)):
            if out is not None:
                cols = chunk.columns()
                out.write({c: cols[c] for c in columns})
            summary.add(chunk)
            if args.plot:
                shown.append(chunk.take(slice(0, None, stride)))
            done += len(chunk)
            if bar is not None:
                bar.update(task, completed=done)
        if args.plot:
            KinematicsResult.concat(shown).plot(args.plot)
    print(summary.text(kin))
    return 0


def _run(args) -> int:
    model = load(args.model)
    if args.command == "check":
        from . import closedform
        from .compiled import compile_model
        from .structure import analyse

        cm = compile_model(model)
        st = analyse(cm, model)
        solution = closedform.describe(closedform.plan(cm, st), cm)
        free = ()
        if st.dof_with_drivers > 0:
            from .dynamics import free_coordinates

            free = free_coordinates(model)[1]
        if args.json:
            print(json.dumps(st.to_dict() | {"solution": solution, "free_coordinates": list(free)}, indent=2))
        else:
            how = ("closed form, block by block: " + "; ".join(f"{b['equation']} -> {b['unknown']} ({b['kind']})"
                                                             for b in solution["blocks"])
                   if solution["method"] == "closed-form" else "Newton-Raphson (not every block has a closed form)")
            if free:
                how = (f"kinematics needs drivers for {st.dof_with_drivers} more freedom(s); forward dynamics "
                       f"takes {', '.join(free)} as independent coordinates")
            print(f"{st}\nsolution          {how}")
        return 0
    if args.command == "report":
        from .report import write_report

        _writable(args.output, "--output", {"html", "htm"})
        study = None
        if args.study:
            from .study import load_study, run_study

            study = run_study(model, load_study(args.study))
        write_report(model, args.output, args.t_end, args.dt, study)
        print(f"wrote {args.output}")
        return 0
    if args.command == "equations":
        from .equations import equations

        e = equations(model)
        print(e.text() if args.text else e.latex())
        return 0
    if args.command in ("inverse", "dynamics", "modes"):
        return _run_dynamics(args, model)
    if args.command == "study":
        return _run_study(args, model)
    if args.command == "optimize":
        from .optimize import load_opt, optimize
        from .tables import write_text
        from .yamlio import dumps

        _writable(args.output, "--output", {"yaml", "yml"})
        res = optimize(model, load_opt(args.opt))
        text = dumps(res.model)

        write_text(args.output, text)
        print(json.dumps(res.to_dict(), indent=2) if args.json else
              "\n".join([f"{'converged' if res.success else 'not converged'}: {res.message}"]
                        + [f"{k} = {v:.6g}" for k, v in res.values.items()]
                        + [f"{k}: {v:.6g}" for k, v in res.responses.items()]))
        return 0 if res.success else 3
    if args.command == "rig":
        return _run_rig(args, model)
    if args.command == "travel":
        from .travel import travel

        if not (math.isfinite(args.threshold) and 0 <= args.threshold <= 90):
            raise ModelError("--threshold", f"must be an angle from 0 to 90 deg, got {args.threshold:g}")
        res = travel(model, args.driver, args.threshold)
        print(json.dumps(res.to_dict(), indent=2) if args.json else res)
        return 0
    _writable(args.output, "--output", TABLES)
    if args.command == "loads":
        return _run_loads(args, model)
    _writable(args.plot, "--plot", _plot_formats() if args.plot is not None else None)
    return _run_motion(args, model)


def _run_dynamics(args, model) -> int:
    from .dynamics import Dynamics, inverse
    from .tables import TableWriter

    if args.command == "modes":
        dyn = Dynamics(model)
        if args.at is not None and len(args.at) != dyn.k:
            raise ModelError("--at", f"needs {dyn.k} value(s), one per driver ({', '.join(dyn.cm.driver_names)})")
        lock = [x.strip() for x in args.lock.split(",") if x.strip()] if args.lock else []
        freq, shapes = dyn.modes(args.at, lock=lock)
        if args.json:
            print(json.dumps({"frequencies": freq.tolist(), "coordinates": list(dyn.cm.driver_names),
                              "shapes": shapes.T.tolist()}, indent=2))
        else:
            print("natural frequencies [Hz]: " + ", ".join(f"{f:.6g}" for f in freq))
            if np.any(freq < 0):
                print("warning: negative values are modes of negative stiffness: the position is not a stable "
                      "equilibrium")
        return 0
    _writable(args.output, "--output", TABLES)
    times = _times(args.t_end, args.dt)
    if args.command == "inverse":
        res = inverse(model, times)
        cols = res.kinematics.columns() | res.columns()
    else:
        if not (math.isfinite(args.rtol) and 0 < args.rtol < 1):
            raise ModelError("--rtol", f"must be between 0 and 1, got {args.rtol:g}")
        res = Dynamics(model).run(times, args.rtol, "Radau" if args.stiff else args.method)
        cols = res.columns()
    if args.output:
        with TableWriter(args.output) as out:
            out.write(cols)
    keys = [k for k in cols if k.startswith(("effort:", "force:", "energy.", "q:"))]
    print(f"{len(times)} samples, t from 0 to {times[-1]:g} s")
    for k in keys:
        print(f"{k:<28} {cols[k].min():>14.6g} {cols[k].max():>14.6g}")
    return 0


def _run_study(args, model) -> int:
    from .study import load_study, run_study
    from .tables import TableWriter, write_text

    _writable(args.output, "--output", TABLES)
    _writable(args.summary, "--summary", {"json"})
    _writable(args.report, "--report", {"html", "htm"})
    study = load_study(args.study)
    if args.workers is None and args.scheduler is None:
        res = run_study(model, study)
    else:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ModelError("--workers/--scheduler", "needs Dask: pip install -e '.[dask]'") from None
        if args.workers is not None and args.workers < 1:
            raise ModelError("--workers", f"must be at least 1, got {args.workers}")
        try:
            cluster = (LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                    dashboard_address=None) if args.workers else None)
            client = Client(cluster if cluster is not None else args.scheduler, timeout=20)
        except (OSError, TimeoutError, ValueError) as e:
            raise ModelError("--scheduler", f"cannot reach the Dask scheduler ({e})") from None
        try:
            res = run_study(model, study, client)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    with TableWriter(args.output) as out:
        out.write(res.table)
    if args.summary:
        text = json.dumps(res.summary, indent=2)

        write_text(args.summary, text)
    if args.report:
        from .study import report_html

        page = report_html(res, f"Tolerance study of {model.name or 'the model'}")

        write_text(args.report, page)
    s = res.summary
    print(f"{s['samples']} samples, {s['failed']} failed (cannot assemble or toggle on the travel; kept as NaN)")
    print(f"{'response':<28} {'mean':>12} {'std':>12} {'p00135':>12} {'p99865':>12}")
    for name, r in s["responses"].items():
        if r["mean"] is None:
            print(f"{name:<28} every sample failed")
            continue
        print(f"{name:<28} {r['mean']:>12.6g} {r['std']:>12.4g} {r['p00135']:>12.6g} {r['p99865']:>12.6g}")
        for key, label in (("src", "regression"), ("sobol_first", "Sobol first-order")):
            if r.get(key):
                top = sorted(r[key].items(), key=lambda kv: -abs(kv[1]))[:3]
                print(f"  {label}: " + ", ".join(f"{k} {v:.3g}" for k, v in top))
        if r.get("sobol_note"):
            print(f"  Sobol: {r['sobol_note']}")
    return 0


def _run_rig(args, model) -> int:
    from .rig import rig
    from .tables import write_text
    from .yamlio import dumps

    _writable(args.output, "--output", {"yaml", "yml"})
    hold = {}
    for item in args.hold.split(","):
        name, eq, value = item.partition("=")
        try:
            hold[name.strip()] = float(value)
        except ValueError:
            raise ModelError("--hold", f"expected BODY=VALUE, got {item!r}") from None
        if not eq or not math.isfinite(hold[name.strip()]):
            raise ModelError("--hold", f"expected BODY=VALUE with a finite value, got {item!r}")
    res = rig(model, hold, [r.strip() for r in args.adjust.split(",") if r.strip()])
    if args.output:
        text = dumps(res.model)

        write_text(args.output, text)
    if args.json:
        print(json.dumps(res.to_dict(), indent=2))
    else:
        for rod in res.lengths:
            print(f"{rod}: length {res.lengths[rod]:.6f} {model.units.length} (change {res.changes[rod]:+.6f})")
    return 0


def _sweep_values(args, model) -> np.ndarray:
    if args.steps < 1:
        raise ModelError("--steps", f"must be at least 1, got {args.steps}")
    if not (math.isfinite(args.start) and math.isfinite(args.stop)):
        raise ModelError("--from/--to", "must be finite numbers")
    if args.driver not in model.drivers:
        raise ModelError("--driver", f"unknown driver '{args.driver}' (the model has "
                         f"{', '.join(model.drivers) or 'none'})")
    return np.linspace(args.start, args.stop, args.steps)


def _run_loads(args, model) -> int:
    from .statics import loads, pilot_case
    from .tables import TableWriter

    pilot = [args.grip, args.pilot_force, args.lock]
    if any(x is not None for x in pilot):
        if any(x is None for x in pilot):
            raise ModelError("--grip/--pilot-force/--lock", "a pilot-force case needs all three")
        try:
            force = float(args.pilot_force)
        except ValueError:
            force = args.pilot_force
        res = pilot_case(model, args.driver, _sweep_values(args, model), args.grip, force, args.lock)
    else:
        res = loads(model, args.driver, _sweep_values(args, model))
    cols = res.columns()
    if args.output:
        with TableWriter(args.output) as out:
            out.write(cols)
    u = model.units
    unit = model.driver_unit(args.driver)
    lines = [f"{len(res.kinematics)} samples, {args.driver} from {args.start:g} to {args.stop:g} {unit}; "
             f"forces in {u.force}, moments in {u.force}*{u.length}",
             f"{'column':<28} {'min':>12} {'max':>12}"]
    for name, v in cols.items():
        if name.startswith(("effort:", "force:", "hinge_moment:", "lock:")):
            lines.append(f"{name:<28} {v.min():>12.6g} {v.max():>12.6g}")
    print("\n".join(lines))
    return 0


def main(argv=None) -> int:
    """Entry point; returns the exit code (also used by the console script)."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:  # --help, --version, or an argument error (argparse printed it)
        return int(e.code or 0)
    try:
        return _run(args)
    except ModelError as e:
        print(f"aerolink: error: {e}", file=sys.stderr)
        return 2
    except SolveError as e:
        print(f"aerolink: cannot solve: {e}", file=sys.stderr)
        return 3
    except BrokenPipeError:          # output piped into e.g. `head`, which stopped reading
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
