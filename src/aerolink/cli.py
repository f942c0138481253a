"""Command line: ``aerolink check | simulate | sweep | loads | travel | equations | report | ...``.

A thin layer over the library.

Exit codes: 0 success, 2 bad input (the model file, the arguments, an output
that cannot be written), 3 a linkage that cannot be solved (assembly,
convergence, toggle), 128 + the signal's number when interrupted (130 for
Ctrl-C, 143 for SIGTERM, 129 for SIGHUP).  Errors are one line on stderr.

Output files are checked and staged before the work, written to temporaries,
and renamed into place together only after the command succeeded and its text
reached standard output; no output may be one of the command's inputs.  Text
that comes from a file is printed with its control characters escaped.
"""
from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from . import __version__
from ._compile import notices
from .errors import ModelError, SolveError, printable
from .tables import FORMATS, Outputs

if TYPE_CHECKING:                   # numpy is imported where used: --help and errors start without it
    import numpy as np

TABLES = set(FORMATS)
"""Extensions of the table files the commands write."""
from .formats import read_notes

LIMITS = {"simulate": 10**8, "sweep": 10**8, "loads": 10**6, "inverse": 10**6, "dynamics": 10**6, "report": 10**4,
          "clearance": 10**5}
"""Most samples one command takes.  simulate and sweep stream their output
(memory for 2^16 samples at a time, plus 8 bytes per sample for the times);
the others hold every sample's columns in memory; the report embeds every
sample's frame in the page."""


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (exit 2), like the rest of the tool."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {printable(message)} (see {self.prog} --help)\n")
        self.exit(2)


