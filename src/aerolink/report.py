"""Self-contained HTML reports: the model report (summary, structure, plots, 3-D
animation, equations; :func:`report_html`) and a study's (:func:`study_html`).

One file that opens in a browser with no network: plotly's JavaScript is
embedded once, the equations are MathML (rendered natively by browsers).
Sections that cannot be computed (a linkage that toggles inside the
simulated time, a model without surfaces) say so instead of failing.  Every
text that comes from a file (names, titles) is escaped, in the page and in the
plots.  Axis titles give the quantity and its unit.  The 3-D view has a menu of
views (the whole linkage, a plan view down the model's ``up``, a close-up of
each loop), each with its axis ranges fitted to the whole motion at equal
scales and its camera fitted to them; it draws the model's shapes and the bodies'
CAD solids (:mod:`aerolink.cad`, tessellated) moving with their bodies, within a
budget of vertices (coarser, or fewer, beyond it, with a note saying so).
"""
from __future__ import annotations

import html
import math

import numpy as np

from .constraints import bodies as closure_bodies, points as closure_points
from .errors import ModelError, SolveError
from .kinematics import Kinematics
from .plotting import coincident, quantity_labels
from .shapes import mesh, vertex_count

MAX_FRAMES = 120
"""The 3-D animation shows at most this many samples of the simulation."""

SHAPE_SEGMENTS = (24, 16, 12, 8, 6, 4, 3)
"""Segments around a cylinder or an ellipsoid's equator in the 3-D view
(:func:`aerolink.shapes.mesh`'s n), the finest that keeps the shapes within
MAX_SHAPE_VERTICES and MAX_SHAPE_FRAME_VERTICES."""

MAX_SHAPE_VERTICES = 20_000
"""The 3-D view draws at most this many shape vertices (all shapes, one position)."""

MAX_SHAPE_FRAME_VERTICES = 200_000
"""...and at most this many positions of moving shapes' vertices over the animation
(its frames and the first picture): float32, about 16 bytes of the page each."""

SOLID_DEFLECTIONS = (2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1)
"""Chordal deflections of the CAD solids' meshes in the 3-D view, relative to the model's
size: the finest whose vertices fit the same budgets as the shapes' (a budget of their own)."""

MAX_SAMPLES = 10_001
"""The report simulates at most this many samples (t_end / dt + 1): every sample is
a point of each motion plot in the page."""


def _table(rows: list[dict], columns: list[str] | None = None) -> str:
    if not rows:
        return "<p><em>none</em></p>"
    columns = columns or list(rows[0])
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(c)))}</td>" for c in columns) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in v)
    return "" if v is None else str(v)


def _figure_html(fig, div_id: str) -> str:
    """A plotly div; an animation waits for its Play button (plotly.py would start it)."""
    return fig.to_html(full_html=False, include_plotlyjs=False, div_id=div_id, config={"responsive": True},
                       auto_play=False)


def _t(text) -> str:
    """Text for a plotly title, legend or label: escaped, since plotly.js reads its
    text as a subset of HTML, and names come from the model or study file."""
    return html.escape(str(text), quote=False)


DASHES = ("solid", "dash", "dot", "dashdot", "longdash")
"""Line dashes cycled with the colours (plotly names)."""


def _style(i: int) -> dict:
    """Colour and dash of the i-th curve of a plot: both cycle, so that curves lying on
    top of each other stay visible."""
    import plotly.colors

    palette = plotly.colors.qualitative.Plotly
    return dict(color=palette[i % len(palette)], dash=DASHES[i % len(DASHES)])


def _legend(name: str, same: dict) -> str:
    return _t(name + (f" (same as {same[name]})" if name in same else ""))


def _lines(x, series: dict, title: str, xlabel: str, ylabel: str):
    import plotly.graph_objects as go

    fig = go.Figure()
    same = coincident(series)
    for i, (name, y) in enumerate(series.items()):
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines", name=_legend(name, same), line=_style(i)))
    fig.update_layout(title=_t(title), xaxis_title=_t(xlabel), yaxis_title=_t(ylabel), height=420,
                      margin=dict(t=50, b=40))
    return fig


def _kinds(is_angle) -> list[tuple[bool, list[int]]]:
    """(is_angle, coordinate indices) for the angles, then the lengths, those present."""
    return [(k, [j for j, a in enumerate(is_angle) if bool(a) == k]) for k in (True, False)
            if any(bool(a) == k for a in is_angle)]


