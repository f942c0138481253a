"""Tolerance and design studies on the batched closed-form kernel.

A study file names the design, the driver's travel, the varied model
quantities and the responses::

    samples: 2000
    seed: 7
    design: lhs          # random (default), lhs (Latin hypercube), sobol, or factorial
    travel: {driver: roll_input, from: -15, to: 15, steps: 61}
    parameters:
      points.C.at: {tolerance: 0.3, distribution: normal}      # each coordinate; tolerance = 3 sigma
      constraints.CD.length: {tolerance: 0.5, distribution: uniform}
      bodies.aileron_r.joint.axis: {tolerance: 0.2, distribution: normal}   # deg of axis tilt
    responses: [q:aileron_r@15, q:aileron_r@-15, qd:aileron_r@0, max(toggle:CD), max(force:CD)]

- ``levels`` instead of tolerances (offsets from nominal: a number for a
  length, [x, y, z] for a point, [tilt1, tilt2] deg for an axis) give a full
  factorial: every combination once (``samples`` is their product).  Its
  first-order Sobol indices are the main effects, exact for the design.
- ``design: sobol`` (``samples`` a power of 2, n) evaluates Saltelli's
  n (d + 2) rows (scrambled Sobol' points) and reports first-order and total
  Sobol indices per parameter column (scipy.stats.sobol_indices); the table
  and the statistics are those of the first n rows (a plain random sample).
- Every design reports standardised regression coefficients.

Rod lengths stay at their nominal values when a point moves (a tolerance on a
hole moves the hole, not the rod).  A response is a sweep column (``q:``,
``qd:``, ``qdd:``, ``<point>.x`` ...), ``toggle:<rod>``, ``transmission:<rod>``
(deg; for a rod whose loop turns a body hinged on the ground) or a column of
``aerolink loads`` (``effort:``, ``force:``, ``reaction:``, ``hinge_moment:``,
``deflection:``, ``grip_force:``, ``stress:``, ``margin:``, ``friction:``,
``tension:``), at one driver value (``@15``, which must lie on the travel grid)
or as its ``min(...)``/``max(...)`` over the travel.

The loads of every sample x travel value are solved at once by the statics'
batched route (:func:`aerolink.statics.variant_loads`: each row's equilibrium
on its own points, axes and configuration), equal to each sample built as a
model of its own and solved by :func:`aerolink.statics.loads` to rounding
(1e-9 of a column's scale is tested).  A study takes the per-model route
instead, about 30 ms a sample, where the batched one would read the model's own
design geometry (:func:`aerolink.statics.variants_refusal`): a model with cables
or pulleys, or with a closure's friction; a slider's friction with its axis
varied; a spring without a free length, or a rod with a mass, at a varied point.
A chunk in which a sample fails in the statics (a dead centre) is solved
sample by sample too, so that exactly that sample is counted as failed.  Samples whose linkage cannot
assemble anywhere on the travel, or that make no valid model (a rod length
of zero or less, a point that must meet another moved off it, ...: what
:func:`aerolink.model_from_dict` would refuse), are counted as failed and
kept (NaN responses), never dropped.

Sizes are bounded so that a study fits the 24 GB machine it is planned for,
and a file beyond them is refused before anything is allocated: at most
:data:`MAX_SAMPLES` evaluated samples (a full factorial's product of level
counts, a Sobol design's n (d + 2) rows), :data:`MAX_CELLS` table entries
(samples x (parameter columns + responses)) and :data:`MAX_STEPS` travel
steps.  The run time is some microseconds per sample and travel step on the
closed form, a few times that with responses from the loads (benchmarks/study.py).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import BeforeValidator, Field, PrivateAttr, field_validator, model_validator

from ._schema import Name, Num, Strict
from .constraints import kind as closure_kind
from .errors import ModelError
from .joints import kind as joint_kind
from .kinematics import Kinematics
from .yamlio import locate

MAX_SAMPLES = 10_000_000
"""Evaluated samples per study (random, lhs and factorial rows; n (d + 2) for sobol):
their offsets, varied values and responses take a few GB at this size."""
MAX_CELLS = 200_000_000
"""Table entries per study, samples x (parameter columns + responses): 1.6 GB a copy,
and the summary holds a few copies at once."""
MAX_STEPS = 100_000
"""Travel steps of a study (or an optimisation): the batched kernel then takes one
sample per call (see :data:`STUDY_CHUNK_ROWS`)."""
STUDY_CHUNK_ROWS = 100_000
"""Sample x travel-step rows per batched kernel call: a chunk holds
max(1, STUDY_CHUNK_ROWS // steps) samples, so that a call's arrays stay a few hundred MB."""

STATICS_BLOCK_ROWS = 16_384
"""Sample x travel-step rows per call of the batched statics within a chunk: small enough
that a call's arrays stay in cache-friendly sizes (tens of MB), large enough that the
per-call overhead (some 20 ms) is a microsecond or two a row."""


def _count(v):
    if isinstance(v, bool) or not isinstance(v, int):
        raise ValueError(f"must be a whole number, got {v!r}")
    return v


Count = Annotated[int, BeforeValidator(_count)]
"""A whole number in a study or optimisation file (not a bool, not 3.0)."""


class Parameter(Strict):
    """A varied model quantity: a ``tolerance`` (3 sigma for ``normal``, the half
    width for ``uniform``) for random, Latin-hypercube and Sobol designs, or
    ``levels`` (offsets from nominal: numbers for a rod length, [x, y, z] for a
    point, [tilt1, tilt2] deg for an axis) for a full-factorial design."""

    tolerance: Num | None = Field(None, ge=0.0)
    distribution: str = "normal"
    levels: list | None = None

    @model_validator(mode="after")
    def _known(self):
        if self.distribution not in ("normal", "uniform"):
            raise ValueError(f"unknown distribution {self.distribution!r} (expected normal or uniform)")
        if (self.tolerance is None) == (self.levels is None):
            raise ValueError("give either a 'tolerance' or 'levels'")
        if self.levels is not None and len(self.levels) < 2:
            raise ValueError("'levels' needs at least two values")
        return self


class Travel(Strict):
    """The driver's travel: ``steps`` values from ``from`` to ``to`` (its model unit),
    2 to :data:`MAX_STEPS` steps."""

    driver: Name
    from_: Num = Field(alias="from")
    to: Num
    steps: Count

    @field_validator("steps")
    @classmethod
    def _steps(cls, v):
        if not 2 <= v <= MAX_STEPS:
            raise ValueError(f"must be from 2 to {MAX_STEPS:,} travel steps (got {v})")
        return v

    def grid(self) -> np.ndarray:
        """The driver values, (steps,) array."""
        return np.linspace(self.from_, self.to, self.steps)


DESIGNS = ("random", "lhs", "sobol", "factorial")

_WIDTH = {"points": 3, "constraints": 1, "bodies": 2}
"""Table columns of a parameter by the first part of its path (x, y, z of a point; a
rod's length; two tilts of an axis); a path of no known kind is refused later."""


class StudyFile(Strict):
    """A study file (see the module docstring); sizes within :data:`MAX_SAMPLES`,
    :data:`MAX_CELLS` and :data:`MAX_STEPS`."""

    samples: Count | None = None
    seed: Count = 0
    design: str | None = None
    travel: Travel
    parameters: dict[str, Parameter] = Field(min_length=1)
    responses: list[str] = Field(min_length=1)
    _source: str | None = PrivateAttr(None)
    """The file it was read from (:func:`load_study`), for the line of a later error."""

    @field_validator("samples")
    @classmethod
    def _samples(cls, v):
        if v is not None and not 2 <= v <= MAX_SAMPLES:
            raise ValueError(f"must be from 2 to {MAX_SAMPLES:,} samples per study (got {v})")
        return v

    @field_validator("seed")
    @classmethod
    def _seed(cls, v):
        if v < 0:
            raise ValueError(f"must be a non-negative whole number (got {v})")
        return v

    @model_validator(mode="after")
    def _design(self):
        levels = [p.levels is not None for p in self.parameters.values()]
        design = self.design or ("factorial" if all(levels) else "random")
        if design not in DESIGNS:
            raise ModelError("design", f"unknown design {design!r} (expected random, lhs, sobol or factorial)")
        if design == "factorial":
            if not all(levels):
                raise ModelError("design", "a factorial design needs 'levels' on every parameter")
            n = math.prod(len(p.levels) for p in self.parameters.values())      # Python ints: no overflow
            if n > MAX_SAMPLES:
                raise ModelError("parameters", f"a full factorial of these levels has {n:,} samples; at most "
                                 f"{MAX_SAMPLES:,} samples per study")
            if self.samples is not None and self.samples != n:
                raise ModelError("samples", f"a full factorial of these levels has {n} samples, not {self.samples}; "
                                 "leave 'samples' out")
            rows, where = n, "parameters"
        else:
            if any(levels):
                raise ModelError("parameters", f"'levels' make a factorial design; a {design} design needs a "
                                 "'tolerance' on every parameter")
            if self.samples is None:
                raise ModelError("samples", f"a {design} design needs 'samples'")
            rows, where = self.samples, "samples"
            if design == "sobol":
                if self.samples & (self.samples - 1):
                    raise ModelError("samples", f"a sobol design needs a power of 2 of 'samples', got {self.samples}")
                rows = self.samples * (self._columns() + 2)
                if rows > MAX_SAMPLES:
                    raise ModelError("samples", f"a sobol design of {self.samples} samples over {self._columns()} "
                                     f"parameter columns evaluates {rows:,} samples; at most {MAX_SAMPLES:,} per study")
        cells = rows * (self._columns() + len(self.responses))
        if cells > MAX_CELLS:
            raise ModelError(where, f"{rows:,} samples x {self._columns() + len(self.responses)} columns (parameters "
                             f"and responses) make {cells:,} table entries; at most {MAX_CELLS:,} per study")
        object.__setattr__(self, "design", design)
        return self

    def _columns(self) -> int:
        return sum(_WIDTH.get(path.split(".")[0], 1) for path in self.parameters)


@dataclass
class StudyResult:
    """Samples (parameters and responses, one row each) and their summary."""

    table: dict
    summary: dict

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(self.table)


_RESPONSE = re.compile(r"^(?:(min|max)\((.+)\)|(.+)@(-?[0-9.eE+-]+))$")


def parse_response(text: str) -> tuple:
    """(how, column, driver value) of a response: ("at", col, value) for ``col@value``,
    ("min" or "max", col, None) for ``min(col)``; (None, None, None) when the text is
    neither (or its value is not a finite number)."""
    m = _RESPONSE.match(text.replace(" ", ""))
    if m is None:
        return None, None, None
    if m.group(1):
        return m.group(1), m.group(2), None
    try:
        at = float(m.group(4))
    except ValueError:
        return None, None, None
    return ("at", m.group(3), at) if math.isfinite(at) else (None, None, None)


def load_study(path) -> StudyFile:
    """Read a study file; ModelError with the file (and line) for every problem,
    also for those found later against the model (:func:`run_study`)."""
    from .yamlio import load_validated

    study = load_validated(path, StudyFile)
    study._source = str(path)
    return study


def _transmission(kin, r, rod: str, kw) -> np.ndarray:
    """Transmission angle (deg) of a rod in every variant: asin |rod . pin direction|,
    the pin being the rod end its loop turns, about that body's (varied) axis."""
    from .closedform import RSSR

    cm, prog = kin.cm, kin.program
    op = next(o for o in prog.ops if o[0] == RSSR and cm.rod_names[o[3]] == rod)
    _, b, _, _, p, q = op
    body = cm.body_names[b]
    u = np.broadcast_to(kw["axes"].get(body, cm.joint_axis[b]), r.X[:, 0].shape)
    u = u / np.linalg.norm(u, axis=-1, keepdims=True)
    o = np.broadcast_to(cm.joint_origin[b], r.X[:, 0].shape)
    d = r.X[:, p] - r.X[:, q]
    w = np.cross(u, r.X[:, p] - o)
    c = np.abs(np.einsum("Ni,Ni->N", d, w)) / (np.linalg.norm(d, axis=1) * np.linalg.norm(w, axis=1))
    return np.degrees(np.arcsin(np.clip(c, 0.0, 1.0)))


LOADS = ("effort:", "force:", "reaction:", "hinge_moment:", "deflection:", "stress:", "margin:", "friction:",
         "tension:", "grip_force:")
"""Response columns from the statics (``aerolink loads``), solved for every sample x travel
value at once by :func:`aerolink.statics.variant_loads`, or per sample (see the module
docstring)."""


def _base_dict(model) -> dict:
    """The model as plain data with every rod length explicit (its nominal value), so
    that a moved point moves a hole, not a rod."""
    base = model.to_dict()
    for rod, c in base["constraints"].items():
        if c["type"] == "rod":
            c["length"] = model.rod_length(rod)
    return base


def _sample_model(base: dict, draws, i: int):
    """Sample i of draws as a model of its own (ModelError if it makes none)."""
    import copy

    from .model import model_from_dict

    d = copy.deepcopy(base)
    for kind, name, value in draws:
        if kind == "point":
            d["points"][name]["at"] = value[i].tolist()
        elif kind == "length":
            d["constraints"][name]["length"] = float(value[i])
        else:
            d["bodies"][name]["joint"]["axis"] = value[i].tolist()
    return model_from_dict(d)


def _invalid(model, draws) -> np.ndarray:
    """(N,) bool: the samples that make no valid model, by the rules of
    :func:`aerolink.model_from_dict` that the varied quantities touch: finite
    numbers, positive rod lengths, non-zero axes, a model size that does not
    overflow, the points of a spherical or revolute closure still coinciding, and
    a surface's trailing edge off its hinge axis and not moving horizontally."""
    n = draws[0][2].shape[0]
    bad = np.zeros(n, dtype=bool)
    points, axes = {}, {}
    with np.errstate(over="ignore", invalid="ignore"):
        for kind, name, value in draws:
            bad |= ~np.isfinite(value).reshape(n, -1).all(axis=1)
            if kind == "length":
                bad |= ~(value > 0.0)
            elif kind == "axis":
                bad |= ~(np.linalg.norm(value, axis=1) >= 1e-12)
                axes[name] = value
            else:
                points[name] = value
        fixed = [p.at for k, p in model.points.items() if k not in points]
        fixed += [b.joint.origin for b in model.bodies.values() if getattr(b.joint, "origin", None) is not None]
        every = np.concatenate([np.broadcast_to(np.asarray(fixed, dtype=float).reshape(-1, 3), (n, len(fixed), 3))]
                               + [v[:, None] for v in points.values()], axis=1)
        size = np.maximum(np.linalg.norm(every.max(axis=1) - every.min(axis=1), axis=1), 1e-12)
        bad |= ~np.isfinite(size)
        at = lambda p: points.get(p, np.asarray(model.points[p].at, dtype=float))
        for c in model.constraints.values():       # varied points must still close the loop
            prim = closure_kind(c).rows(c)
            if prim.rod or prim.coupler or not (set(c.between) & set(points)):
                continue
            p, q = c.between
            d = at(q) - at(p)
            if not prim.coincide:                 # on the line through P along the axis
                u = np.asarray(c.axis, dtype=float) / np.linalg.norm(c.axis)
                d = d - (d @ u)[..., None] * u
            bad |= ~(np.linalg.norm(d, axis=-1) <= 1e-9 * size)
        up = np.asarray(model.up) / np.linalg.norm(model.up)
        for s in model.surfaces.values():
            if s.trailing_edge in points or s.body in axes:
                j = model.bodies[s.body].joint
                u = axes.get(s.body, np.asarray(j.axis, dtype=float))
                u = u / np.linalg.norm(u, axis=-1, keepdims=True)
                lever = np.cross(u, at(s.trailing_edge) - np.asarray(j.origin))
                norm = np.linalg.norm(lever, axis=-1)
                bad |= ~(norm > 1e-9 * size) | ~(np.abs(lever @ up) >= 1e-6 * norm)
    return bad


def _rows(r, rows):
    """The KinematicsResult of variants `r` at the rows `rows` (indices or a slice)."""
    from dataclasses import replace

    per_row = {k: getattr(r, k)[rows] for k in ("values", "q", "qd", "qdd", "X", "V", "A", "residual")}
    return replace(r, **per_row, toggle_ratio={k: v[rows] for k, v in (r.toggle_ratio or {}).items()},
                   failed=None if r.failed is None else r.failed[rows])


def _design(kin, kw, rows):
    """The statics' Design (varied points, unit axes) of the variants' rows `rows`, from
    the keyword arrays given to ``kin.variants``."""
    from .rotations import unit
    from .statics import Design

    cm = kin.cm
    return Design({cm.point_names.index(k): v[rows] for k, v in kw["points"].items()},
                  {cm.body_names.index(k): unit(v[rows]) for k, v in kw["axes"].items()})


def _chunk(model, driver, grid, draws, responses, per_model=False):
    """Responses (and failures) of one chunk of samples: one batched closed-form call
    over every sample x travel value and, for responses from the loads, one batched
    statics over them (:func:`aerolink.statics.variant_loads`), or the statics of each
    sample built as a model of its own where that route cannot take the model
    (:func:`aerolink.statics.variants_refusal`), a sample of the chunk fails in the
    statics (a dead centre: the per-model route then finds which), or `per_model`.
    A plain function, so Dask can ship it."""
    from .errors import SolveError
    from .statics import loads, variant_loads, variants_refusal

    kin = Kinematics(model)
    T = grid.size
    n = draws[0][2].shape[0]
    invalid = _invalid(model, draws)
    kw = {"points": {}, "axes": {}, "lengths": {}}
    nominal = {"point": lambda k: model.points[k].at, "length": model.rod_length,
               "axis": lambda k: model.bodies[k].joint.axis}
    for kind, name, value in draws:
        # a sample that makes no model is solved at the nominal geometry, then flagged
        value = np.where(invalid.reshape((n,) + (1,) * (value.ndim - 1)), np.asarray(nominal[kind](name)), value)
        kw[{"point": "points", "axis": "axes", "length": "lengths"}[kind]][name] = np.repeat(value, T, axis=0)
    r = kin.variants(driver, np.tile(grid, n), **kw)
    cols = r.columns() | {f"toggle:{k}": v for k, v in (r.toggle_ratio or {}).items()}
    for _, _, col, _ in responses:
        if col.startswith("transmission:") and col not in cols:
            cols[col] = _transmission(kin, r, col.split(":", 1)[1], kw)
    bad = r.failed.reshape(n, T).any(axis=1) | invalid
    wanted = sorted({col for _, _, col, _ in responses if col.startswith(LOADS)})
    if wanted:
        for col in wanted:
            cols[col] = np.full(n * T, np.nan)
        good = np.flatnonzero(~bad)
        varied = {kind: {name for k, name, _ in draws if k == kind} for kind in ("point", "axis")}
        batch = not per_model and good.size and variants_refusal(model, varied["point"], varied["axis"]) is None
        base = None
        per_block = max(1, STATICS_BLOCK_ROWS // T if batch else good.size)
        for lo in range(0, good.size, per_block):
            some = good[lo:lo + per_block]
            if batch:
                rows = (slice(some[0] * T, (some[-1] + 1) * T) if some[-1] - some[0] + 1 == some.size
                        else (some[:, None] * T + np.arange(T)).ravel())     # a view where they follow on
                try:
                    block = variant_loads(kin, driver, _rows(r, rows), _design(kin, kw, rows)).columns()
                except (ModelError, SolveError):   # a sample of the block fails: the per-model route finds which
                    pass
                else:
                    for col in wanted:
                        cols[col][rows] = block[col]
                    continue
            if base is None:
                base = _base_dict(model)
            for i in some:
                try:
                    lr = loads(_sample_model(base, draws, i), driver, grid).columns()
                except (ModelError, SolveError):
                    bad[i] = True
                    continue
                for col in wanted:
                    cols[col][i * T:(i + 1) * T] = lr[col]
    out = {}
    for name, how, col, at in responses:
        v = cols[col].reshape(n, T)
        val = v[:, int(np.argmin(np.abs(grid - at)))] if how == "at" else getattr(np, how)(v, axis=1)
        out[name] = np.where(bad, np.nan, val)       # NaN for a failed sample
    return out, bad


class _progress:
    """A rich progress bar over the chunks on a terminal (stderr), for studies of more
    than a few chunks; silent otherwise.  Calling it advances one chunk."""

    def __init__(self, total: int):
        import sys

        self.bar = None
        if total > 3 and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import Progress

            self.bar = Progress(console=Console(stderr=True), transient=True)
            self.task = self.bar.add_task("samples", total=total)

    def __enter__(self):
        if self.bar is not None:
            self.bar.__enter__()
        return self

    def __call__(self):
        if self.bar is not None:
            self.bar.advance(self.task)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False


@dataclass(frozen=True)
class _Param:
    """A study parameter: its path, kind (point, length, axis), the model's name, its
    table columns and its nominal value."""

    path: str
    kind: str
    name: str
    columns: tuple
    nominal: np.ndarray
    spec: Parameter


def _parameters(model, kin, study) -> list[_Param]:
    cm = kin.cm
    out = []
    for path, spec in study.parameters.items():
        parts = path.split(".")
        if len(parts) == 3 and parts[0] == "points" and parts[2] == "at" and parts[1] in model.points:
            out.append(_Param(path, "point", parts[1], tuple(f"{path}.{a}" for a in "xyz"),
                              np.asarray(model.points[parts[1]].at, dtype=float), spec))
        elif len(parts) == 3 and parts[0] == "constraints" and parts[2] == "length" and parts[1] in cm.rod_names:
            out.append(_Param(path, "length", parts[1], (path,), np.array([model.rod_length(parts[1])]), spec))
        elif (len(parts) == 4 and parts[0] == "bodies" and parts[2:] == ["joint", "axis"] and parts[1] in model.bodies
              and joint_kind(model.bodies[parts[1]].joint).varies_axis):
            out.append(_Param(path, "axis", parts[1], (f"{path}.tilt1", f"{path}.tilt2"),
                              np.asarray(model.bodies[parts[1]].joint.axis, dtype=float), spec))
        else:
            raise ModelError(f"parameters.{path}", "not a toleranceable quantity (points.<p>.at, "
                             "constraints.<rod>.length, bodies.<b>.joint.axis of a revolute or prismatic joint)")
        if spec.levels is not None:
            width = len(out[-1].columns)
            for lv in spec.levels:
                ok = (isinstance(lv, (int, float)) and not isinstance(lv, bool)) if width == 1 else (
                    isinstance(lv, (list, tuple)) and len(lv) == width
                    and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in lv))
                if not ok:
                    raise ModelError(f"parameters.{path}.levels", f"each level must be {'a number' if width == 1 else f'{width} numbers'}"
                                     f" (an offset from nominal), got {lv!r}")
    return out


def _offsets(params, study) -> tuple[np.ndarray, int]:
    """The offsets from nominal, one row per evaluation, and the number of samples
    (rows of the design proper; a Sobol design evaluates n (d + 2) rows)."""
    from scipy.stats import norm, qmc, uniform

    dists = [None if p.spec.tolerance == 0 else norm(0.0, p.spec.tolerance / 3.0) if p.spec.distribution == "normal"
             else uniform(-p.spec.tolerance, 2.0 * p.spec.tolerance)
             for p in params if p.spec.tolerance is not None for _ in p.columns]
    d, S = len(dists), study.samples
    if study.design == "factorial":         # every combination once, the last parameter's levels fastest
        levels = [np.asarray(p.spec.levels, dtype=float).reshape(len(p.spec.levels), -1) for p in params]
        index = np.unravel_index(np.arange(math.prod(len(lv) for lv in levels)), [len(lv) for lv in levels])
        D = np.hstack([lv[i] for lv, i in zip(levels, index)])
        return D, len(D)
    if study.design == "sobol":           # Saltelli: A, B and, for each column i, A with B's column i
        AB = qmc.Sobol(d=2 * d, scramble=True, seed=study.seed).random(S)
        A, B = AB[:, :d], AB[:, d:]
        U = np.vstack([A, B] + [np.where(np.arange(d) == i, B, A) for i in range(d)])
    elif study.design == "lhs":           # each dimension stratified in S bins
        U = qmc.LatinHypercube(d=d, seed=study.seed).random(S)
    else:
        U = np.random.default_rng(study.seed).random((S, d))
    U = np.clip(U, 1e-12, 1 - 1e-12)
    return np.column_stack([np.zeros(len(U)) if dist is None else dist.ppf(U[:, i])
                            for i, dist in enumerate(dists)]), S


def _draws(params, D) -> tuple[dict, list]:
    """Table columns of the offsets D, and the varied values (kind, name, (N, ...))."""
    from .rotations import perpendiculars, unit

    table, draws, i = {}, [], 0
    for p in params:
        w = len(p.columns)
        x = D[:, i:i + w]
        i += w
        table |= {c: x[:, j] for j, c in enumerate(p.columns)}
        if p.kind == "point":
            draws.append(("point", p.name, p.nominal + x))
        elif p.kind == "length":
            draws.append(("length", p.name, p.nominal[0] + x[:, 0]))
        else:
            u = unit(p.nominal)
            e1, e2 = perpendiculars(u)
            a, b = np.radians(x[:, 0]), np.radians(x[:, 1])
            draws.append(("axis", p.name, u + a[:, None] * e1 + b[:, None] * e2))
    return table, draws


def _responses(model, kin, study, grid) -> list:
    from .closedform import RSSR

    cm, tr = kin.cm, study.travel
    names = set(cm.point_names)
    rssr_on_ground = {cm.rod_names[o[3]] for o in kin.program.ops if o[0] == RSSR and cm.body_parent[o[1]] < 0}
    loads_columns = set()
    if any((parse_response(t)[1] or "").startswith(LOADS) for t in study.responses):
        from .statics import loads

        loads_columns = set(loads(model, tr.driver, grid[:1]).columns())     # the nominal model's statics
    out = []
    for text in study.responses:
        how, col, at = parse_response(text)
        if how is None:
            raise ModelError(f"responses.{text}", "expected COLUMN@VALUE (a finite driver value), min(COLUMN) "
                             "or max(COLUMN)")
        if at is not None and not np.any(np.isclose(grid, at, atol=1e-9 * max(1.0, abs(at)))):
            raise ModelError(f"responses.{text}", f"{at:g} is not on the travel grid ({tr.from_:g} to {tr.to:g}, "
                             f"{tr.steps} steps)")
        ok = (col.split(":")[0] in ("q", "qd", "qdd") and col.split(":", 1)[-1] in cm.coordinates) or \
             (col.startswith("toggle:") and col[7:] in kin.program.rod_names) or \
             (col.startswith("transmission:") and col[13:] in rssr_on_ground) or \
             (col.rsplit(".", 1)[0] in names) or col in loads_columns
        if not ok:
            raise ModelError(f"responses.{text}", f"unknown column '{col}'")
        out.append((text, how, col, at))
    return out


def _evaluate(model, driver, grid, draws, responses, client):
    """Responses and failures of every row of draws, chunk by chunk (here or on Dask)."""
    N, size = draws[0][2].shape[0], max(1, STUDY_CHUNK_ROWS // grid.size)
    chunks = [(lo, min(N, lo + size)) for lo in range(0, N, size)]
    tasks = [(model, driver, grid, [(kind, name, value[lo:hi]) for kind, name, value in draws], responses)
             for lo, hi in chunks]
    if client is None:
        parts = []
        with _progress(len(tasks)) as bar:
            for task in tasks:
                parts.append(_chunk(*task))
                bar()
    else:                                           # one task per chunk on the Dask cluster
        parts = client.gather(client.map(_chunk, *zip(*tasks), pure=False))
    out = {name: np.concatenate([p[0][name] for p in parts]) for name, *_ in responses}
    return out, np.concatenate([p[1] for p in parts])


def _main_effects(params, D, y) -> dict:
    """First-order Sobol indices of a full factorial: the variance of the mean response
    at each level of a parameter over the variance of the response (exact for the
    design's discrete uniform levels)."""
    out, i = {}, 0
    V = np.var(y)
    for p in params:
        w = len(p.columns)
        keys = [tuple(r) for r in D[:, i:i + w]]
        i += w
        levels = {}
        for k, v in zip(keys, y):
            levels.setdefault(k, []).append(v)
        means = np.array([np.mean(v) for v in levels.values()])
        out[p.path] = float(np.var(means) / V) if V > 0 else 0.0
    return out


def run_study(model, study: StudyFile, client=None) -> StudyResult:
    """Run the study (see the module docstring).

    client : a dask.distributed Client to spread the chunks over (default: this process)
    """
    kin = Kinematics(model)
    if kin.program is None:
        raise ModelError("", "studies need the closed-form path, and this linkage is solved by Newton")
    tr = study.travel
    try:
        model.check_driver(tr.driver, "travel.driver")
        grid = tr.grid()
        params = _parameters(model, kin, study)
        responses = _responses(model, kin, study, grid)
    except ModelError as e:                     # a problem of the study file, not of the model
        raise locate(e, study._source) from None
    D, S = _offsets(params, study)
    table, draws = _draws(params, D)
    out, failed = _evaluate(model, tr.driver, grid, draws, responses, client)
    extra = {}
    if study.design == "sobol":        # A's rows are the sample; B and the mixed rows feed the indices
        extra = dict(out)
        out = {name: v[:S] for name, v in out.items()}
        table = {k: v[:S] for k, v in table.items()}
        all_failed, failed = failed, failed[:S]
    summary = {"samples": S, "design": study.design, "failed": int(failed.sum()), "responses": {}}
    good = ~failed
    P = np.column_stack(list(table.values()))[good]
    spread = P.std(axis=0)
    Pz = (P - P.mean(axis=0)) / np.where(spread > 0, spread, 1.0)
    for name in out:
        y = out[name][good]
        if not len(y):
            summary["responses"][name] = {"mean": None, "std": None, "min": None, "max": None, "p00135": None,
                                          "p99865": None}
            continue
        entry = {"mean": float(np.mean(y)), "std": float(np.std(y, ddof=1)) if len(y) > 1 else 0.0,
                 "min": float(np.min(y)), "max": float(np.max(y)), "p00135": float(np.quantile(y, 0.00135)),
                 "p99865": float(np.quantile(y, 0.99865))}
        if np.std(y) > 0:       # standardised regression coefficients
            coef, *_ = np.linalg.lstsq(np.column_stack([Pz, np.ones(len(y))]), (y - y.mean()) / y.std(), rcond=None)
            entry["src"] = {k: float(c) for k, c in zip(table, coef[:-1])}
        if study.design == "factorial" and not failed.any():
            entry["sobol_first"] = _main_effects(params, D, out[name])
        if study.design == "sobol":
            entry |= _sobol(table, extra[name], all_failed, S)
        summary["responses"][name] = entry
    return StudyResult(table | out | {"failed": failed}, summary)


def _sobol(table, f, failed, n) -> dict:
    """First-order and total Sobol indices (scipy.stats.sobol_indices, Saltelli 2010)
    per parameter column from the evaluations f of A, B and the mixed matrices."""
    from scipy.stats import sobol_indices

    if failed.any():
        return {"sobol_note": f"not computed: {int(failed.sum())} of the {len(failed)} evaluations failed"}
    d = len(table)
    res = sobol_indices(func={"f_A": f[None, :n], "f_B": f[None, n:2 * n],
                              "f_AB": f[2 * n:].reshape(d, 1, n)}, n=n)
    return {"sobol_first": {k: float(v) for k, v in zip(table, np.ravel(res.first_order))},
            "sobol_total": {k: float(v) for k, v in zip(table, np.ravel(res.total_order))}}