def _finite(text: str) -> float:
    """A float option that must be a finite real number."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return x


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="aerolink", description="Kinematics of aircraft control linkages (MBS min).")
    p.add_argument("--version", action="version", version=f"aerolink {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    c = sub.add_parser("check", help="structural analysis: Table 1, mobility, redundant equations")
    c.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    c.add_argument("--json", action="store_true", help="print JSON instead of text")

    s = _timed(sub.add_parser("simulate", help="positions, velocities, accelerations along the drivers' motion"))
    _outputs(s)
    w = _swept(sub.add_parser("sweep", help="quasi-static sweep of one driver; derivatives are with respect to its value"))
    _outputs(w)
    ld = _swept(sub.add_parser("loads", help="statics along a sweep: driver efforts, rod forces, joint reactions"))
    ld.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")
    ld.add_argument("--temperature", type=_finite, metavar="T", help="the cables' temperature, in the unit of their "
                    "thermal.reference (the rig temperature; default)")
    pc = ld.add_argument_group("pilot-force case (instead of hinge moments and loads)")
    pc.add_argument("--grip", metavar="POINT", help="point the pilot's force acts at")
    pc.add_argument("--pilot-force", metavar="F|PRESET",
                    help="grip force in the model's force unit along the grip's motion, or a preset: "
                         "far23-aileron-stick (67 lbf), far23-elevator-stick (167), far23-elevator-wheel (200), "
                         "far23-rudder (200), far25-aileron-stick (100), far25-elevator-stick (250), far25-rudder (300)")
    pc.add_argument("--lock", metavar="COORDINATE", help="coordinate held fixed to react the force (a surface's "
                    "hinge, a stop): a body's name, or <body>.<name>")

    eq = sub.add_parser("equations", help="the constraint equations and point kinematics, written out (SymPy)")
    eq.add_argument("model")
    fmt = eq.add_mutually_exclusive_group()
    fmt.add_argument("--latex", action="store_true", help="LaTeX (default)")
    fmt.add_argument("--text", action="store_true", help="plain text")

    rp = sub.add_parser("report", help="a self-contained HTML report: structure, plots, 3-D animation, equations")
    rp.add_argument("model")
    rp.add_argument("-o", "--output", required=True, metavar="OUT.html")
    rp.add_argument("--t-end", type=_finite, default=2.0, metavar="T", help="simulated time, s (default 2)")
    rp.add_argument("--dt", type=_finite, default=0.02, metavar="DT", help="time step, s (default 0.02)")
    rp.add_argument("--study", metavar="STUDY.yaml", help="run this study file and add its histograms and tornado "
                                                          "charts")

    iv = _timed(sub.add_parser("inverse", help="inverse dynamics along the drivers' motion: efforts, rod forces, "
                                               "reactions"))
    iv.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")

    dy = _timed(sub.add_parser("dynamics", help="forward dynamics with the drivers released (or their force laws)"))
    dy.add_argument("--rtol", type=_finite, default=None, metavar="R",
                    help="integrator relative tolerance (default 1e-8: positions to about 1e-7 relative)")
    dy.add_argument("--method", choices=["DOP853", "RK45", "Radau", "BDF", "LSODA"], default=None,
                    help="scipy.integrate.solve_ivp method (default: aerolink's compiled DOP853 where the compiled "
                         "route takes the model, else scipy's DOP853, LSODA for a model with joint friction; Radau or "
                         "BDF for stiff models)")
    dy.add_argument("--stiff", action="store_true", help="same as --method Radau")
    dy.add_argument("--fixed-step", type=_finite, metavar="H", help="integrate by RK4 at this fixed step, s (the "
                    "real-time simulator, aerolink.realtime); --dt must be a whole multiple of it")
    dy.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")

    mo = sub.add_parser("modes", help="natural frequencies about a position, drivers free (or --lock)")
    mo.add_argument("model")
    mo.add_argument("--at", type=_finite, nargs="*", metavar="INPUT", help="value of each driver (default 0)")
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
    rg.add_argument("--hold", required=True, metavar="COORDINATE=VALUE,...", help="e.g. aileron_r=0,aileron_l=0")
    rg.add_argument("--adjust", required=True, metavar="ROD,...", help="e.g. CD,C1D1")
    rg.add_argument("--json", action="store_true")
    rg.add_argument("-o", "--output", metavar="RIGGED.yaml", help="write the rigged model")

    tr = sub.add_parser("travel", help="travel summary: deflections, gearing, differential, transmission angles")
    tr.add_argument("model")
    tr.add_argument("--driver", metavar="NAME", help="the driver (default: the model's only one)")
    tr.add_argument("--threshold", type=_finite, default=30.0, metavar="DEG",
                    help="warn below this transmission angle (default 30 deg)")
    tr.add_argument("--json", action="store_true", help="print JSON instead of text")
    cl = _swept(sub.add_parser("clearance", help="least distance between every pair of bodies with CAD geometry "
                                                  "over a sweep; interference flagged (the CAD extra)"))
    cl.add_argument("--json", action="store_true", help="print JSON instead of text")
    cl.set_defaults(func=_run_clearance)
    st = sub.add_parser("studio", help="a local web page: move the linkage, edit its hard points, see the travel "
                                       "summary at once, save (the studio extra)")
    st.add_argument("model", help="model file (YAML)")
    st.add_argument("--driver", metavar="NAME", help="the driver the summary and curves travel (default: the "
                                                     "model's only one); every driver has a slider")
    st.add_argument("--port", type=int, default=8050, help="the port (default 8050)")
    st.add_argument("--no-browser", action="store_true", help="do not open a browser")
    st.add_argument("--host", default="127.0.0.1", help="the address to bind (default 127.0.0.1; another one "
                                                        "needs --allow-remote)")
    st.add_argument("--allow-remote", action="store_true", help="allow --host other than 127.0.0.1 (anyone "
                                                                 "with the URL can then rewrite the model)")
    st.set_defaults(func=_run_studio)
    cd = sub.add_parser("cad", help="STEP geometry (the CAD extra: pip install -e '.[cad]')")
    cad = cd.add_subparsers(dest="cad_command", required=True, metavar="CAD_COMMAND")
    ch = cad.add_parser("holes", help="the cylindrical bores and pins of every solid of a STEP file (mm)")
    ch.add_argument("file", metavar="FILE", help="a STEP file (.step, .stp)")
    ch.add_argument("--json", action="store_true", help="print JSON instead of text")
    ch.set_defaults(func=_run_cad_holes)
    cf = cad.add_parser("fit", help="snap points, joint origins and axes to the bores of the bodies' solids")
    cf.add_argument("model", help="model file (YAML)")
    cf.add_argument("-o", "--output", required=True, metavar="FITTED.yaml",
                    help="the fitted model, comments and layout kept; written whole or not at all")
    cf.add_argument("--tolerance", type=_finite, default=None, metavar="LENGTH",
                    help="the farthest a point may move, model length (default 1 mm)")
    cf.set_defaults(func=_run_cad_fit)
    ce = cad.add_parser("export", help="the linkage as a STEP assembly: a solid per body, at the design position "
                                       "or at an input")
    ce.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    ce.add_argument("-o", "--output", required=True, metavar="OUT.step", help="the STEP file (mm); written whole "
                                                                             "or not at all")
    ce.add_argument("--driver", metavar="NAME", help="the driver to move (with --at)")
    ce.add_argument("--at", type=_finite, metavar="VALUE", help="its value, in its unit")
    ce.set_defaults(func=_run_cad_export)
    # one handler per command: (args, model, session) -> exit code
    cv = sub.add_parser("convert", help="convert a model file: YAML (.yaml, .yml) or ADAMS dataset (.adm), "
                        "by the extensions")
    cv.add_argument("input", metavar="IN", help="model file to read (.yaml, .yml, .adm)")
    cv.add_argument("output", metavar="OUT", help="file to write (.yaml, .yml, .adm); written whole or not at all")
    cv.set_defaults(func=_run_convert)
    c.set_defaults(func=_run_check)
    s.set_defaults(func=_run_simulate)
    w.set_defaults(func=_run_sweep)
    ld.set_defaults(func=_run_loads)
    eq.set_defaults(func=_run_equations)
    rp.set_defaults(func=_run_report)
    iv.set_defaults(func=_run_inverse)
    dy.set_defaults(func=_run_dynamics)
    mo.set_defaults(func=_run_modes)
    sd.set_defaults(func=_run_study)
    op.set_defaults(func=_run_optimize)
    rg.set_defaults(func=_run_rig)
    tr.set_defaults(func=_run_travel)
    sf = sub.add_parser("stiffness", help="a surface's stiffness, stretch and free play with the input held")
    sf.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    sf.add_argument("--lock", required=True, metavar="DRIVER", help="the driver held (the stick, the wheel)")
    sf.add_argument("--at", type=_finite, default=0.0, metavar="INPUT", help="its value (its unit; default 0)")
    sf.add_argument("--surface", help="surface entry (or a body on a revolute joint); default the only surface")
    sf.add_argument("--moment", type=_finite, default=0.0, metavar="M",
                    help="hinge moment (force x length) for the stretch; default 0")
    sf.add_argument("--json", action="store_true", help="print JSON instead of text")
    sf.set_defaults(func=_run_stiffness)
    fm = sub.add_parser("fmu", help="an FMI 2.0 co-simulation FMU of the fixed-step simulator (C, built here "
                                    "with the system compiler)")
    fm.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    fm.add_argument("-o", "--output", required=True, metavar="OUT.fmu")
    fm.add_argument("--dt", type=_finite, default=1e-3, metavar="DT", help="the fixed step, s (default 1e-3)")
    fm.add_argument("--inputs", metavar="NAME[,NAME]", help="inputs to expose (default all: effort:<driver>, "
                                                             "scale:<surface>); position:<driver> moves that driver "
                                                             "by position instead of its effort")
    fm.add_argument("--outputs", metavar="NAME[,NAME]", help="outputs to expose (default all: q:<coordinate>, "
                                                               "qd:<coordinate>, deflection:<surface>, force:<rod>, "
                                                               "energy.*, and effort:<driver> for a driver moved by "
                                                               "position)")
    fm.set_defaults(func=_run_fmu)
    return p


def _timed(p):
    p.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    p.add_argument("--t-end", type=_finite, required=True, metavar="T", help="end time, s")
    p.add_argument("--dt", type=_finite, required=True, metavar="DT", help="time step, s")
    return p


def _swept(p):
    p.add_argument("model", help="model file (YAML, or an ADAMS dataset .adm)")
    p.add_argument("--driver", required=True, metavar="NAME")
    p.add_argument("--from", dest="start", type=_finite, required=True, metavar="A", help="first value, driver's unit")
    p.add_argument("--to", dest="stop", type=_finite, required=True, metavar="B", help="last value, driver's unit")
    p.add_argument("--steps", type=int, required=True, metavar="N", help="number of values, A to B inclusive")
    return p


def _outputs(p):
    p.add_argument("-o", "--output", metavar="OUT", help="write the columns to this .csv or .parquet file")
    p.add_argument("--columns", metavar="C1,C2", help="columns to write, e.g. q:aileron_r,q:aileron_l (default: all)")
    p.add_argument("--plot", metavar="OUT.png", help="plot the coordinates to this image file")
    p.add_argument("--method", choices=("auto", "closed-form", "newton"), default="auto",
                   help="closed form where the linkage allows (auto, default), or Newton-Raphson")


def _plot_formats() -> set[str]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    return set(FigureCanvasAgg(Figure()).get_supported_filetypes())


def _count(n: float, option: str, command: str) -> int:
    """`n` samples, refused beyond the command's limit before anything is allocated."""
    limit = LIMITS[command]
    if not n <= limit:              # also NaN and inf
        raise ModelError(option, f"{n:.4g} samples is more than {command} takes (at most {limit:,}; "
                                 "see 'Limits' in the README)")
    return int(n)


