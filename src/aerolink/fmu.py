"""An FMI 2.0 co-simulation FMU of a linkage's fixed-step simulator, which runs without Python.

:func:`export` writes ``model.fmu``, a zip of

- ``modelDescription.xml``: the parameter ``dt``; the inputs ``effort:<driver>``
  (each released driver's effort: a torque on an angle driver, a force on a length
  or a rod, model units), ``position:<driver>`` (only where asked for in ``inputs``:
  the driver is then moved by position, as with ``realtime(model, dt,
  positions=[...])``, its start the model's initial value, model units) and
  ``scale:<surface>`` (a factor on its hinge moment, the dynamic pressure ratio); the
  outputs ``q:<coordinate>``, ``qd:<coordinate>`` (model units),
  ``deflection:<surface>`` (the model's angle unit), ``effort:<driver>`` for each
  driver moved by position (the effort that motion takes; a released driver's effort
  is its input), ``force:<rod>`` (each rod's axial force, tension positive, model
  units; a driven rod's is its driver's effort), ``energy.kinetic``, ``energy.potential``, ``energy.dissipated`` and
  ``energy.applied`` (the names of :class:`aerolink.realtime.RealTime`);
- ``sources/``: the C port of the closed-form kinematics, the reduced equations of
  motion and the fixed step (``fmu_c/`` beside this module), the FMI 2.0 interface,
  and the model's packed arrays (:class:`aerolink.reduced.Compiled`) as static data
  in ``model_data.c``;
- ``binaries/<platform>/<modelIdentifier>.so``, built here with the system C
  compiler (``$CC``, else ``cc`` or ``gcc``; ``-O2``, never ``-ffast-math``).

The step is :mod:`aerolink.realtime`'s, operation by operation (the FMU's outputs
equal ``rt.step()``'s to rounding): classical RK4 at the inputs held over the step,
then the first violated joint stop (one linear position correction and a
restitution impulse); a position input's driver moves on RealTime's parabola to the
input at each step's end (the input held over a communication step), and a stop that
only position inputs move is an fmi2Error when they drive into it.  A communication
step is a whole number of fixed steps.
The FMU has no force laws (a driver with one is refused: its effort is an input),
and only linkages the closed form solves (the compiled route of
:mod:`aerolink.dynamics`) can be exported.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from . import __version__
from . import _layout as layout
from .errors import ModelError

SOURCES = Path(__file__).with_name("fmu_c")
"""The C sources every FMU ships (the generated aerolink_layout.h and model_data.c join them)."""
FLAGS = ("-O2", "-fPIC", "-shared", "-std=c11", "-Wall")
ENERGIES = ("kinetic", "potential", "dissipated", "applied")
VR_DT, VR_EFFORT, VR_SCALE, VR_Q, VR_QD, VR_DEFLECTION, VR_ENERGY, VR_POSITION, VR_EFFORT_OUT, VR_FORCE = range(10)
"""The kinds of variable, numbered as aerolink_model.h's enum."""


def compiler() -> str | None:
    """The C compiler: $CC, else cc or gcc on PATH; None where there is none."""
    cc = os.environ.get("CC")
    if cc and shutil.which(cc):
        return shutil.which(cc)
    return shutil.which("cc") or shutil.which("gcc")


def _compiler() -> str:
    cc = compiler()
    if cc is None:
        raise ModelError("fmu", "no C compiler found (set CC, or put cc or gcc on PATH): the FMU's binary is "
                                "built at export time")
    return cc


