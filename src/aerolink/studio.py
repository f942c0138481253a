"""aerolink studio: a local web page that moves the linkage and edits its hard points live.

:class:`Studio` holds one model file's editing session: the model as edited, an undo and
redo history, the travel summary of :func:`aerolink.travel.travel` for the model as edited
(and as opened, for the changes), the views fitted to the linkage, its CAD solids
(tessellated once) and the linkage's pose at the drivers' slider values.
:func:`app` serves it with Starlette; :func:`serve` runs that on uvicorn (the optional extra
``pip install -e '.[studio]'``).

Security (the page can rewrite the model file, so only its user may reach it):

- it binds 127.0.0.1 unless another host is asked for with ``allow_remote``;
- every request needs the session's random token (``?token=``, as the printed URL carries it),
  and a Host header naming localhost or 127.0.0.1 (or the host asked for): else 403, so a
  page elsewhere cannot drive it (DNS rebinding);
- saving writes only the model's own path, atomically, after copying the previous version
  to ``MODEL.bak``; the text keeps its comments and layout (:func:`aerolink.yamlio.update_text`);
- the page puts every text from the file into the document as text (``textContent``), never
  as markup; plotly.js is served from the installed plotly package, nothing from a CDN.
"""
from __future__ import annotations

import copy
import json
import math
import secrets
import shutil
from pathlib import Path

import numpy as np

from .errors import AssemblyError, ModelError, SolveError

INSTALL = "pip install -e '.[studio]'"
LOCAL_HOSTS = ("127.0.0.1", "localhost")