def _times(t_end: float, dt: float, command: str) -> np.ndarray:
    import numpy as np

    if not (math.isfinite(t_end) and t_end >= 0):
        raise ModelError("--t-end", f"must be a finite time >= 0 s, got {t_end:g}")
    if not (math.isfinite(dt) and dt > 0):
        raise ModelError("--dt", f"must be a positive time step, got {dt:g}")
    _count(t_end / dt + 1.0, "--t-end/--dt", command)
    return np.arange(math.floor(t_end / dt + 1e-9) + 1) * dt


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
        import numpy as np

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
            joint = model.bodies[model.coordinate_table()[name][0]].joint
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


def _run_simulate(args, model, session) -> int:
    output, plot = _motion_files(args, session)
    return _motion(args, model, session, output, plot, _times(args.t_end, args.dt, "simulate"), None)


def _run_sweep(args, model, session) -> int:
    output, plot = _motion_files(args, session)
    return _motion(args, model, session, output, plot, _sweep_values(args, model, "sweep"), args.driver)


def _motion_files(args, session) -> tuple:
    """The table and plot files of simulate and sweep (staged; None where not asked)."""
    output = session.file(args.output, "--output", TABLES)
    plot = session.file(args.plot, "--plot", _plot_formats() if args.plot is not None else None)
    return output, plot