def _coordinates_figure(res, model, title: str, xlabel: str, derivatives: bool = True):
    """Coordinates (and their first and second derivatives) against time or input: a
    column for the angles and one for the lengths, axis titles with units."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    kinds = _kinds(res.is_angle)
    rows = 3 if derivatives else 1
    fig = make_subplots(rows=rows, cols=len(kinds), shared_xaxes=True, vertical_spacing=0.05,
                        horizontal_spacing=0.08)
    units = model.units.model_dump()
    dunit = model.driver_unit(res.driver) if res.driver else None
    for col, (kind, cols) in enumerate(kinds, start=1):
        labels = quantity_labels(kind, units, res.variable, res.driver, dunit)
        same = coincident({res.coordinates[j]: res.q[:, j] for j in cols})
        for i, j in enumerate(cols):
            name = res.coordinates[j]
            for row, arr in enumerate((res.q, res.qd, res.qdd)[:rows], start=1):
                fig.add_trace(go.Scatter(x=res.values, y=arr[:, j], mode="lines", name=_legend(name, same),
                                         line=_style(j), legendgroup=_t(name), showlegend=row == 1),
                              row=row, col=col)
        for row in range(1, rows + 1):
            fig.update_yaxes(title_text=_t(labels[row - 1]), row=row, col=col)
        fig.update_xaxes(title_text=_t(xlabel), row=rows, col=col)
    fig.update_layout(height=800 if derivatives else 420, title=_t(title), margin=dict(t=60, b=40))
    return fig


def _loads_figure(ld, model, driver: str):
    """Driver efforts, rod forces and cable tensions against the input, on axes of their own:
    a coordinate driver's effort is a torque (force x length) or a force, a rod's a force."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    u = model.units
    torque, force = f"{u.force}*{u.length}", u.force
    groups = {}
    for name in ld.effort:
        unit = torque if model.driver_is_angle(name) else force
        groups.setdefault(unit, []).append(name)
    cables = ld.cables.tension if ld.cables is not None else {}
    rows = len(groups) + bool(ld.force) + bool(cables)
    fig = make_subplots(rows=rows, cols=1, shared_xaxes=True, vertical_spacing=0.08)
    i = 0
    for row, (unit, names) in enumerate(groups.items(), start=1):
        for name in names:
            fig.add_trace(go.Scatter(x=ld.kinematics.values, y=ld.effort[name], mode="lines",
                                     name=_t(f"effort {name}"), line=_style(i)), row=row, col=1)
            i += 1
        what = "driver torque" if unit == torque else "driver force"
        fig.update_yaxes(title_text=_t(f"{what} [{unit}]"), row=row, col=1)
    if ld.force:
        same = coincident({f"force {k}": v for k, v in ld.force.items()})
        for name, v in ld.force.items():
            fig.add_trace(go.Scatter(x=ld.kinematics.values, y=v, mode="lines", name=_legend(f"force {name}", same),
                                     line=_style(i)), row=rows - bool(cables), col=1)
            i += 1
        fig.update_yaxes(title_text=_t(f"rod force, tension + [{force}]"), row=rows - bool(cables), col=1)
    if cables:
        same = coincident({f"tension {k}": v for k, v in cables.items()})
        for name, v in cables.items():
            fig.add_trace(go.Scatter(x=ld.kinematics.values, y=v, mode="lines", name=_legend(f"tension {name}", same),
                                     line=_style(i)), row=rows, col=1)
            i += 1
        fig.update_yaxes(title_text=_t(f"cable tension [{force}]"), row=rows, col=1)
    fig.update_xaxes(title_text=_t(f"{driver} [{model.driver_unit(driver)}]"), row=rows, col=1)
    fig.update_layout(title="Driver effort, rod forces (tension positive) and cable tensions" if cables else
                      "Driver effort and rod forces (tension positive)", height=300 * rows + 100,
                      margin=dict(t=60, b=40))
    return fig


SCENE_ASPECT = 1.6
"""Width over height assumed for the 3-D scene when fitting the camera (the report's
page is at most 1200 px wide; the scene is 650 px high).  A narrower window cuts
the sides of the fitted views."""

FOVY = math.pi / 4
"""plotly.js's vertical field of view in its perspective 3-D scenes."""