def _finite(x):
    """JSON-safe numbers: a non-finite float becomes None."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


class Studio:
    """One model file's editing session (see the module docstring); driver: the one whose
    travel the summary and curves give (default: the model's only driver)."""

    def __init__(self, path, driver: str | None = None):
        from .yamlio import _read, loads_text

        self.path = Path(path)
        if self.path.suffix.lower() not in (".yaml", ".yml"):
            raise ModelError("MODEL", "the studio edits a YAML model file (.yaml, .yml)")
        self.text = _read(self.path)
        model = loads_text(self.text, str(self.path), self.path.parent)
        if driver is None and len(model.drivers) != 1:
            raise ModelError("--driver", f"the model has {len(model.drivers)} drivers "
                             f"({', '.join(model.drivers)}); name the one the summary travels")
        self.driver = model.check_driver(driver) if driver is not None else next(iter(model.drivers))
        # each entry: the model's data, the edit (kind, name) that made it, its evaluation (once)
        self.history = [{"data": model.to_dict(), "edit": None, "evaluation": None}]
        self.at = 0
        # the sliders start where the drivers' motions start (t = 0)
        self.values = {d: float(np.asarray(dr.motion.evaluate(np.zeros(1))[0]).ravel()[0])
                       for d, dr in model.drivers.items()}
        self.solids = _solids(model)
        self.opened = self._evaluate()
        if self.opened["error"] is not None:
            raise ModelError("MODEL", f"the studio needs a model that travels: {self.opened['error']['reason']}")

    # ---- the model as edited ------------------------------------------------------------
    @property
    def data(self) -> dict:
        return self.history[self.at]["data"]

    def _evaluate(self) -> dict:
        """{"model", "summary" (travel JSON) or None, "error": {"where", "reason"} or None, ...} of
        the model as edited, once per history entry."""
        entry = self.history[self.at]
        if entry["evaluation"] is None:
            entry["evaluation"] = self._solve(entry["data"])
        return entry["evaluation"]

    def _solve(self, data: dict) -> dict:
        from .kinematics import Kinematics
        from .model import model_from_dict
        from .travel import travel

        try:
            model = model_from_dict(data, self.path.parent)
            summary = _finite(travel(model, self.driver).to_dict())
            kin = Kinematics(model)
            curves, X = _curves(kin, summary)
        except (ModelError, SolveError, AssemblyError) as e:
            where = getattr(e, "location", "") or getattr(e, "constraint", "") or ""
            return {"model": None, "kin": None, "summary": None, "curves": None, "view": None,
                    "error": {"where": str(where), "reason": str(e)}}
        view = _fitted(model, np.concatenate([X.reshape(-1, 3)] + [np.c_[m["x"], m["y"], m["z"]]
                                                                   for m in self.solids["meshes"]]))
        return {"model": model, "kin": kin, "summary": summary, "curves": curves, "view": view, "error": None}

    def edit(self, kind: str, name: str, axis: int, value: float) -> dict:
        """Set one coordinate (axis 0, 1, 2) of a point's ``at`` (kind "point") or of a body's
        joint origin or axis ("origin", "axis"), or a rod's length ("length", axis 0); the
        state after it (an edit the linkage cannot take is kept, with its reason; setting the
        value an entry has is no edit)."""
        data = copy.deepcopy(self.data)
        value = float(value)
        if not math.isfinite(value):
            raise ModelError(f"{kind}.{name}", f"must be a finite number, got {value!r}")
        if kind != "length" and axis not in (0, 1, 2):
            raise ModelError(f"{kind}.{name}", f"axis must be 0, 1 or 2 (x, y, z), got {axis!r}")
        try:
            if kind == "point":
                holder, key = data["points"][name]["at"], axis
            elif kind in ("origin", "axis"):
                holder, key = data["bodies"][name]["joint"][kind], axis
            elif kind == "length":
                holder, key = data["constraints"][name], "length"
                if holder.get("type") != "rod":
                    raise KeyError(name)
            else:
                raise ModelError("kind", f"unknown entry kind {kind!r} (point, origin, axis, length)")
            if (holder.get(key) if isinstance(holder, dict) else holder[key]) == value:
                return self.state()                # (a browser sends a change again on blur)
            holder[key] = value
        except (KeyError, IndexError, TypeError):
            raise ModelError(f"{kind}.{name}", "no such entry in the model") from None
        self.history = self.history[:self.at + 1] + [{"data": data, "edit": (kind, name), "evaluation": None}]
        self.at += 1
        return self.state()

    def undo(self) -> dict:
        self.at = max(0, self.at - 1)
        return self.state()

    def redo(self) -> dict:
        self.at = min(len(self.history) - 1, self.at + 1)
        return self.state()

    def move(self, driver: str, value: float) -> dict:
        """A driver's slider to value (its model unit): the pose of the state."""
        if driver not in self.values:
            raise ModelError("driver", f"unknown driver {driver!r}")
        if not math.isfinite(float(value)):
            raise ModelError(f"drivers.{driver}", f"must be a finite number, got {value!r}")
        self.values[driver] = float(value)
        return self.state()

    def save(self) -> Path:
        """Write the model as edited into its own file (comments kept), after copying the
        previous version to MODEL.bak; ModelError where it cannot travel."""
        from .tables import atomic_write, write_text
        from .yamlio import update_text

        now = self._evaluate()
        if now["error"] is not None:
            raise ModelError(now["error"]["where"] or "model", f"not saved: {now['error']['reason']}")
        text = update_text(self.text, now["model"], self.path.parent)
        # the previous version, renamed into place (a link at MODEL.bak is replaced, not followed)
        atomic_write(self.path.with_name(self.path.name + ".bak"), lambda tmp: shutil.copyfile(self.path, tmp))
        write_text(self.path, text)
        self.text = text
        return self.path

    # ---- what the page shows ---------------------------------------------------------------
    def state(self) -> dict:
        """What the page shows: the summary (travel JSON) and curves of the model as edited and
        the summary as opened, the error of an edit the linkage cannot take ("entry": the
        [kind, name] of the edit that made it, "constraint": the one it names, if any), the
        hard points, joint origins and axes, the rods ({name: {"length": the file's or None,
        "design": the distance of its points}}), the drivers' sliders and the pose."""
        now = self._evaluate()
        error = now["error"] and dict(now["error"], entry=self.history[self.at]["edit"])
        points = {n: p["at"] for n, p in self.data["points"].items()}
        rods = {}
        for n, c in self.data.get("constraints", {}).items():
            if c.get("type") == "rod":
                a, b = (points.get(x) for x in c["between"])
                design = None if a is None or b is None else math.dist(a, b)
                rods[n] = {"length": c.get("length"), "design": design}
        out = {"summary": now["summary"], "opened": self.opened["summary"], "error": error,
               "curves": now["curves"], "view": now["view"] or self.opened["view"], "driver": self.driver,
               "can_undo": self.at > 0, "can_redo": self.at < len(self.history) - 1,
               "points": points,
               "joints": {b: {k: body["joint"][k] for k in ("origin", "axis") if k in body["joint"]}
                          for b, body in self.data["bodies"].items()},
               "rods": rods, "drivers": {}, "pose": None}
        model = now["model"] or self.opened["model"]
        ends = (now["summary"] or self.opened["summary"])["ends"]
        for d, dr in model.drivers.items():
            if d == self.driver:
                lo, hi = ends["negative"]["value"], ends["positive"]["value"]
            else:                         # another driver: the values its motion takes, or a default reach
                lo, hi = (float(np.ravel(v)[0]) for v in dr.motion.ranges(np.asarray(dr.motion.span(), dtype=float)))
                if not hi > lo:
                    half = SLIDER_LENGTH * model.size()
                    if model.driver_is_angle(d):
                        half = math.radians(SLIDER_ANGLE) if model.units.angle == "rad" else SLIDER_ANGLE
                    lo, hi = lo - half, hi + half
            out["drivers"][d] = {"value": self.values[d], "min": lo, "max": hi, "unit": model.driver_unit(d)}
        if now["model"] is not None:
            out["pose"] = self._pose(now["kin"])
        return _finite(out)

    def _pose(self, kin) -> dict | None:
        """{"points": {name: xyz}, "bodies": {body: [origin, point ...]}, "rods": {name: [a, b]},
        "frames": {body: R (row by row) + t}} at the drivers' slider values (frames of the bodies
        with CAD solids; None where the linkage does not reach them)."""
        model = kin.model
        try:
            res = kin.at(self.values)
        except (SolveError, AssemblyError):
            return None
        X = {p: res.X[0, i].tolist() for i, p in enumerate(kin.cm.point_names)}
        R, t = kin.cm.frames(res.q * np.where(kin.cm.is_angle, model.angle_scale(), 1.0))[:2]
        bodies, frames = {}, {}
        solid_owners = {s["body"] for s in self.solids["meshes"]}
        for i, b in enumerate(kin.cm.body_names):
            if b in solid_owners:
                frames[b] = R[0, i].ravel().tolist() + t[0, i].tolist()
            origin = getattr(model.bodies[b].joint, "origin", None)
            if origin is None:
                continue
            o = (R[0, i] @ np.asarray(origin, float) + t[0, i]).tolist()
            bodies[b] = [o] + [X[p] for p, pt in model.points.items() if pt.body == b]
        rods = {n: [X[c.between[0]], X[c.between[1]]] for n, c in model.constraints.items() if c.type == "rod"}
        return {"points": X, "bodies": bodies, "rods": rods, "frames": frames}


SLIDER_ANGLE = 30.0
SLIDER_LENGTH = 0.1
"""A slider's reach each way for a driver other than the summary's whose motion stays put:
SLIDER_ANGLE deg, SLIDER_LENGTH x the model's size."""


def _solids(model) -> dict:
    """The model's CAD solids for the 3-D view, tessellated once as the report's view is
    (within its size limits; :func:`aerolink.report._solid_plan`): {"meshes": [{"body", "name",
    "x", "y", "z" (model length, design position), "i", "j", "k"}], "note"}; none without
    geometry, or without the CAD extra (the note says so)."""
    if not model.has_geometry:
        return {"meshes": [], "note": ""}
    from .report import _solid_plan

    try:
        pieces, note = _solid_plan(model, 0)
    except ModelError as e:                   # the CAD extra missing, or a file gone since it was read
        return {"meshes": [], "note": f"the 3-D view leaves out the CAD solids: {e}"}
    meshes = [{"body": owner, "name": name, "x": V[:, 0].tolist(), "y": V[:, 1].tolist(), "z": V[:, 2].tolist(),
               "i": F[:, 0].tolist(), "j": F[:, 1].tolist(), "k": F[:, 2].tolist()} for owner, name, V, F in pieces]
    return {"meshes": meshes, "note": note}


CURVE_SAMPLES = 121
"""Samples of the deflection and gearing curves over the travel (0 among them)."""


def _fitted(model, X) -> dict:
    """The views fitted to the positions X (M, 3) as the report's are (aerolink.report): "scene",
    plotly's 3-D scene layout (ranges, equal scales, a camera from above and across the longer
    horizontal extent), and "plan": the unit vectors "right" and "down" of the screen looking down
    the model's up (its screen's up is -down, as the report's plan view has it)."""
    from .report import _box, _horizontal, _view

    up = np.asarray(model.up, float) / np.linalg.norm(model.up)
    lo, hi = _box(X)
    a, b = _horizontal(up)
    if np.abs(a) @ (hi - lo) > np.abs(b) @ (hi - lo):
        a, b = b, a
    scene: dict = {}
    for key, v in _view(lo, hi, 0.8 * a + 0.45 * b + 0.5 * up, up).items():
        *path, last = key.split(".")[1:]                # "scene.xaxis.range" -> scene["xaxis"]["range"]
        d = scene
        for part in path:
            d = d.setdefault(part, {})
        d[last] = v
    return {"scene": scene, "plan": {"right": np.cross(up, a).tolist(), "down": a.tolist()}}  # the report's plan


def _curves(kin, summary: dict) -> tuple[dict, np.ndarray]:
    """({"input": values, "deflection": {surface: ...}, "gearing": {surface: ...}}, the point
    positions (N, np, 3)) over the travel of the summary's driver (its model unit; deflections in
    the angle unit, gearing per unit of input), with the signs of the travel summary."""
    from .statics import surface_signs

    model = kin.model
    lo, hi = summary["ends"]["negative"]["value"], summary["ends"]["positive"]["value"]
    half = CURVE_SAMPLES // 2 + 1
    values = np.r_[np.linspace(lo, 0.0, half)[:-1], np.linspace(0.0, hi, half)]
    res = kin.sweep(summary["driver"], values)
    signs = surface_signs(kin)
    out = {"input": values.tolist(), "deflection": {}, "gearing": {}}
    for name, s in model.surfaces.items():
        j = kin.cm.coordinates.index(s.body)
        out["deflection"][name] = (signs[name] * res.q[:, j]).tolist()
        out["gearing"][name] = (signs[name] * res.qd[:, j]).tolist()
    return _finite(out), res.X


def app(studio: Studio, token: str, hosts=LOCAL_HOSTS):
    """The Starlette application of a session: the page, plotly.js and the JSON API."""
    try:
        from starlette.applications import Starlette
        from starlette.requests import Request
        from starlette.responses import FileResponse, HTMLResponse, JSONResponse, Response
        from starlette.routing import Route
    except ImportError:
        raise ModelError("studio", f"the studio needs starlette and uvicorn: {INSTALL}") from None
    import plotly

    plotly_js = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"

    def allowed(request: Request) -> bool:
        host = (request.headers.get("host") or "").rsplit(":", 1)[0].strip("[]")
        return host in hosts and secrets.compare_digest(request.query_params.get("token", ""), token)

    def guarded(handler):
        async def endpoint(request: Request):
            if not allowed(request):
                return Response("forbidden", status_code=403)
            try:
                return await handler(request)
            except ModelError as e:
                return JSONResponse({"error": {"where": e.location, "reason": str(e)}}, status_code=400)
        return endpoint

    async def page(request):
        return HTMLResponse(PAGE)

    async def script(request):
        return FileResponse(plotly_js, media_type="text/javascript")

    async def state(request):
        return JSONResponse(studio.state())

    async def solids(request):
        return JSONResponse(studio.solids)

    async def post(request):
        def constant(name):                 # NaN, Infinity: JSON has no such numbers
            raise ValueError(name)

        try:
            body = json.loads(await request.body() or b"{}", parse_constant=constant)
        except ValueError:
            raise ModelError("request", "the body is not JSON (with finite numbers)") from None
        if not isinstance(body, dict):
            raise ModelError("request", "the body must be a JSON object")
        action = request.path_params["action"]
        if action == "edit":
            try:
                args = str(body["kind"]), str(body["name"]), int(body.get("axis", 0)), float(body["value"])
            except (KeyError, TypeError, ValueError, OverflowError):
                raise ModelError("request", "an edit needs kind, name, axis and a number value") from None
            return JSONResponse(studio.edit(*args))
        if action == "move":
            try:
                args = str(body["driver"]), float(body["value"])
            except (KeyError, TypeError, ValueError):
                raise ModelError("request", "a move needs driver and a number value") from None
            return JSONResponse(studio.move(*args))
        if action == "undo":
            return JSONResponse(studio.undo())
        if action == "redo":
            return JSONResponse(studio.redo())
        if action == "save":
            studio.save()
            return JSONResponse(studio.state() | {"saved": str(studio.path)})
        raise ModelError("request", f"unknown action {action!r}")

    return Starlette(routes=[Route("/", guarded(page)), Route("/plotly.min.js", guarded(script)),
                             Route("/api/state", guarded(state)), Route("/api/solids", guarded(solids)),
                             Route("/api/{action}", guarded(post), methods=["POST"])])


def serve(path, port: int = 8050, open_browser: bool = True, host: str = "127.0.0.1",
          allow_remote: bool = False, say=print, driver: str | None = None) -> None:
    """Run the studio of the model file at path (summary of `driver`, see :class:`Studio`)
    until Ctrl-C."""
    try:
        import uvicorn
    except ImportError:
        raise ModelError("studio", f"the studio needs starlette and uvicorn: {INSTALL}") from None
    if host not in LOCAL_HOSTS and not allow_remote:
        raise ModelError("--host", "the studio serves 127.0.0.1 only; another address needs --allow-remote")
    if not (isinstance(port, int) and 0 <= port < 65536):
        raise ModelError("--port", f"must be a port number, got {port!r}")
    studio = Studio(path, driver)
    token = secrets.token_urlsafe(24)
    url = f"http://{'127.0.0.1' if host in LOCAL_HOSTS else host}:{port}/?token={token}"
    if host not in LOCAL_HOSTS:
        say(f"warning: the studio is reachable from other machines at {host}; anyone with the URL can rewrite "
            f"{studio.path.name}")
    say(f"aerolink studio: {url}  (Ctrl-C stops it)")
    if open_browser:
        import webbrowser

        webbrowser.open(url)
    hosts = LOCAL_HOSTS + ((host,) if host not in LOCAL_HOSTS else ())
    config = uvicorn.Config(app(studio, token, hosts), host=host, port=port, log_level="warning")
    uvicorn.Server(config).run()


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>aerolink studio</title><link rel="icon" href="data:,">
<style>
body { font-family: sans-serif; margin: 1em; }
#views, #views2 { display: flex; gap: 1em; } #views > div { width: 48%; height: 420px; }
#views2 > div { width: 48%; height: 300px; }
table { border-collapse: collapse; } td, th { padding: 2px 6px; border-bottom: 1px solid #ddd; }
tr.bad { background: #fdd; } input.num { width: 7em; } .delta { color: #666; font-size: 90%; }
#error { color: #a00; }
</style>
</head>
<body>
<h1>aerolink studio</h1>
<div id="sliders"></div>
<div id="views"><div id="view3d"></div><div id="plan"></div></div>
<div id="views2"><div id="deflection"></div><div id="gearing"></div></div>
<p><button data-testid="undo" id="undo">Undo</button> <button data-testid="redo" id="redo">Redo</button>
<button data-testid="save" id="save">Save</button> <span id="status"></span></p>
<p id="error"></p><p id="note"></p>
<h2>Summary</h2><p id="travelled"></p><div data-testid="summary" id="summary" data-json="null"></div>
<h2>Hard points and rods</h2><table id="points"><thead><tr><th>entry</th><th>x</th><th>y</th><th>z</th><th></th></tr></thead>
<tbody></tbody></table>
<script>
"use strict";
const token = new URLSearchParams(location.search).get("token");
const api = (what, body) => fetch(what + "?token=" + encodeURIComponent(token),
  body === undefined ? {} : {method: "POST", headers: {"Content-Type": "application/json"},
                             body: JSON.stringify(body)}).then(r => r.json());
function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
const esc = s => String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");   // for plotly's labels
let built = false, solids = {meshes: [], note: ""};
function row(kind, name, label, values, error, placeholder) {
  // one hard point, joint origin or axis (x, y, z), or a rod's length; red with the reason
  // where the last edit, or the constraint the error names, is this entry
  const tr = el("tr"); tr.appendChild(el("td", {}, label));
  const bad = error && ((error.entry && error.entry[0] === kind && error.entry[1] === name)
                        || (kind === "length" && error.where === name));
  if (bad) tr.className = "bad";
  values.forEach((v, i) => {
    const td = el("td");
    const testid = kind === "length" ? `length-${name}` : `${kind}-${name}-${"xyz"[i]}`;
    const input = el("input", {"class": "num", "type": "number", "step": "any", "data-testid": testid});
    if (v !== null && v !== undefined) input.value = v;
    if (placeholder) input.placeholder = placeholder;
    input.addEventListener("change", () => {
      const x = parseFloat(input.value);
      if (Number.isFinite(x)) api("api/edit", {kind: kind, name: name, axis: i, value: x}).then(render);
    });
    td.appendChild(input); tr.appendChild(td);
  });
  for (let i = values.length; i < 3; i++) tr.appendChild(el("td"));
  tr.appendChild(el("td", {"class": "reason"}, bad ? error.reason : ""));
  return tr;
}
const shown = v => typeof v === "number" ? Number(v).toPrecision(6) : (v === null ? "-" : String(v));
function line(t, label, v, o) {
  // a number of the summary, and beside it its change since the file was opened
  const tr = el("tr"); tr.appendChild(el("td", {}, label)); tr.appendChild(el("td", {}, shown(v)));
  const d = typeof v === "number" && typeof o === "number" ? v - o : null;
  tr.appendChild(el("td", {"class": "delta"}, d === null ? "" : "(" + (d >= 0 ? "+" : "") + d.toPrecision(3) + ")"));
  t.appendChild(tr);
}
function summaryView(s, opened) {
  const box = document.getElementById("summary");
  box.replaceChildren();
  box.setAttribute("data-json", JSON.stringify(s));
  if (!s) return;
  const t = el("table"), o = opened || {};
  for (const side of ["negative", "positive"]) {
    const e = s.ends[side];
    line(t, `${s.driver} ${side} end (${s.unit}; ${e.stop})`, e.value, o.ends ? o.ends[side].value : null);
  }
  for (const section of ["surfaces", "rods", "cables"]) {
    for (const [name, r] of Object.entries(s[section] || {})) {
      const before = (o[section] || {})[name] || {};
      for (const [key, v] of Object.entries(r)) if (typeof v === "number" || v === null) line(t, `${name} ${key}`, v, before[key]);
    }
  }
  box.appendChild(t);
  for (const w of s.warnings || []) box.appendChild(el("p", {}, "warning: " + w));
}
function solidTraces(frames) {
  // the CAD solids at the pose: R v + t of their body (the ground's stay put)
  return solids.meshes.map(m => {
    const f = frames[m.body] || [1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0];
    const x = [], y = [], z = [];
    for (let n = 0; n < m.x.length; n++) {
      const a = m.x[n], b = m.y[n], c = m.z[n];
      x.push(f[0] * a + f[1] * b + f[2] * c + f[9]);
      y.push(f[3] * a + f[4] * b + f[5] * c + f[10]);
      z.push(f[6] * a + f[7] * b + f[8] * c + f[11]);
    }
    return {type: "mesh3d", x: x, y: y, z: z, i: m.i, j: m.j, k: m.k, name: esc(m.body + " " + m.name),
            body: m.body, opacity: 0.5, flatshading: true, hoverinfo: "name"};
  });
}
const palette = ["#636efa", "#EF553B", "#00cc96", "#ab63fa", "#FFA15A", "#19d3f3", "#FF6692", "#B6E880",
                 "#FF97FF", "#FECB52"];                                     // plotly's own colours
function views(pose, view) {
  if (!pose) return;
  const traces = [], colour = {};
  Object.keys(pose.bodies).forEach((b, n) => { colour[b] = palette[n % palette.length]; });
  for (const [b, pts] of Object.entries(pose.bodies)) {
    const xs = [], ys = [], zs = [];
    pts.slice(1).forEach(p => { xs.push(pts[0][0], p[0], null); ys.push(pts[0][1], p[1], null); zs.push(pts[0][2], p[2], null); });
    traces.push({type: "scatter3d", mode: "lines+markers", name: esc(b), x: xs, y: ys, z: zs,
                 line: {color: colour[b], width: 4}, marker: {color: colour[b], size: 3}});
  }
  for (const [r, ab] of Object.entries(pose.rods)) {
    traces.push({type: "scatter3d", mode: "lines", name: esc(r), x: [ab[0][0], ab[1][0]], y: [ab[0][1], ab[1][1]],
                 z: [ab[0][2], ab[1][2]], line: {dash: "dash", color: "#444"}});
  }
  const meshes = solidTraces(pose.frames).map(t => Object.assign(t, {color: colour[t.body] || "gray"}));
  Plotly.react("view3d", traces.concat(meshes), {margin: {l: 0, r: 0, t: 20, b: 0}, scene: view.scene,
                                                 showlegend: false, uirevision: "keep"});
  // the plan view: looking down the model's up, the longer horizontal extent across
  const r = view.plan.right, d = view.plan.down;
  const on = (t, u) => t.x.map((_, n) => t.x[n] === null ? null : u[0] * t.x[n] + u[1] * t.y[n] + u[2] * t.z[n]);
  const plan = traces.map(t => Object.assign({type: "scatter", mode: t.mode, name: t.name, x: on(t, r),
                                               y: on(t, d).map(v => v === null ? null : -v), line: t.line},
                                              t.marker ? {marker: t.marker} : {}));
  Plotly.react("plan", plan, {margin: {t: 20}, yaxis: {scaleanchor: "x"}, showlegend: false, uirevision: "keep",
                              title: {text: "plan view"}});
}
function curves(c) {
  if (!c) return;
  for (const [div, key, label] of [["deflection", "deflection", "deflection"], ["gearing", "gearing", "gearing"]]) {
    const traces = Object.entries(c[key]).map(([s, ys]) => ({type: "scatter", mode: "lines", name: esc(s),
                                                               x: c.input, y: ys}));
    Plotly.react(div, traces, {margin: {t: 30}, title: {text: label + " against input"},
                               xaxis: {title: {text: "input"}}});
  }
}
function render(st) {
  if (st.error && st.summary === undefined) { document.getElementById("error").textContent = st.error.reason; return; }
  document.getElementById("error").textContent = st.error ? "cannot assemble: " + st.error.reason : "";
  if (!built) {
    const sl = document.getElementById("sliders");
    for (const [d, v] of Object.entries(st.drivers)) {
      const lab = el("label", {}, `${d} (${v.unit}) `);
      const input = el("input", {"type": "range", "min": v.min, "max": v.max, "step": "any", "data-testid": `driver-${d}`});
      input.value = v.value;
      input.addEventListener("input", () => api("api/move", {driver: d, value: parseFloat(input.value)}).then(render));
      lab.appendChild(input); sl.appendChild(lab);
    }
    built = true;
    const others = Object.keys(st.drivers).filter(d => d !== st.driver);
    document.getElementById("travelled").textContent = `the travel of ${st.driver}` +
      (others.length ? `, with ${others.join(", ")} at their t = 0 values (the sliders move the views only)` : "");
  }
  const body = document.querySelector("#points tbody");
  body.replaceChildren();
  for (const [n, xyz] of Object.entries(st.points)) body.appendChild(row("point", n, n, xyz, st.error));
  for (const [b, j] of Object.entries(st.joints)) {
    if (j.origin) body.appendChild(row("origin", b, `${b} origin`, j.origin, st.error));
    if (j.axis) body.appendChild(row("axis", b, `${b} axis (vector)`, j.axis, st.error));
  }
  for (const [r, v] of Object.entries(st.rods)) {
    // a rod without a length in the file has the design distance of its points (the placeholder)
    body.appendChild(row("length", r, `rod ${r} length${v.length === null ? " (design)" : ""}`, [v.length], st.error,
                         v.design === null ? "" : Number(v.design).toPrecision(7)));
  }
  document.getElementById("undo").disabled = !st.can_undo;
  document.getElementById("redo").disabled = !st.can_redo;
  summaryView(st.summary, st.opened);
  views(st.pose, st.view);
  curves(st.curves);
}
document.getElementById("undo").onclick = () => api("api/undo", {}).then(render);
document.getElementById("redo").onclick = () => api("api/redo", {}).then(render);
document.getElementById("save").onclick = () => api("api/save", {}).then(st => {
  document.getElementById("status").textContent = st.saved ? "saved" : (st.error ? st.error.reason : "");
  if (st.points) render(st);
});
const plotlyScript = el("script", {"src": "plotly.min.js?token=" + encodeURIComponent(token)});
plotlyScript.onload = () => api("api/solids").then(s => {            // (every request carries the token)
  solids = s;
  document.getElementById("note").textContent = s.note;
  return api("api/state").then(render);
});
document.head.appendChild(plotlyScript);
</script></body></html>
"""