def _motion(args, model, session, output, plot, values, driver) -> int:
    """Kinematics at `values`: times (driver None) or the values of `driver`, streamed in
    chunks to `output`, plotted to `plot`, summarised on standard output."""
    from .kinematics import CHUNK, Kinematics, KinematicsResult
    from .tables import TableWriter

    kin = Kinematics(model, args.method)
    variable = "time" if driver is None else "input"
    columns = _column_list(args.columns, KinematicsResult.column_names(variable, kin.cm.coordinates,
                                                                       kin.cm.point_names))
    stride = max(1, len(values) // 20_000)               # plot at most about 20000 points
    summary, shown = _Summary(), []
    writer = TableWriter(output) if output else contextlib.nullcontext(None)
    with writer as out, _progress(len(values), kin) as bar:
        task = bar.add_task("solving", total=len(values)) if bar is not None else None
        done = 0
        for chunk in kin.chunks(values, driver, max(stride, CHUNK // stride * stride)):
            if out is not None:
                cols = chunk.columns()
                out.write({c: cols[c] for c in columns})
            summary.add(chunk)
            if plot:
                shown.append(chunk.take(slice(0, None, stride)))
            done += len(chunk)
            if bar is not None:
                bar.update(task, completed=done)
        if plot:
            KinematicsResult.concat(shown).plot(plot)
    session.say(summary.text(kin))
    return 0


def _run(args, session) -> int:
    if not hasattr(args, "model"):
        return args.func(args, None, session)
    model, notes = read_notes(args.model)
    _notes(notes)
    return args.func(args, model, session)


def _notes(notes) -> None:
    """Notes from reading or writing a file (what was skipped, what ADAMS ignores), on standard error."""
    for note in notes:
        sys.stderr.write(f"aerolink: note: {printable(note)}\n")


def _run_convert(args, model, session) -> int:
    from .formats import format_of, read_notes, text

    fmt = format_of(args.output, "OUT")
    tmp = session.file(args.output, "OUT")
    model, notes = read_notes(args.input)
    _notes(notes)
    body, notes = text(model, fmt, Path(args.output).parent)
    _notes(notes)
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(body)
    session.say(f"wrote {args.output} ({fmt}): {len(model.bodies)} bodies, {len(model.points)} points, "
                f"{len(model.constraints)} constraints, {len(model.drivers)} drivers, {len(model.elements)} elements")
    return 0


def _run_check(args, model, session) -> int:
    from . import closedform
    from .compiled import compile_model
    from .kinematics import design_check
    from .structure import analyse

    cm = compile_model(model)
    st = analyse(cm, model)
    design_check(model)
    solution = closedform.describe(closedform.plan(cm, st), cm)
    free = ()
    if st.dof_with_drivers > 0 and not st.dead_centres:
        from .structure import free_coordinates

        free = free_coordinates(model)[1]
    from .cables import design_report

    cables = design_report(model)
    masses = model.mass_report()
    if args.json:
        session.say(json.dumps(st.to_dict() | {"solution": solution, "free_coordinates": list(free)}
                               | ({"cables": cables} if cables else {}) | {"mass_properties": masses}, indent=2))
        return 0
    how = ("closed form, block by block: " + "; ".join(f"{b['equation']} -> {b['unknown']} ({b['kind']})"
                                                     for b in solution["blocks"])
           if solution["method"] == "closed-form" else "Newton-Raphson (not every block has a closed form)")
    if free:
        how = (f"kinematics needs drivers for {st.dof_with_drivers} more freedom(s); forward dynamics "
               f"takes {', '.join(free)} as independent coordinates")
    session.say(f"{st}\nsolution          {how}")
    for name, c in cables.items():
        wraps = ", ".join(f"{p} {w:.2f}" for p, w in c["wrap"].items()) or "none"
        fair = [v for v in c["fairlead"].values() if v is not None]
        session.say(f"cable {name}: rig length {c['rig_length']:.6g} {model.units.length}; wrap (deg) {wraps}"
                    + (f"; largest fairlead angle {max(fair):.2f} deg" if fair else ""))
        for w in c["warnings"]:
            session.say(f"warning: {w}")
    if any(b.geometry is not None for b in model.bodies.values()):
        m = model.units.mass
        for name, p in masses.items():
            session.say(f"mass properties   {name}: {p['mass']:.6g} {m}, from {p['source']}")
    return 0


def _run_studio(args, model, session) -> int:
    from .studio import serve

    def say(text):
        sys.stdout.write(printable(text, "") + "\n")
        sys.stdout.flush()

    serve(args.model, args.port, not args.no_browser, args.host, args.allow_remote, say, driver=args.driver)
    return 0


def _run_cad_holes(args, model, session) -> int:
    from . import cad

    step = cad.read(args.file, "FILE")
    holes = cad.holes(step)
    if args.json:
        session.say(json.dumps({"unit": "mm", "holes": [h.to_dict() for h in holes]}, indent=2))
        return 0
    session.say(f"{args.file}: {len(step.solids)} solid{'s' * (len(step.solids) != 1)}, {len(holes)} "
                f"bore{'s' * (len(holes) != 1)} and pins (mm)")
    session.say(f"{'solid':>5}  {'name':<20} {'kind':<4} {'center':>32}  {'axis':>26}  {'radius':>9} {'length':>9}")
    for h in holes:
        c = " ".join(f"{x:10.4f}" for x in h.center)
        u = " ".join(f"{x:8.5f}" for x in h.axis)
        session.say(f"{h.solid:>5}  {h.name[:20]:<20} {h.kind:<4} {c:>32}  {u:>26}  {h.radius:9.4f} {h.length:9.4f}")
    return 0


def _run_clearance(args, model, session) -> int:
    from .clearance import clearance

    res = clearance(model, args.driver, _sweep_values(args, model, "clearance"))
    if args.json:
        session.say(json.dumps(res.to_dict(), indent=2))
        return 0
    u, du = model.units.length, model.driver_unit(args.driver)
    session.say(f"clearance over {args.driver} from {args.start:g} to {args.stop:g} {du} ({args.steps} samples), "
                f"{u}")
    session.say(f"{'a':<16} {'b':<16} {'min distance':>13}  {'at':>10}  closest points")
    for p in res.pairs:
        pts = "  ".join("(" + ", ".join(f"{x:.4g}" for x in q) + ")" for q in p.points)
        flag = ("  INTERFERENCE over " + ", ".join(f"{a:g} to {b:g}" for a, b in p.overlap) + f" {du}"
                if p.interference else "")
        session.say(f"{p.a[:16]:<16} {p.b[:16]:<16} {p.min_distance:13.6g}  {p.at:10.6g}  {pts}{flag}")
    return 0


def _run_cad_fit(args, model, session) -> int:
    from .cad_fit import fit
    from .yamlio import _read

    if Path(args.model).suffix.lower() not in (".yaml", ".yml"):
        raise ModelError("MODEL", "cad fit rewrites a YAML model file (.yaml, .yml)")
    output = session.file(args.output, "--output", {"yaml", "yml"})
    text, moves = fit(model, _read(args.model), args.tolerance, Path(args.model).parent, Path(args.output).parent)
    with open(output, "w", encoding="utf-8") as f:
        f.write(text)
    u = model.units.length
    session.say(f"{'entry':<36} {'moved':>12}  bore")
    for m in moves:
        unit = "deg" if m.where.endswith(".axis") else u
        moved = "-" if m.moved is None else f"{m.moved if m.moved > 1e-9 else 0.0:.6g} {unit}"
        session.say(f"{m.where:<36} {moved:>12}  {m.bore}")
    done = sum(m.moved is not None for m in moves)
    session.say(f"wrote {args.output}: {done} of {len(moves)} entries on a bore")
    return 0


def _run_cad_export(args, model, session) -> int:
    from .cad_export import export

    if (args.driver is None) != (args.at is None):
        raise ModelError("--driver" if args.driver is None else "--at", "--driver and --at go together")
    from .cad import geometries, geometry_path

    if any(geometry_path(g).resolve() == Path(args.output).resolve() for _, g, _ in geometries(model)):
        raise ModelError("--output", f"{args.output} is one of the model's geometry files: write the export elsewhere")
    output = session.file(args.output, "--output", {"step", "stp"})
    export(model, output, args.driver, args.at)
    where = "the design position" if args.driver is None else f"{args.driver} = {args.at:g}"
    session.say(f"wrote {args.output}: {len(model.bodies)} bodies at {where} (mm)")
    return 0


def _run_report(args, model, session) -> int:
    from .report import write_report

    output = session.file(args.output, "--output", {"html", "htm"})
    _times(args.t_end, args.dt, "report")
    study = None
    if args.study:
        from .study import load_study, run_study

        study = run_study(model, load_study(args.study))
    write_report(model, output, args.t_end, args.dt, study)
    session.say(f"wrote {args.output}")
    return 0


def _run_equations(args, model, session) -> int:
    from .equations import equations

    e = equations(model)
    session.say(e.text() if args.text else e.latex())
    return 0


def _run_optimize(args, model, session) -> int:
    from .optimize import load_opt, optimize
    from .tables import write_text

    output = session.file(args.output, "--output", {"yaml", "yml"})
    res = optimize(model, load_opt(args.opt))
    write_text(output, _rewritten(args.model, res.model, output))
    session.say(json.dumps(res.to_dict(), indent=2) if args.json else
                "\n".join([f"{'converged' if res.success else 'not converged'}: {res.message}"]
                          + [f"{k} = {v:.6g}" for k, v in res.values.items()]
                          + [f"{k}: {v:.6g}" for k, v in res.responses.items()]))
    if not res.success:
        session.say(f"not written: {args.output} (the optimisation did not converge)")
    return 0 if res.success else 3


def _run_stiffness(args, model, session) -> int:
    from .members import stiffness

    st = stiffness(model, args.lock, args.at, args.surface, args.moment)
    session.say(json.dumps(st.to_dict(), indent=2) if args.json else str(st))
    return 0


def _run_travel(args, model, session) -> int:
    from .travel import travel

    if not 0 <= args.threshold <= 90:
        raise ModelError("--threshold", f"must be an angle from 0 to 90 deg, got {args.threshold:g}")
    res = travel(model, args.driver, args.threshold)
    session.say(json.dumps(res.to_dict(), indent=2) if args.json else res)
    return 0


def _run_modes(args, model, session) -> int:
    import numpy as np

    from .dynamics import Dynamics

    dyn = Dynamics(model)
    if args.at is not None and len(args.at) != dyn.k:
        raise ModelError("--at", f"needs {dyn.k} value(s), one per driver ({', '.join(dyn.cm.driver_names)})")
    lock = [x.strip() for x in args.lock.split(",") if x.strip()] if args.lock else []
    res = dyn.modes(args.at, lock=lock)
    freq = res.frequencies
    if args.json:
        session.say(json.dumps({"frequencies": freq.tolist(), "coordinates": list(res.coordinates),
                                "units": list(res.units), "shapes": res.shapes.T.tolist(),
                                "normalised": res.normalised.T.tolist(), "warnings": list(res.warnings)},
                               indent=2))
        return 0
    session.say("natural frequencies [Hz]: " + ", ".join(f"{f:.6g}" for f in freq))
    if len(freq):
        session.say("mode shapes, in the coordinates' units, each scaled to a largest component of 1:")
        session.say(f"{'coordinate':<20} {'unit':<5} " + " ".join(f"{f'mode {i + 1}':>10}" for i in range(len(freq))))
        for j, (name, unit) in enumerate(zip(res.coordinates, res.units)):
            session.say(f"{name:<20} {unit:<5} " + " ".join(f"{x:>10.4f}" for x in res.normalised[j]))
    for w in res.warnings:
        session.say(f"warning: {w}")
    if np.any(freq < 0):
        session.say("warning: negative values are modes of negative stiffness: the position is not a "
                    "stable equilibrium")
    return 0


def _run_inverse(args, model, session) -> int:
    from .dynamics import inverse

    output = session.file(args.output, "--output", TABLES)
    times = _times(args.t_end, args.dt, "inverse")
    res = inverse(model, times)
    return _time_columns(session, output, times, res.kinematics.columns() | res.columns())


def _run_dynamics(args, model, session) -> int:
    from .dynamics import Dynamics

    output = session.file(args.output, "--output", TABLES)
    times = _times(args.t_end, args.dt, "dynamics")
    if args.fixed_step is not None:
        from .realtime import realtime

        h = args.fixed_step
        if args.method is not None or args.stiff or args.rtol is not None:
            raise ModelError("--fixed-step", "is RK4 at a fixed step: it takes no --method, --stiff or --rtol")
        if not h > 0:
            raise ModelError("--fixed-step", f"must be a positive time step, got {h:g}")
        every = round(args.dt / h)
        if every < 1 or abs(every * h - args.dt) > 1e-9 * args.dt:
            raise ModelError("--dt", f"must be a whole multiple of --fixed-step {h:g} s, got {args.dt:g}")
        cols = realtime(model, h).run(times[-1], every).columns()
    else:
        rtol = 1e-8 if args.rtol is None else args.rtol
        if not 0 < rtol < 1:
            raise ModelError("--rtol", f"must be between 0 and 1, got {rtol:g}")
        res = Dynamics(model).run(times, rtol, "Radau" if args.stiff else args.method)
        cols = res.columns()
    return _time_columns(session, output, times, cols)


def _time_columns(session, output, times, cols) -> int:
    """Write the columns of a run over `times` to `output` (if any) and print the range
    of its efforts, forces, energies, coordinates and tensions (inverse, dynamics)."""
    from .tables import TableWriter

    if output:
        with TableWriter(output) as out:
            out.write(cols)
    keys = [k for k in cols if k.startswith(("effort:", "force:", "energy.", "q:", "tension:"))]
    session.say(f"{len(times)} samples, t from 0 to {times[-1]:g} s")
    for k in keys:
        session.say(f"{k:<28} {cols[k].min():>14.6g} {cols[k].max():>14.6g}")
    return 0


@contextlib.contextmanager
def _dask(args):
    """A Dask client for --workers or --scheduler.  Local workers are started with
    SIGINT ignored (they inherit that and keep it), so that Ctrl-C, which goes to the
    whole process group, reaches this process alone, which then closes the cluster.
    The price: a Ctrl-C in the few seconds while the workers start is ignored."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ModelError("--workers/--scheduler", "needs Dask: pip install -e '.[dask]'") from None
    if args.workers is not None and args.workers < 1:
        raise ModelError("--workers", f"must be at least 1, got {args.workers}")
    import logging
    import warnings

    import dask

    cluster = client = None
    try:
        try:
            if args.workers:
                handler = signal.signal(signal.SIGINT, signal.SIG_IGN)    # inherited by the worker processes
                try:
                    with warnings.catch_warnings():
                        # its HTTP server takes another port when another cluster holds 8787: not news
                        warnings.filterwarnings("ignore", message="Port .* is already in use")
                        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                               dashboard_address=None, silence_logs=logging.ERROR)
                finally:
                    signal.signal(signal.SIGINT, handler)
            client = Client(cluster if cluster is not None else args.scheduler, timeout=20)
        except (OSError, TimeoutError, ValueError) as e:
            raise ModelError("--scheduler", f"cannot reach the Dask scheduler ({e})") from None
        # the drawn samples are the study's data and go to the workers once: not the misuse Dask warns of
        with dask.config.set({"distributed.admin.large-graph-warning-threshold": "4GB"}):
            yield client
    except BaseException:
        # a run cut short: the cancelled tasks' complaints while the cluster closes are not news
        for name in ("distributed", "asyncio", "tornado"):
            logging.getLogger(name).setLevel(logging.CRITICAL + 1)
        raise
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def _run_study(args, model, session) -> int:
    from .study import load_study, run_study
    from .tables import TableWriter, write_text

    output = session.file(args.output, "--output", TABLES)
    summary = session.file(args.summary, "--summary", {"json"})
    report = session.file(args.report, "--report", {"html", "htm"})
    study = load_study(args.study)
    if args.workers is None and args.scheduler is None:
        res = run_study(model, study)
    else:
        with _dask(args) as client:
            res = run_study(model, study, client)
    with TableWriter(output) as out:
        out.write(res.table)
    if summary:
        write_text(summary, json.dumps(res.summary, indent=2))
    if report:
        from .report import study_html

        write_text(report, study_html(res, f"Tolerance study of {model.name or 'the model'}"))
    s = res.summary
    session.say(f"{s['samples']} samples, {s['failed']} failed (cannot assemble or toggle on the travel; "
                "kept as NaN)")
    session.say(f"{'response':<28} {'mean':>12} {'std':>12} {'p00135':>12} {'p99865':>12}")
    for name, r in s["responses"].items():
        if r["mean"] is None:
            session.say(f"{name:<28} every sample failed")
            continue
        session.say(f"{name:<28} {r['mean']:>12.6g} {r['std']:>12.4g} {r['p00135']:>12.6g} {r['p99865']:>12.6g}")
        for key, label in (("src", "regression"), ("sobol_first", "Sobol first-order")):
            if r.get(key):
                top = sorted(r[key].items(), key=lambda kv: -abs(kv[1]))[:3]
                session.say(f"  {label}: " + ", ".join(f"{k} {v:.3g}" for k, v in top))
        if r.get("sobol_note"):
            session.say(f"  Sobol: {r['sobol_note']}")
    return 0


def _run_rig(args, model, session) -> int:
    from .rig import rig
    from .tables import write_text

    output = session.file(args.output, "--output", {"yaml", "yml"})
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
    if output:
        write_text(output, _rewritten(args.model, res.model, output))
    if args.json:
        session.say(json.dumps(res.to_dict(), indent=2))
    else:
        for rod in res.lengths:
            session.say(f"{rod}: length {res.lengths[rod]:.6f} {model.units.length} (change {res.changes[rod]:+.6f})")
    return 0


def _rewritten(path: str, model, output) -> str:
    """The model file's own text with the values that differ in `model` written
    into it, for the file output: comments and layout kept, geometry files relative to it."""
    from .yamlio import update_text

    return update_text(Path(path).read_text(encoding="utf-8"), model, Path(path).parent, Path(output).parent)


def _sweep_values(args, model, command: str) -> np.ndarray:
    """The values of --driver from --from to --to in --steps, within `command`'s limit."""
    import numpy as np

    if args.steps < 1:
        raise ModelError("--steps", f"must be at least 1, got {args.steps}")
    _count(args.steps, "--steps", command)
    model.check_driver(args.driver, "--driver")
    return np.linspace(args.start, args.stop, args.steps)


def _run_fmu(args, model, session) -> int:
    from .fmu import export, identifier_of

    output = session.file(args.output, "--output", {"fmu"})
    export(model, output, args.dt, args.inputs, args.outputs, identifier=identifier_of(Path(args.output).stem))
    session.say(f"wrote {args.output}")
    return 0


def _run_loads(args, model, session) -> int:
    from .statics import loads, pilot_case
    from .tables import TableWriter

    output = session.file(args.output, "--output", TABLES)
    if args.temperature is not None:
        from .cables import at_temperature

        model = at_temperature(model, args.temperature)
    pilot = [args.grip, args.pilot_force, args.lock]
    if any(x is not None for x in pilot):
        if any(x is None for x in pilot):
            raise ModelError("--grip/--pilot-force/--lock", "a pilot-force case needs all three")
        try:
            force = float(args.pilot_force)
        except ValueError:
            force = args.pilot_force
        else:
            if not math.isfinite(force):
                raise ModelError("--pilot-force", f"must be a finite force or a preset, got {args.pilot_force!r}")
        res = pilot_case(model, args.driver, _sweep_values(args, model, "loads"), args.grip, force, args.lock)
    else:
        res = loads(model, args.driver, _sweep_values(args, model, "loads"))
    cols = res.columns()
    if output:
        with TableWriter(output) as out:
            out.write(cols)
    u = model.units
    unit = model.driver_unit(args.driver)
    lines = [f"{len(res.kinematics)} samples, {args.driver} from {args.start:g} to {args.stop:g} {unit}; "
             f"forces in {u.force}, moments in {u.force}*{u.length}"
             + (f", stresses in {u.force}/{u.length}^2" if any(c.startswith("stress:") for c in cols) else ""),
             f"{'column':<28} {'min':>12} {'max':>12}"]
    if getattr(res, "pilot_force", None) is not None:
        preset = f" ({res.preset})" if res.preset else ""
        lines.insert(1, f"pilot force {res.pilot_force:.6g} {u.force}{preset} at {args.grip}, reacted at {args.lock}")
    for name, v in cols.items():
        if name.startswith(("effort:", "grip_force:", "force:", "hinge_moment:", "lock:", "stress:", "friction:",
                            "tension:")):
            lines.append(f"{name:<28} {v.min():>12.6g} {v.max():>12.6g}")
        elif name.startswith("margin:"):
            import numpy as np

            from .sizing import margin_text

            ok = v[~np.isnan(v)]
            lo, hi = (margin_text(ok.min()), margin_text(ok.max())) if ok.size else ("n/a", "n/a")
            lines.append(f"{name:<28} {lo:>12} {hi:>12}")
    if res.cables is not None:
        for name, off in res.cables.slack.items():
            if off.any():
                x = res.kinematics.values[off]
                lines.append(f"warning: cable {name} is slack at {int(off.sum())} of {len(off)} samples "
                             f"({args.driver} {x.min():g} to {x.max():g} {unit})")
    session.say("\n".join(lines))
    return 0


class _Session:
    """What one command writes: its files, staged in `files` (an `Outputs`), and
    the text for standard output, kept in `text` until the work is done."""

    def __init__(self, inputs):
        self.files = Outputs(inputs)
        self.text: list[str] = []

    def file(self, path, option: str, formats=None) -> str | None:
        return self.files.add(path, option, formats)

    def say(self, text) -> None:
        self.text.append(str(text))

    def emit(self) -> None:
        """Write the text to standard output, control characters escaped; OSError if it cannot."""
        if self.text:
            sys.stdout.write(printable("\n".join(self.text), "\n\t") + "\n")
        sys.stdout.flush()


class Interrupted(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised where the program is, so that it cleans up as after Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


class _Signals:
    """Ctrl-C, SIGTERM and SIGHUP end a command in one line, nothing written (when
    run in the main thread).

    Python runs a signal's handler wherever the program is. Where that is a callback
    whose exceptions the interpreter ignores (a weakref callback of the import
    machinery, a `__del__`), the interruption would be lost and the command would go
    on to write its output. So every signal is remembered: a lost one is raised again
    by an alarm 10 ms later, once the callback has returned, and `check`, called
    before anything is written, raises it in any case."""

    def __init__(self):
        self.pending: int | None = None
        self.old: dict = {}

    def _stop(self, signum, frame):
        if signum != signal.SIGALRM:
            self.pending = signum
        raise Interrupted(self.pending)

    def _unraisable(self, u):
        if isinstance(u.exc_value, KeyboardInterrupt) and self.pending is not None:
            if signal.SIGALRM in self.old:
                signal.signal(signal.SIGALRM, self._stop)
                signal.setitimer(signal.ITIMER_REAL, 0.01)
        else:
            self.previous(u)

    def check(self) -> None:
        if self.pending is not None:
            raise Interrupted(self.pending)

    def __enter__(self):
        try:
            self.old = {s: signal.signal(s, self._stop) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
            if hasattr(signal, "SIGALRM"):
                self.old[signal.SIGALRM] = signal.getsignal(signal.SIGALRM)
        except ValueError:             # not the main thread: leave the signals alone
            self.old = {}
        self.previous = sys.unraisablehook
        if self.old:
            sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *exc):
        if self.pending is not None and signal.SIGALRM in self.old:
            signal.setitimer(signal.ITIMER_REAL, 0)
        for s, handler in self.old.items():
            signal.signal(s, handler)
        sys.unraisablehook = self.previous
        return False


def _linalg_errors() -> tuple:
    """numpy's LinAlgError for the `except` clause in :func:`main` (evaluated only when
    an exception gets there): nothing raises it unless numpy was imported."""
    numpy = sys.modules.get("numpy")
    return (numpy.linalg.LinAlgError,) if numpy is not None else ()


def _quiet_stdout() -> None:
    """Point standard output at /dev/null, so that the interpreter's last flush
    of a broken or full stdout adds no second message."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _in_model(e: ModelError, args) -> ModelError:
    """An error about a model entry that an analysis found after the file was read
    (an `initial` that is not an independent coordinate, a body without mass) gets
    the file and line too, as the errors found while reading do."""
    from .model import Model
    from .yamlio import locate

    if e.source is None and getattr(args, "model", None) and e.location.split(".")[0] in Model.model_fields \
            and not str(args.model).lower().endswith(".adm"):
        return locate(e, args.model)
    return e


def _fail(message: str, code: int) -> int:
    sys.stderr.write(f"aerolink: {printable(message)}\n")
    return code


def main(argv=None) -> int:
    """Entry point; returns the exit code (also used by the console script)."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as e:  # --help, --version, or an argument error (argparse printed it)
        return int(e.code or 0)
    session = _Session([getattr(args, k, None) for k in ("model", "study", "opt", "input")])
    with session.files:
        try:
            with _Signals() as signals, notices():
                code = _run(args, session)
                signals.check()
                try:
                    session.emit()
                except BrokenPipeError:    # piped into e.g. `head`, which stopped reading: not a failure
                    _quiet_stdout()
                except OSError as e:
                    _quiet_stdout()
                    return _fail(f"error: cannot write to standard output ({e.strerror or e}); nothing written", 2)
                if code == 0:
                    session.files.commit()
                return code
        except ModelError as e:
            return _fail(f"error: {_in_model(e, args)}", 2)
        except SolveError as e:
            return _fail(f"cannot solve: {e}", 3)
        except KeyboardInterrupt as e:
            signum = getattr(e, "signum", signal.SIGINT)
            name = "" if signum == signal.SIGINT else f" ({signal.Signals(signum).name})"
            return _fail(f"interrupted{name}; nothing written", 128 + signum)
        except _linalg_errors() as e:    # a singular matrix the library did not name
            return _fail(f"cannot solve: a singular matrix ({e})", 3)
        except MemoryError:
            return _fail("error: out of memory; nothing written (try fewer samples)", 2)
        except OSError as e:               # a full disk, a folder made read-only during the run
            where = f"{e.filename}: " if e.filename else ""
            return _fail(f"error: {where}{e.strerror or e}; nothing written", 2)


if __name__ == "__main__":
    sys.exit(main())