def platform() -> tuple[str, str]:
    """The FMI binaries folder and the shared library suffix of this machine."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    if sys.platform.startswith("linux"):
        return f"linux{bits}", ".so"
    if sys.platform == "darwin":
        return f"darwin{bits}", ".dylib"
    raise ModelError("fmu", f"builds binaries on Linux and macOS only, not on {sys.platform}")


def build(src: Path, target: Path, *, hidden: bool = True) -> Path:
    """Compile the C sources in src into the shared library target.  hidden: export the
    fmi2 functions only (the kernel's own functions stay private to the library, so that
    several FMUs load in one process)."""
    cc = _compiler()
    files = sorted(str(p) for p in Path(src).glob("*.c"))
    cmd = [cc, *FLAGS, *(["-fvisibility=hidden"] if hidden else []), "-o", str(target), *files, "-lm"]
    done = subprocess.run(cmd, check=False, capture_output=True, text=True)
    if done.returncode != 0:
        first = next((ln for ln in done.stderr.splitlines() if "error" in ln), done.stderr.strip()[:300])
        raise ModelError("fmu", f"the C compiler failed: {first}")
    return Path(target)


def _layout_header() -> str:
    """aerolink_layout.h: the section numbers and widths of aerolink._layout."""
    lines = ["/* written by aerolink.fmu from aerolink._layout */", "#ifndef AEROLINK_LAYOUT_H",
             "#define AEROLINK_LAYOUT_H"]
    for names, widths in ((layout.INT_SECTIONS, layout.INT_WIDTH), (layout.FLOAT_SECTIONS, layout.FLOAT_WIDTH)):
        for name in names:
            s = getattr(layout, name)
            lines += [f"#define AL_{name} {s}", f"#define AL_W_{name} {widths[s]}"]
    return "\n".join(lines + ["#endif", ""])


def _c_float(x: float) -> str:
    x = float(x)
    if np.isnan(x):
        return "NAN"
    if np.isinf(x):
        return "INFINITY" if x > 0 else "(-INFINITY)"
    return repr(x)


def _array(ctype: str, name: str, values) -> str:
    """A static const C array (one padding entry, so that no array is empty)."""
    vals = np.asarray(values).ravel()
    text = [_c_float(v) for v in vals] if ctype == "double" else [str(int(v)) for v in vals]
    rows = [", ".join(text[i:i + 8]) for i in range(0, len(text), 8)]
    body = "".join(f"    {r},\n" for r in rows)
    return f"static const {ctype} {name}[{len(vals) + 1}] = {{\n{body}    0}};\n"


class _Export:
    """What an FMU of one model holds: the compiled reduced equations, the stops, the
    initial state and the variables."""

    def __init__(self, model, dt, inputs, outputs):
        from .realtime import RealTime
        from .statics import surface_signs

        try:
            rt = RealTime(model, dt)          # the simulator the FMU runs: its checks, stops and initial state
        except ModelError as e:
            if e.message.startswith("the fixed-step simulator needs the compiled route"):
                raise ModelError(e.location, f"{e.message} (an FMU runs the fixed-step simulator, in C)") from None
            raise
        dyn = rt.dyn
        for d, law in zip(dyn.cm.driver_names, dyn.forces):
            if law is not None:
                raise ModelError(f"drivers.{d}.force", f"a force law is not part of an FMU: its effort is the FMU's "
                                                       f"input effort:{d} (remove the force law to export)")
        cm = dyn.cm
        released = [(j, d) for j, d in enumerate(cm.driver_names) if d not in dyn.free_drivers]
        inputs = self._names(inputs)
        positions = [d for j, d in released if inputs is not None and f"position:{d}" in inputs]
        for d in positions:
            if f"effort:{d}" in inputs:
                raise ModelError("inputs", f"driver {d} is moved by its effort or by its position, not both: "
                                           f"effort:{d} and position:{d} were both asked for")
        if positions:                         # the simulator with them (its initial state: at rest)
            rt = RealTime(model, dt, positions)
            dyn = rt.dyn
        self.dt = dt = rt.dt
        self.dyn, self.c = dyn, rt._c
        self.stops, self.stop_stick = rt._stops, rt._stop_stick
        self.middles, self.switch = list(rt._middles), rt._switch
        self.y0 = rt.y.copy()
        self.q0 = rt._c.q.copy()                  # the reset's evaluation: the first step continues from it
        conv = np.where(cm.is_angle, 1.0 / dyn.model.angle_scale(), 1.0)
        surfaces = list(surface_signs(dyn.kin))
        unit = ["the model length unit", "the model angle unit"]
        # (name, causality, kind, index, factor, start, description)
        ins = [(f"effort:{d}", "input", VR_EFFORT, j, 1.0, 0.0,
                f"effort on the released driver {d}: a {'torque' if cm.driver_angle[j] else 'force'}, model units")
               for j, d in released if d not in positions]
        ins += [(f"position:{d}", "input", VR_POSITION, j, float(cm.driver_scale[j]),
                 float(self.y0[j] / cm.driver_scale[j]),
                 f"position of driver {d}, reached at each step's end (its effort an output), "
                 f"{unit[int(cm.driver_angle[j])]}") for j, d in released]
        ins += [(f"scale:{s}", "input", VR_SCALE, e, 1.0, 1.0,
                 f"factor on surface {s}'s hinge moment (the dynamic pressure ratio)") for e, s in enumerate(surfaces)]
        outs = []
        for j, name in enumerate(cm.coordinates):
            u = unit[int(cm.is_angle[j])]
            outs.append((f"q:{name}", "output", VR_Q, j, float(conv[j]), None, f"coordinate {name}, {u}"))
        for j, name in enumerate(cm.coordinates):
            u = unit[int(cm.is_angle[j])]
            outs.append((f"qd:{name}", "output", VR_QD, j, float(conv[j]), None, f"rate of {name}, {u} per s"))
        outs += [(f"deflection:{s}", "output", VR_DEFLECTION, e, 1.0, None,
                  f"deflection of surface {s}, the model angle unit") for e, s in enumerate(surfaces)]
        outs += [(f"effort:{d}", "output", VR_EFFORT_OUT, j, 1.0, None,
                  f"effort the position input of driver {d} takes: a {'torque' if cm.driver_angle[j] else 'force'}, "
                  "model units") for j, d in released if d in positions]
        outs += [(f"force:{r}", "output", VR_FORCE, i, 1.0, None,
                  f"axial force of rod {r}, tension positive, the model force unit") for i, r in enumerate(self.c.rods)]
        outs += [(f"energy.{n}", "output", VR_ENERGY, i, 1.0, None,
                  f"{n} energy{' (accumulated)' if i > 1 else ''}, force x length") for i, n in enumerate(ENERGIES)]
        self.variables = [("dt", "parameter", VR_DT, 0, 1.0, dt, "the fixed step, s")]
        # default: the efforts, no positions
        self.variables += self._pick(ins, inputs, "inputs") if inputs is not None else [
            v for v in ins if v[2] != VR_POSITION]
        outputs = self._names(outputs)
        for name in outputs or ():
            driver = name[7:] if isinstance(name, str) and name.startswith("effort:") else None
            if driver in dict(released).values() and driver not in positions:
                raise ModelError("outputs", f"unknown output {name!r}: a driver's effort is an output only where "
                                            f"it is moved by position (ask for position:{driver} among the inputs)")
        self.variables += self._pick(outs, outputs, "outputs")

    @staticmethod
    def _names(names):
        """None, or the list of names (one comma-separated string split)."""
        if names is None:
            return None
        if isinstance(names, str):
            return [x.strip() for x in names.split(",") if x.strip()]
        return list(names)

    @staticmethod
    def _pick(available, names, where):
        if names is None:
            return available
        by_name = {v[0]: v for v in available}
        picked = []
        for name in names:
            if name not in by_name:
                raise ModelError(where, f"unknown {where[:-1]} {name!r} (the {where} are: {', '.join(by_name)})")
            if by_name[name] not in picked:
                picked.append(by_name[name])
        return picked

    def model_data(self, guid: str) -> str:
        """model_data.c: the packed arrays and the variables as static data."""
        c = self.c
        ops, sign, parent, joint, origin, axis, skew2, pbody, pat, L0, drod = c.kernel_args
        for name, a in (("sign", sign), ("origin", origin), ("axis", axis), ("skew", skew2), ("pat", pat), ("L0", L0)):
            if a.shape[0] != 1:
                raise ModelError("fmu", f"the kernel's {name} has {a.shape[0]} variants; an FMU holds one linkage")
        st = self.stops
        parts = ["/* written by aerolink.fmu: one linkage's packed arrays (aerolink.reduced.Compiled) */",
                 "#include <math.h>", '#include "aerolink_model.h"', ""]
        arrays = [("int64_t", "ops", ops), ("double", "sign", sign), ("int64_t", "parent", parent),
                  ("int64_t", "joint", joint), ("double", "origin", origin), ("double", "axis", axis),
                  ("double", "skew2", skew2), ("int64_t", "pbody", pbody), ("double", "pat", pat),
                  ("double", "L0", L0), ("int64_t", "drod", drod), ("int64_t", "DI", c.DI), ("int64_t", "IO", c.IO),
                  ("double", "DF", c.DF), ("int64_t", "FO", c.FO),
                  ("int64_t", "stop_j", [s[0] for s in st]), ("double", "stop_bound", [s[1] for s in st]),
                  ("double", "stop_side", [s[2] for s in st]), ("double", "stop_e", [s[3] for s in st]),
                  ("double", "stop_stick", self.stop_stick),
                  ("int64_t", "middles", self.middles), ("double", "y0", self.y0), ("double", "q0", self.q0)]
        parts += [_array(t, f"m_{n}", np.asarray(a)) for t, n, a in arrays]    # (m_: y0 is also <math.h>'s)
        drod_rods = c.rod_buffers[0][-1]          # the drivers' rods, then each rod of c.rods
        parts.append(_array("int64_t", "m_drod_rods", drod_rods))
        for name, nd, dr in (("AL_MODEL", drod.shape[0], "m_drod"), ("AL_MODEL_RODS", drod_rods.shape[0], "m_drod_rods")):
            parts.append(f"const al_model {name} = {{\n"
                         f"    {ops.shape[0]}, {parent.shape[0]}, {pbody.shape[0]}, {L0.shape[1]}, {nd},\n"
                         f"    m_ops, m_sign, m_parent, m_joint, m_origin, m_axis, m_skew2, m_pbody, m_pat, m_L0, {dr},\n"
                         f"    m_DI, m_IO, m_FO, m_DF, {c.DF.shape[0]},\n"
                         f"    {len(st)}, m_stop_j, m_stop_bound, m_stop_side, m_stop_e, m_stop_stick,\n"
                         f"    {len(self.middles)}, m_middles, {_c_float(self.switch)}, m_y0, m_q0}};\n")
        v = self.variables
        parts += [f'const char AL_GUID[] = "{guid}";', f"const double AL_DT = {_c_float(self.dt)};",
                  f"const int AL_NVR = {len(v)};",
                  f"const int AL_VR_KIND[] = {{{', '.join(str(x[2]) for x in v)}}};",
                  f"const int AL_VR_INDEX[] = {{{', '.join(str(x[3]) for x in v)}}};",
                  f"const double AL_VR_FACTOR[] = {{{', '.join(_c_float(x[4]) for x in v)}}};",
                  f"const double AL_VR_START[] = {{{', '.join(_c_float(x[5] or 0.0) for x in v)}}};", ""]
        return "\n".join(parts)

    def description(self, identifier: str, guid: str) -> str:
        """modelDescription.xml (FMI 2.0, co-simulation)."""
        name = self.dyn.model.name or identifier
        files = sorted([p.name for p in _shipped() if p.suffix == ".c"] + ["model_data.c"])
        lines = ['<?xml version="1.0" encoding="UTF-8"?>',
                 f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(name)} guid="{guid}"',
                 '  description="aerolink linkage: fixed-step RK4 with joint stops (inputs and outputs in the model units)"',
                 (f'  generationTool="aerolink {__version__}" variableNamingConvention="flat" '
                  'numberOfEventIndicators="0">'),
                 f'  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true"',
                 '    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false"',
                 '    canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"',
                 '    canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false">',
                 "    <SourceFiles>", *(f'      <File name="{f}"/>' for f in files), "    </SourceFiles>",
                 "  </CoSimulation>",
                 f'  <DefaultExperiment startTime="0" stopTime="1" stepSize="{self.dt!r}"/>',
                 "  <ModelVariables>"]
        outputs = []
        for i, (vname, causality, kind, _, _, start, text) in enumerate(self.variables):
            variability = "fixed" if causality == "parameter" else "continuous"
            extra = ' initial="calculated"' if causality == "output" else ""
            real = f'<Real start="{float(start)!r}"/>' if start is not None else "<Real/>"
            lines.append(f"    <!-- {i + 1} --><ScalarVariable name={quoteattr(vname)} valueReference=\"{i}\" "
                         f'causality="{causality}" variability="{variability}"{extra} description={quoteattr(text)}>'
                         f"{real}</ScalarVariable>")
            if causality == "output":
                outputs.append(i + 1)
        lines.append("  </ModelVariables>")
        lines.append("  <ModelStructure>")
        if outputs:
            unknowns = "".join(f'\n      <Unknown index="{i}"/>' for i in outputs)
            lines += [f"    <Outputs>{unknowns}\n    </Outputs>",
                      f"    <InitialUnknowns>{unknowns}\n    </InitialUnknowns>"]
        lines += ["  </ModelStructure>", "</fmiModelDescription>", ""]
        return "\n".join(lines)


def _shipped() -> list[Path]:
    """The C sources and headers every FMU ships."""
    return sorted(p for p in SOURCES.iterdir() if p.suffix in (".c", ".h"))


def identifier_of(stem: str) -> str:
    """A C identifier from a file name's stem."""
    ident = re.sub(r"\W", "_", stem, flags=re.ASCII) or "model"
    return ident if not ident[0].isdigit() else f"m_{ident}"