def _eye(half, direction, up, margin: float = 0.75) -> np.ndarray:
    """The camera eye (scene units, looking at the box centre along -direction) at
    which every corner of a box of half sizes `half` about the origin lies within
    `margin` of the viewport: for a corner c, its depth is r - c.d and its offsets
    are c.right and c.up', so r >= c.d + |c.right| / (m tan(fov/2) aspect) and
    r >= c.d + |c.up'| / (m tan(fov/2))."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    right = np.cross(-d, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, -d)
    corners = np.array(np.meshgrid(*[(-h, h) for h in half], indexing="ij")).reshape(3, -1).T
    k = margin * math.tan(FOVY / 2)
    r = corners @ d + np.maximum(np.abs(corners @ right) / (k * SCENE_ASPECT), np.abs(corners @ true_up) / k)
    return float(r.max()) * d


def _view(lo, hi, direction, up) -> dict:
    """plotly relayout of a view: axis ranges lo..hi (model length), equal scales on
    the three axes (aspect ratio proportional to the ranges), the camera fitted."""
    span = hi - lo
    ratio = span / span.max()
    eye = _eye(ratio / 2, direction, up)                # plotly's scene box spans +-aspectratio/2
    v = {f"scene.{a}axis.range": [float(lo[i]), float(hi[i])] for i, a in enumerate("xyz")}
    v["scene.aspectratio"] = dict(zip("xyz", map(float, ratio)))
    v["scene.camera"] = dict(eye=dict(zip("xyz", map(float, eye))), center=dict(x=0, y=0, z=0),
                             up=dict(zip("xyz", map(float, up))))
    return v


def _box(points, pad: float = 0.05):
    """Axis ranges that hold every point ((M, 3) array), padded by `pad` of the largest
    extent on each side; an axis along which nothing moves gets 5% of that extent."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    size = max(float((hi - lo).max()), 1e-9)
    mid, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 0.025 * size) + pad * size
    return mid - half, mid + half


