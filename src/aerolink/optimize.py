"""Hard-point optimisation: chosen point coordinates within bounds, targets, constraints.

An optimisation file::

    travel: {driver: roll_input, from: -15, to: 15, steps: 31}   # as in a study file
    variables:                                   # hard-point coordinates, model length unit
      points.C.at.x: {min: -60, max: -40}
      points.C.at.y: {min: 2550, max: 2575}
    targets:                                     # least squares on (response - value) / scale
      - {response: q:aileron_r@15, value: -20}
      - {response: q:aileron_r@-15, value: 15}
    constraints:                                 # inequalities on responses
      - {response: min(transmission:CD), min: 45}

Responses are those of `aerolink study` without its ``loads`` columns (the
kinematic columns and ``transmission:<rod>``, deg): a column at a driver value
(``@15``) or its ``min(...)``/``max(...)`` over the ``travel``.  Without a travel (``driver: <name>`` in its place) the sweep runs
from the smallest to the largest ``@`` value (:data:`SPAN_STEPS` values plus
the ``@`` values), and a file with a min/max but no ``@`` value is refused.
Rods without an explicit
length follow the moved points (their length is the design distance of the
new geometry).  Solved with scipy.optimize.minimize (SLSQP; gradients by
finite differences of the solved kinematics, step 1e-6 of each variable's
range); the result says whether it converged (:attr:`OptResult.success`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import Field, PrivateAttr, field_validator, model_validator

from ._schema import Name, Num, PosNum, Strict
from .errors import ModelError, SolveError
from .kinematics import Kinematics
from .model import model_from_dict
from .study import Travel, parse_response
from .yamlio import locate

MAX_ITERATIONS = 200
"""SLSQP iterations at most."""
SPAN_STEPS = 41
"""Sweep steps between the smallest and largest ``@`` value when the file has no travel."""


def _parse(text: str):
    """(how, column, driver value) of a response: ("at", col, value) or ("min"|"max", col, None)."""
    how, col, at = parse_response(text)
    if how is None:
        raise ValueError(f"{text!r}: expected COLUMN@VALUE (a finite driver value), min(COLUMN) or max(COLUMN)")
    return how, col, at


class Bounds(Strict):
    min: Num
    max: Num

    @model_validator(mode="after")
    def _ordered(self):
        if self.min >= self.max:
            raise ValueError("min must be below max")
        return self


class _Response(Strict):
    response: str

    @field_validator("response")
    @classmethod
    def _form(cls, v):
        _parse(v)
        return v


class ResponseTarget(_Response):
    """A target of the least squares: ``response`` should be ``value`` (weighted by 1/scale)."""

    value: Num
    scale: PosNum = 1.0


class ResponseLimit(_Response):
    """An inequality constraint: ``min <= response <= max`` (one bound may be left out)."""

    min: Num | None = None
    max: Num | None = None

    @model_validator(mode="after")
    def _bounds(self):
        if self.min is None and self.max is None:
            raise ValueError("needs a 'min' or a 'max'")
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"min ({self.min:g}) must not be above max ({self.max:g})")
        return self


class OptFile(Strict):
    """An optimisation file (see the module docstring)."""

    driver: Name | None = None
    travel: Travel | None = None
    variables: dict[str, Bounds] = Field(min_length=1)
    targets: list[ResponseTarget] = Field(min_length=1)
    constraints: list[ResponseLimit] = []
    _source: str | None = PrivateAttr(None)
    """The file it was read from (:func:`load_opt`), for the line of a later error."""

    @model_validator(mode="after")
    def _travel(self):
        if self.driver is None and self.travel is None:
            raise ModelError("travel", "give the driver's 'travel: {driver, from, to, steps}' (or 'driver')")
        if self.driver is not None and self.travel is not None and self.driver != self.travel.driver:
            raise ModelError("driver", f"'{self.driver}' is not the travel's driver '{self.travel.driver}'")
        parsed = [(loc, _parse(r)) for loc, r in self.responses()]
        if self.travel is None and all(at is None for _, (_, _, at) in parsed):
            loc = next(loc for loc, (how, _, _) in parsed if how != "at")
            raise ModelError(loc, f"{dict(self.responses())[loc]}: a min/max over the travel needs the file's "
                             "'travel: {driver, from, to, steps}' (there is no @ value to span)")
        return self

    @property
    def driver_name(self) -> str:
        return self.travel.driver if self.travel is not None else self.driver

    def responses(self) -> list[tuple[str, str]]:
        """(location in the file, response) of every target and constraint."""
        return ([(f"targets.{i}.response", t.response) for i, t in enumerate(self.targets)]
                + [(f"constraints.{i}.response", c.response) for i, c in enumerate(self.constraints)])


@dataclass
class OptResult:
    """The optimised model, its variables and responses; ``success`` is SLSQP's own
    verdict (False: stopped without converging, the model is the last iterate)."""

    model: object
    values: dict
    responses: dict
    success: bool
    message: str

    def to_dict(self) -> dict:
        return {"variables": self.values, "responses": self.responses, "success": self.success,
                "message": self.message}


def load_opt(path) -> OptFile:
    """Read an optimisation file; ModelError with the file (and line) for every problem,
    also for those found later against the model (:func:`optimize`)."""
    from .yamlio import load_validated

    opt = load_validated(path, OptFile)
    opt._source = str(path)
    return opt


def _grid(parsed, travel: Travel | None) -> tuple[np.ndarray, np.ndarray]:
    """The driver values to sweep, and which of them are on the travel (for min/max)."""
    ats = sorted({a for _, _, a in parsed if a is not None})
    if travel is None:
        if not ats:
            raise ModelError("travel", "a min/max over the travel needs 'travel: {driver, from, to, steps}' "
                             "(there is no @ value to span)")
        span = np.linspace(ats[0], ats[-1], SPAN_STEPS)
    else:
        span = travel.grid()
    grid = np.unique(np.r_[span, ats])
    return grid, np.isin(grid, span)


def _columns(model, driver: str, grid) -> dict:
    from .travel import transmission_angles

    kin = Kinematics(model)
    res = kin.sweep(driver, grid)
    cols = res.columns() | {f"toggle:{k}": v for k, v in (res.toggle_ratio or {}).items()}
    return cols | {f"transmission:{k}": v for k, v in transmission_angles(kin, res).items()}


def evaluate(model, driver: str, responses: list[str], travel: Travel | None = None) -> dict:
    """Each response of a model: a column at a driver value, or its min/max over the
    travel (without one, over the span of the @-values; refused when there are none).

    Raises
    ------
    ModelError
        For a response of unknown form or column, or a min/max without a travel.
    SolveError
        When the linkage cannot be solved on the sweep.
    """
    try:
        parsed = {r: _parse(r) for r in responses}
    except ValueError as e:
        raise ModelError("responses", str(e)) from None
    grid, on_travel = _grid(list(parsed.values()), travel)
    cols = _columns(model, driver, grid)
    out = {}
    for text, (how, col, at) in parsed.items():
        if col not in cols:
            raise ModelError(f"responses.{text}", f"unknown column '{col}'")
        v = cols[col]
        out[text] = float(v[int(np.argmin(np.abs(grid - at)))] if how == "at" else getattr(np, how)(v[on_travel]))
    return out


def _check(model, opt: OptFile) -> None:
    """The file against the model: variables, driver and response columns (located)."""
    for key in opt.variables:
        parts = key.split(".")
        if not (len(parts) == 4 and parts[0] == "points" and parts[1] in model.points and parts[2] == "at"
                and parts[3] in ("x", "y", "z")):
            raise ModelError(f"variables.{key}", "expected points.<point>.at.<x|y|z> of a point of the model")
    model.check_driver(opt.driver_name, "travel.driver" if opt.travel is not None else "driver")
    known = _columns(model, opt.driver_name, [0.0])          # the design position: its columns, not values
    for loc, r in opt.responses():
        col = _parse(r)[1]
        if col not in known:
            raise ModelError(loc, f"{r}: unknown column '{col}'")


def optimize(model, opt: OptFile) -> OptResult:
    """Solve the optimisation (see the module docstring)."""
    from scipy.optimize import minimize

    try:
        _check(model, opt)
    except ModelError as e:                     # a problem of the file, not of the model
        raise locate(e, opt._source) from None
    base = model.to_dict()
    keys = list(opt.variables)
    driver = opt.driver_name
    lo = np.array([opt.variables[k].min for k in keys])
    hi = np.array([opt.variables[k].max for k in keys])
    x0 = np.array([model.points[k.split(".")[1]].at["xyz".index(k[-1])] for k in keys])
    x0 = np.clip(x0, lo, hi)
    names = [r for _, r in opt.responses()]
    cache: dict = {}

    def build(x):
        d = {**base, "points": {k: dict(v) for k, v in base["points"].items()}}
        for key, value in zip(keys, x):
            p = key.split(".")[1]
            at = list(d["points"][p]["at"])
            at["xyz".index(key[-1])] = float(value)
            d["points"][p] = {**d["points"][p], "at": at}
        return model_from_dict(d)

    def responses(x):
        k = tuple(np.round(x, 12))
        if k not in cache:
            try:
                cache[k] = evaluate(build(x), driver, names, opt.travel)
            except SolveError:
                cache[k] = None
        return cache[k]

    def objective(x):
        r = responses(x)
        if r is None:
            return 1e12
        return sum(((r[t.response] - t.value) / t.scale) ** 2 for t in opt.targets)

    cons = []
    for c in opt.constraints:
        if c.min is not None:
            cons.append({"type": "ineq", "fun": lambda x, c=c: (responses(x) or {c.response: -1e6})[c.response] - c.min})
        if c.max is not None:
            cons.append({"type": "ineq", "fun": lambda x, c=c: c.max - (responses(x) or {c.response: 1e6})[c.response]})
    sol = minimize(objective, x0, method="SLSQP", bounds=list(zip(lo, hi)), constraints=cons,
                   options={"ftol": 1e-14, "maxiter": MAX_ITERATIONS, "eps": 1e-6 * float(np.max(hi - lo))})
    best = build(sol.x)
    final = evaluate(best, driver, names, opt.travel)
    return OptResult(best, dict(zip(keys, map(float, sol.x))), final, bool(sol.success), str(sol.message))