def export(model, path, dt: float = 1e-3, inputs=None, outputs=None, *, identifier: str | None = None) -> Path:
    """Write an FMI 2.0 co-simulation FMU of the model's fixed-step simulator to path.

    model : :class:`aerolink.model.Model`, solved by the closed form (the compiled route).
    path : the .fmu file to write.
    dt : the fixed step, s (the FMU's parameter ``dt``, its default).
    inputs, outputs : names to expose (a list, or one comma-separated string); default all,
        except the position inputs: ``position:<driver>`` among the inputs moves that driver
        by position (its ``effort:<driver>`` then an output, not an input).
    identifier : the modelIdentifier (a C identifier, the binary's name); default path's
        stem made one (then path must end in .fmu).

    Raises ModelError for bad arguments (an unknown name, a driver asked for by effort and
    by position), a model that needs the general route, a driver with a force law, an
    initial position beyond a stop, or no working C compiler.
    Returns the path.
    """
    path = Path(path)
    if identifier is None:
        if path.suffix != ".fmu":
            raise ModelError("path", f"an FMU file ends in .fmu, got {path.name!r}")
        identifier = identifier_of(path.stem)
    elif not (isinstance(identifier, str) and re.fullmatch(r"[A-Za-z_]\w*", identifier, flags=re.ASCII)):
        raise ModelError("identifier", f"must be a C identifier (letters, digits, _), got {identifier!r}")
    if not path.resolve().parent.is_dir():
        raise ModelError("path", f"the folder of {str(path)!r} does not exist")
    folder, suffix = platform()
    _compiler()
    ex = _Export(model, dt, inputs, outputs)
    digest = hashlib.sha256()                      # the same FMU, the same GUID
    for a in (*ex.c.kernel_args, ex.c.DI, ex.c.DF, ex.y0, ex.q0, np.asarray([ex.dt])):
        digest.update(np.ascontiguousarray(a).tobytes())
    digest.update(repr((ex.variables, ex.stops, ex.middles, ex.switch, identifier, __version__)).encode())
    for f in _shipped():
        digest.update(f.read_bytes())
    guid = "{" + str(uuid.UUID(bytes=digest.digest()[:16])) + "}"
    generated = {"aerolink_layout.h": _layout_header(), "model_data.c": ex.model_data(guid)}
    with tempfile.TemporaryDirectory(prefix="aerolink_fmu_") as tmp:
        src = Path(tmp, "sources")
        src.mkdir()
        for f in _shipped():
            shutil.copy(f, src / f.name)
        for name, text in generated.items():
            (src / name).write_text(text)
        lib = build(src, Path(tmp, identifier + suffix))
        entries = [("modelDescription.xml", ex.description(identifier, guid).encode())]
        entries += [(f"sources/{f.name}", f.read_bytes()) for f in sorted(src.iterdir())]
        entries.append((f"binaries/{folder}/{identifier}{suffix}", lib.read_bytes()))
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries:
                info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                z.writestr(info, data)
    return path