def _horizontal(up) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors normal to `up`, from the global axes least along it."""
    up = np.asarray(up, float) / np.linalg.norm(up)
    e = np.eye(3)[int(np.argmin(np.abs(up)))]
    a = e - (e @ up) * up
    a /= np.linalg.norm(a)
    return a, np.cross(up, a)


def loop_bodies(model) -> dict:
    """{closure constraint: bodies of its loop}: the bodies of its two points and
    those between them in the tree (up to their first common ancestor, the ground
    left out).  Each closure constraint closes one loop of the tree."""
    def chain(b):
        out = [b]
        while b != model.ground:
            b = model.bodies[b].joint.parent
            out.append(b)
        return out

    out = {}
    for name, c in model.constraints.items():
        a, b = (chain(x) for x in closure_bodies(model, c))
        common = next(x for x in a if x in b)
        body = a[:a.index(common) + 1] + b[:b.index(common)]
        out[name] = tuple(x for x in dict.fromkeys(body) if x != model.ground)
    return out


def _short(name: str, most: int = 40) -> str:
    """A name cut to `most` characters, for text repeated at every vertex of a mesh."""
    return name if len(name) <= most else name[:most - 1] + "\u2026"


def _frame_samples(samples: int) -> np.ndarray:
    """The samples the 3-D animation shows: every one, or evenly strided to at most MAX_FRAMES."""
    return np.arange(0, samples, max(1, math.ceil(samples / MAX_FRAMES)))


def _shape_plan(model, frames: int) -> tuple[int, tuple[str, ...], str]:
    """How the 3-D view draws the model's shapes over `frames` animation frames:
    (segments n, names of the shapes drawn, a note for the page or "").

    The finest n of SHAPE_SEGMENTS whose vertices fit MAX_SHAPE_VERTICES, and whose
    moving vertices over the frames and the first picture fit MAX_SHAPE_FRAME_VERTICES;
    where even the coarsest does not, the shapes that fit, in file order."""
    shapes = model.shapes
    if not shapes:
        return SHAPE_SEGMENTS[0], (), ""

    def cost(s, n):
        v = vertex_count(s, n)
        return v, v * (frames + 1) if s.body != model.ground else 0

    for n in SHAPE_SEGMENTS:
        total = [sum(x) for x in zip(*(cost(s, n) for s in shapes.values()))]
        if total[0] <= MAX_SHAPE_VERTICES and total[1] <= MAX_SHAPE_FRAME_VERTICES:
            note = "" if n == SHAPE_SEGMENTS[0] else (
                f"The 3-D view draws the shapes coarser than usual ({n} segments around, not {SHAPE_SEGMENTS[0]}) "
                f"to keep the page small: at most {MAX_SHAPE_VERTICES} vertices, and {MAX_SHAPE_FRAME_VERTICES} "
                "positions of moving vertices over the animation.")
            return n, tuple(shapes), note
    drawn, used = [], [0, 0]
    for name, s in shapes.items():
        v, a = cost(s, n)
        if used[0] + v <= MAX_SHAPE_VERTICES and used[1] + a <= MAX_SHAPE_FRAME_VERTICES:
            drawn.append(name)
            used = [used[0] + v, used[1] + a]
    left = [x for x in shapes if x not in drawn]
    note = (f"The 3-D view leaves out {len(left)} of the {len(shapes)} shapes ({', '.join(left[:5])}"
            f"{', ...' if len(left) > 5 else ''}) and draws the others with {n} segments around, to keep the page "
            f"small: at most {MAX_SHAPE_VERTICES} vertices, and {MAX_SHAPE_FRAME_VERTICES} positions of moving "
            "vertices over the animation.")
    return n, tuple(drawn), note


def _solid_plan(model, frames: int) -> tuple[list, str]:
    """How the 3-D view draws the bodies' CAD solids (:mod:`aerolink.cad`): ([(owner, solid
    name, vertices (model length), faces)], a note for the page or ""), at the finest of
    SOLID_DEFLECTIONS within MAX_SHAPE_VERTICES and MAX_SHAPE_FRAME_VERTICES; none where even
    the coarsest does not fit."""
    from .cad import geometries, mm_per_length, solids_of, tessellate

    owners = geometries(model)
    if not owners:
        return [], ""
    mm = mm_per_length(model)
    solids = [(owner, s) for owner, g, where in owners for s in solids_of(g, where)]
    for k, rel in enumerate(SOLID_DEFLECTIONS):
        pieces = [(owner, s.name or f"#{s.index}", *tessellate([s.shape], rel * model.size() * mm)) for owner, s in solids]
        v = sum(len(p[2]) for p in pieces)
        moving = sum(len(p[2]) for p in pieces if p[0] != model.ground) * (frames + 1)
        if v <= MAX_SHAPE_VERTICES and moving <= MAX_SHAPE_FRAME_VERTICES:
            note = "" if k == 0 else (
                f"The 3-D view draws the CAD solids coarser than usual (chordal deflection {rel:g} of the model's "
                f"size, not {SOLID_DEFLECTIONS[0]:g}) to keep the page small: at most {MAX_SHAPE_VERTICES} "
                f"vertices, and {MAX_SHAPE_FRAME_VERTICES} positions of moving vertices over the animation.")
            return [(o, n, V / mm, F) for o, n, V, F in pieces], note
    return [], (f"The 3-D view leaves out the CAD solids: even at a chordal deflection of {SOLID_DEFLECTIONS[-1]:g} "
                f"of the model's size they take more than {MAX_SHAPE_VERTICES} vertices, or "
                f"{MAX_SHAPE_FRAME_VERTICES} positions of moving vertices over the animation.")


def _linkage_figure(kin: Kinematics, res, solids: list | None = None):
    """The linkage over the simulated motion: bodies as lines from joint origin to each point,
    rods, joint axes, ground points, and the model's shapes (a surface for each body's,
    moving with it; see :func:`_shape_plan`); a play button and a slider; a menu of views: the
    whole linkage (shapes included), a plan view (looking down the model's `up`) and a
    close-up of each loop, each with ranges fitted to the extent over every sample of the motion.
    solids: the CAD solids' meshes (:func:`_solid_plan`; default: meshed here)."""
    import plotly.colors
    import plotly.graph_objects as go

    cm, model = kin.cm, kin.model
    Q = res.q * np.where(cm.is_angle, model.angle_scale(), 1.0)
    R, t, S = cm.frames(Q)
    origins = np.einsum("Nbij,bj->Nbi", R[:, cm.body_parent], cm.joint_origin) + t[:, cm.body_parent]
    idx = _frame_samples(len(res))
    X = res.X
    axis_len = 0.05 * cm.size
    body_index = {n: i for i, n in enumerate(cm.body_names)}

    # shapes: one mesh per body (its shapes' triangles together, each vertex named by its
    # shape for the hover), its vertices at every frame: R x + t of the body; the ground's stay put
    n_seg, drawn, _ = _shape_plan(model, len(idx))
    palette = plotly.colors.qualitative.Plotly           # the body lines' colours, in the same order
    colour = {name: palette[i % len(palette)] for i, name in
              enumerate(x for x, v in zip(cm.body_names, cm.virtual) if not v)}
    shapes = model.shapes
    groups: dict[str, list] = {}
    for name in drawn:
        groups.setdefault(shapes[name].body, []).append((name, *mesh(shapes[name], n_seg)))
    if solids is None:
        solids = _solid_plan(model, len(idx))[0]
    for owner, name, V, F in solids:            # the CAD solids, with the shapes
        groups.setdefault(owner, []).append((name, V, F))
    moving, still = [], []
    for body, pieces in groups.items():
        v = np.concatenate([p[1] for p in pieces])
        offsets = np.cumsum([0] + [len(p[1]) for p in pieces])
        f = np.concatenate([p[2] + o for p, o in zip(pieces, offsets)])
        text = [_t(_short(p[0])) for p in pieces for _ in range(len(p[1]))]
        if body == model.ground:
            still.append((body, v[None], f, text))
        else:
            b = body_index[body]
            moving.append((body, np.einsum("Nij,vj->Nvi", R[idx, b], v) + t[idx, b][:, None], f, text))

    def mesh_trace(entry, k, first: bool):
        body, xyz, f, text = entry
        x, y, z = xyz[k].T.astype(np.float32)         # 7 digits are plenty for a picture, at half the bytes
        if not first:
            return go.Mesh3d(x=x, y=y, z=z)           # a frame changes the vertices only
        return go.Mesh3d(x=x, y=y, z=z, i=f[:, 0], j=f[:, 1], k=f[:, 2], name=_t(body), text=text,
                         hoverinfo="text+name", color=colour.get(body, "gray"), opacity=0.5, flatshading=True,
                         legendgroup="shapes", legendgrouptitle=dict(text="shapes"), showlegend=True)

    def traces(k):
        """The traces of sample k of the simulation."""
        out = []
        for b, name in enumerate(cm.body_names):
            if cm.virtual[b]:                # a joint's intermediate frame: its screw axis only
                continue
            pts = np.flatnonzero(cm.point_body == b)
            xyz = [origins[k, b]]
            for p in pts:
                xyz += [X[k, p], origins[k, b]]
            xyz = np.array(xyz)
            out.append(go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines+markers", name=_t(name),
                                    line=dict(width=6), marker=dict(size=3)))
        seg = []
        for p, q in cm.rod_points:
            seg += [X[k, p], X[k, q], [np.nan] * 3]
        for p, q in cm.sph_points:
            seg += [X[k, p], X[k, q], [np.nan] * 3]
        seg = np.array(seg).reshape(-1, 3)
        out.append(go.Scatter3d(x=seg[:, 0], y=seg[:, 1], z=seg[:, 2], mode="lines", name="rods",
                                line=dict(width=3, color="black")))
        ax = []
        for b in range(len(cm.body_names)):
            j = cm.body_coord[b]
            if j < 0:
                continue
            u = S[k, j, :3] if cm.is_angle[j] else S[k, j, 3:]
            ax += [origins[k, b] - axis_len * u, origins[k, b] + axis_len * u, [np.nan] * 3]
        ax = np.array(ax).reshape(-1, 3)
        out.append(go.Scatter3d(x=ax[:, 0], y=ax[:, 1], z=ax[:, 2], mode="lines", name="joint axes",
                                line=dict(width=2, color="gray", dash="dash")))
        g = X[k, cm.point_body < 0]
        out.append(go.Scatter3d(x=g[:, 0], y=g[:, 1], z=g[:, 2], mode="markers", name="ground points",
                                marker=dict(size=5, color="red", symbol="square")))
        return out

    up = np.asarray(model.up, float) / np.linalg.norm(model.up)
    everything = np.concatenate([X.reshape(-1, 3), origins.reshape(-1, 3)]
                                + [e[1].reshape(-1, 3) for e in moving + still])
    lo, hi = _box(everything)
    a, b = _horizontal(up)
    if np.abs(a) @ (hi - lo) > np.abs(b) @ (hi - lo):
        a, b = b, a                                     # b: the longer horizontal extent, across the screen
    direction = 0.8 * a + 0.45 * b + 0.5 * up          # from above and mostly across the longer extent
    views = [("whole linkage", _view(lo, hi, direction, up)), ("plan view", _view(lo, hi, up, -a))]
    point_index = {n: i for i, n in enumerate(cm.point_names)}
    for loop, bodies in loop_bodies(model).items():
        ib = [body_index[x] for x in bodies]
        ip = sorted({point_index[p] for p in closure_points(model.constraints[loop])}
                    | set(np.flatnonzero(np.isin(cm.point_body, ib)).tolist()))
        pts = np.concatenate([X[:, ip].reshape(-1, 3), origins[:, ib].reshape(-1, 3)])
        views.append((f"loop {loop}", _view(*_box(pts, 0.1), direction, up)))

    # a frame restyles only the moving traces (plotly merges a frame's data into the trace
    # it names), so the ground's shapes and every mesh's triangles are written once
    first = traces(idx[0]) + [mesh_trace(e, 0, True) for e in moving]
    changing = list(range(len(first)))
    frames = [go.Frame(data=traces(i) + [mesh_trace(e, k, False) for e in moving], traces=changing, name=str(k))
              for k, i in enumerate(idx)]
    fig = go.Figure(data=first + [mesh_trace(e, 0, True) for e in still], frames=frames)
    steps = [dict(method="animate", label=f"{res.values[i]:.3g}",
                  args=[[str(k)], dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))])
             for k, i in enumerate(idx)]
    L = _t(model.units.length)
    fig.update_layout(
        title="The linkage in motion", height=650, margin=dict(t=90, b=10, l=0, r=0),
        legend=dict(orientation="h", x=0, y=1.0, yanchor="bottom"),
        scene=dict(xaxis=dict(title=f"X [{L}]"), yaxis=dict(title=f"Y [{L}]"), zaxis=dict(title=f"Z [{L}]"),
                   aspectmode="manual"),
        updatemenus=[dict(type="buttons", showactive=False, x=0.05, y=0.05, xanchor="left", yanchor="bottom",
                          buttons=[dict(label="Play", method="animate",
                                        args=[None, dict(frame=dict(duration=60, redraw=True), fromcurrent=True,
                                                         transition=dict(duration=0))]),
                                   dict(label="Pause", method="animate",
                                        args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False))])]),
                     dict(type="dropdown", x=1.0, y=1.0, xanchor="right", yanchor="bottom", showactive=True,
                          buttons=[dict(label=_t(label), method="relayout", args=[v]) for label, v in views])],
        sliders=[dict(active=0, steps=steps, currentvalue=dict(prefix="t = ", suffix=" s"), x=0.15, len=0.8)])
    fig.update_layout(views[0][1])
    return fig


STYLE = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}.error{color:#a00}math{margin:0.4em 0}"
         "pre{white-space:pre-wrap}")


def _page(title: str, parts: list[str]) -> str:
    """A self-contained page: plotly.js embedded once, no network."""
    import plotly.offline

    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + html.escape(title)
            + f"</title><style>{STYLE}</style><script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script>"
            "</head><body>" + "\n".join(parts) + "</body></html>")


def _samples(t_end: float, dt: float) -> np.ndarray:
    """The report's simulation times, 0 to t_end every dt, refused (ModelError) beyond
    MAX_SAMPLES before anything is allocated."""
    if not (math.isfinite(t_end) and t_end > 0 and math.isfinite(dt) and 0 < dt <= t_end):
        raise ModelError("--t-end/--dt", f"need 0 < dt <= t_end, got t_end = {t_end:g}, dt = {dt:g}")
    steps = t_end / dt
    if not math.isfinite(steps) or math.floor(steps + 1e-9) + 1 > MAX_SAMPLES:
        raise ModelError("--t-end/--dt", f"t_end / dt = {steps:.4g} steps; the report simulates at most "
                         f"{MAX_SAMPLES - 1} steps (raise dt or shorten t_end)")
    return np.arange(math.floor(steps + 1e-9) + 1) * dt


def report_html(model, t_end: float = 2.0, dt: float = 0.02, study=None) -> str:
    """The model report as one HTML string (see the module docstring).

    t_end, dt : s; the simulation takes t_end / dt + 1 samples, at most MAX_SAMPLES
        (10 001: more raises ModelError before anything is computed); the 3-D
        animation shows at most MAX_FRAMES of them.
    study : a StudyResult to add as a section (histograms, tornado charts)

    Every text from the model (or study) is escaped.
    """
    from .equations import equations
    from .statics import loads, surface_signs
    from .travel import transmission_angles, travel

    times = _samples(t_end, dt)
    kin = Kinematics(model)
    st = kin.structure
    parts, figs = [], []
    u = model.units
    e = html.escape
    parts.append(f"<h1>{e(model.name or 'aerolink model')}</h1>")
    parts.append(f"<p>Units: {e(u.length)}, {e(u.angle)}, {e(u.force)}; {len(model.bodies)} moving bodies, "
                 f"{len(model.points)} points, {len(model.constraints)} constraints, {len(model.drivers)} drivers; "
                 f"solved by {e(kin.method)}.</p>")
    parts.append("<h2>Structure</h2>" + _table(st.table, ["i", "j", "body_i", "body_j", "type", "location", "equations"]))
    parts.append(f"<p>Sum of equations {st.constraint_count}; Grubler-Kutzbach M = 6 ({st.bodies} - 1) - "
                 f"{st.constraint_count} = <b>{st.gruebler}</b>; true mobility n - rank = {st.coordinates} - {st.rank} = "
                 f"<b>{st.mobility}</b>; redundant equations: "
                 f"{e(', '.join(r['equation'] for r in st.redundant) or 'none')}; "
                 f"degrees of freedom with the drivers: {st.dof_with_drivers}.</p>")
    if st.blocks:
        parts.append("<p>Solving order: " + e("; ".join(
            f"[{', '.join(b['equations'])}] -> [{', '.join(b['unknowns'])}]" for b in st.blocks)) + "</p>")

    parts.append(f"<h2>Motion</h2><p>t = 0 to {times[-1]:g} s, every {dt:g} s.</p>")
    res = None
    try:
        res = kin.simulate(times)
    except SolveError as err:
        parts.append(f'<p class="error">The simulation stops: {e(str(err))}</p>')
    if res is not None:
        if res.coordinates:           # (a model of fixed bodies has none)
            figs.append(("motion", _coordinates_figure(res, model, "Coordinates against time", "time [s]")))
        frames = len(_frame_samples(len(res)))
        solids, solid_note = _solid_plan(model, frames)       # (meshing the solids once)
        figs.append(("linkage3d", _linkage_figure(kin, res, solids)))
        for note in (_shape_plan(model, frames)[2], solid_note):
            if note:
                parts.append(f"<p>{e(note)}</p>")

    if len(model.drivers) == 1:
        driver = next(iter(model.drivers))
        unit = model.driver_unit(driver)
        xlabel = f"{driver} [{unit}]"
        try:
            tr = travel(model, driver)
        except (SolveError, ModelError) as err:
            tr = None
            parts.append(f'<p class="error">No travel summary: {e(str(err))}</p>')
        if tr is not None:
            lo, hi = tr.ends["negative"]["value"], tr.ends["positive"]["value"]
            values = np.linspace(lo, hi, 201)
            sw = kin.sweep(driver, values)
            parts.append("<h2>Travel</h2><pre>" + e(str(tr)) + "</pre>")
            signs = surface_signs(kin)
            if model.surfaces:
                defl = {n: signs[n] * sw.coordinate(s.body) for n, s in model.surfaces.items()}
                gear = {n: signs[n] * sw.qd[:, sw.coordinates.index(s.body)] for n, s in model.surfaces.items()}
                figs.append(("deflection", _lines(values, defl, "Surface deflection against input (trailing edge down "
                                                  "positive)", xlabel, f"deflection [{u.angle}]")))
                figs.append(("gearing", _lines(values, gear, "Gearing", xlabel,
                                               f"d(deflection)/d({driver}) [{u.angle}/{unit}]")))
            else:
                figs.append(("deflection", _coordinates_figure(sw, model, "Coordinates against input", xlabel,
                                                               derivatives=False)))
            margins = {f"transmission {k}": v for k, v in transmission_angles(kin, sw).items()}
            figs.append(("transmission", _lines(values, margins, "Transmission angles (90 deg best, 0 at dead centre)",
                                                xlabel, "transmission angle [deg]")))
            if sw.toggle_ratio:
                figs.append(("toggle", _lines(values, {f"toggle {k}": v for k, v in sw.toggle_ratio.items()},
                                              "Toggle ratio |d|/sqrt(a^2+b^2) (1 = dead centre)", xlabel,
                                              "toggle ratio [-]")))
            if model.surfaces or model.loads:
                figs.append(("loads", _loads_figure(loads(model, driver, values, kin), model, driver)))

    parts.append("<h2>Plots</h2>" + "".join(_figure_html(f, name) for name, f in figs))
    if study is not None:
        parts.append("<h2>Tolerance study</h2>" + _study_section(study))
    eq = equations(model)
    parts.append("<h2>Equations</h2><p>Body coordinates: "
                 + e(", ".join(f"{k} = {v:g}" for k, v in eq.values.items())) + "</p>" + eq.mathml())
    return _page(model.name or "aerolink report", parts)


def write_report(model, path, t_end: float = 2.0, dt: float = 0.02, study=None) -> None:
    """Write the report to `path`, whole or not at all (see :func:`report_html`, whose
    limit of MAX_SAMPLES simulated samples holds here too)."""
    from .tables import write_text

    write_text(path, report_html(model, t_end, dt, study))


def _study_section(result) -> str:
    """HTML for a study: a histogram per response and a tornado chart of its
    standardised regression coefficients (with the first-order Sobol indices
    where the design gives them); plotly divs that expect plotly.js on the page.
    Every name (responses, parameters, design) is escaped."""
    import plotly.graph_objects as go

    s0 = result.summary
    parts = [f"<p>{s0['samples']} samples ({html.escape(str(s0.get('design', 'random')))} design), {s0['failed']} "
             "failed (cannot assemble or toggle on the travel; kept as NaN, left out of the plots).</p>"]
    coefficient = "standardised regression coefficient"
    for i, (name, s) in enumerate(s0["responses"].items()):
        y = np.asarray(result.table[name], dtype=float)
        if s["mean"] is None:
            parts.append(f"<p>{html.escape(name)}: every sample failed.</p>")
            continue
        hist = go.Figure(go.Histogram(x=y[np.isfinite(y)], nbinsx=50, name=_t(name)))
        hist.update_layout(title=_t(f"{name}: mean {s['mean']:.6g}, std {s['std']:.4g}, "
                                    f"0.135% {s['p00135']:.6g}, 99.865% {s['p99865']:.6g}"),
                           xaxis_title=_t(f"{name} (model units)"), yaxis_title="samples",
                           height=350, margin=dict(t=50, b=40))
        parts.append(_figure_html(hist, f"hist{i}"))
        src = s.get("src", {})
        if src:
            order = sorted(src, key=lambda k: abs(src[k]))
            labels = [_t(k) for k in order]
            tornado = go.Figure(go.Bar(x=[src[k] for k in order], y=labels, orientation="h", name=coefficient))
            first = s.get("sobol_first", {})
            same = bool(first) and set(first) == set(src)
            if same:
                tornado.add_trace(go.Bar(x=[first[k] for k in order], y=labels, orientation="h",
                                         name="first-order Sobol index"))
            tornado.update_layout(title=_t(f"{name}: sensitivities"), height=140 + 28 * len(order) * (1 + same),
                                  xaxis_title=coefficient + (" / first-order Sobol index" if same else ""),
                                  yaxis_title="parameter", margin=dict(t=50, b=40, l=260), barmode="group")
            parts.append(_figure_html(tornado, f"tornado{i}"))
            if first and not same:          # a factorial design: one index per parameter
                keys = sorted(first, key=lambda k: first[k])
                fig = go.Figure(go.Bar(x=[first[k] for k in keys], y=[_t(k) for k in keys], orientation="h",
                                       name="first-order Sobol index"))
                fig.update_layout(title=_t(f"{name}: first-order Sobol indices (main effects)"),
                                  xaxis_title="first-order Sobol index", yaxis_title="parameter",
                                  height=140 + 28 * len(keys), margin=dict(t=50, b=40, l=260))
                parts.append(_figure_html(fig, f"sobol{i}"))
    return "\n".join(parts)


def study_html(result, title: str = "Tolerance study") -> str:
    """A study's report as one self-contained HTML page (plotly embedded, no network):
    the section of :func:`report_html`'s ``study`` under a title; everything escaped.

    result : StudyResult (aerolink.study.run_study)
    """
    return _page(title, [f"<h1>{html.escape(title)}</h1>", _study_section(result)])
