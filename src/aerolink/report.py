"""A self-contained HTML report: model summary, structure, plots, 3-D animation, equations.

One file that opens in a browser with no network: plotly's JavaScript is
embedded once, the equations are MathML (rendered natively by browsers).
Sections that cannot be computed (a linkage that toggles inside the
simulated time, a model without surfaces) say so instead of failing.
"""
from __future__ import annotations

import html
import math

import numpy as np

from .errors import ModelError, SolveError
from .kinematics import Kinematics

MAX_FRAMES = 120
"""The 3-D animation shows at most this many samples of the simulation."""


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
    return fig.to_html(full_html=False, include_plotlyjs=False, div_id=div_id, config={"responsive": True})


def _lines(x, series: dict, title: str, xlabel: str, ylabel: str):
    import plotly.graph_objects as go

    fig = go.Figure()
    for name, y in series.items():
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines", name=name))
    fig.update_layout(title=title, xaxis_title=xlabel, yaxis_title=ylabel, height=420, margin=dict(t=50, b=40))
    return fig


def _motion_figure(res, model):
    """Coordinates, rates and accelerations against time, three rows."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.05,
                        subplot_titles=("coordinates", "first derivatives", "second derivatives"))
    import plotly.colors

    palette = plotly.colors.qualitative.Plotly
    for j, name in enumerate(res.coordinates):
        unit = model.units.angle if res.is_angle[j] else model.units.length
        for row, arr in enumerate((res.q, res.qd, res.qdd), start=1):
            fig.add_trace(go.Scatter(x=res.values, y=arr[:, j], mode="lines", name=f"{name} [{unit}]",
                                     line=dict(color=palette[j % len(palette)]), legendgroup=name,
                                     showlegend=row == 1), row=row, col=1)
    fig.update_layout(height=800, title="Coordinates against time", margin=dict(t=60, b=40))
    fig.update_xaxes(title_text="time [s]", row=3, col=1)
    return fig


def _animation(kin: Kinematics, res):
    """The linkage over the simulated motion: bodies as lines from joint origin to each point,
    rods, joint axes, ground points; a play button and a slider."""
    import plotly.graph_objects as go

    cm, model = kin.cm, kin.model
    stride = max(1, math.ceil(len(res) / MAX_FRAMES))
    idx = np.arange(0, len(res), stride)
    Q = res.q[idx] * np.where(cm.is_angle, model.angle_scale(), 1.0)
    R, t, S = cm.frames(Q)
    X = res.X[idx]
    origins = np.einsum("Nbij,bj->Nbi", R[:, cm.body_parent], cm.joint_origin) + t[:, cm.body_parent]
    axis_len = 0.05 * cm.size

    def traces(k):
        out = []
        for b, name in enumerate(cm.body_names):
            pts = np.flatnonzero(cm.point_body == b)
            xyz = [origins[k, b]]
            for p in pts:
                xyz += [X[k, p], origins[k, b]]
            xyz = np.array(xyz)
            out.append(go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines+markers", name=name,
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

    frames = [go.Frame(data=traces(k), name=str(k)) for k in range(len(idx))]
    fig = go.Figure(data=traces(0), frames=frames)
    allx = np.concatenate([X.reshape(-1, 3), origins.reshape(-1, 3)])
    lo, hi = allx.min(axis=0), allx.max(axis=0)
    pad = 0.05 * (hi - lo).max() + 1e-9
    steps = [dict(method="animate", label=f"{res.values[i]:.3g}",
                  args=[[str(k)], dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))])
             for k, i in enumerate(idx)]
    fig.update_layout(
        title="The linkage in motion", height=650, margin=dict(t=50, b=10),
        scene=dict(xaxis=dict(range=[lo[0] - pad, hi[0] + pad], title=f"X [{model.units.length}]"),
                   yaxis=dict(range=[lo[1] - pad, hi[1] + pad], title=f"Y [{model.units.length}]"),
                   zaxis=dict(range=[lo[2] - pad, hi[2] + pad], title=f"Z [{model.units.length}]"),
                   aspectmode="data"),
        updatemenus=[dict(type="buttons", showactive=False, x=0.05, y=0.05, xanchor="left", yanchor="bottom",
                          buttons=[dict(label="Play", method="animate",
                                        args=[None, dict(frame=dict(duration=60, redraw=True), fromcurrent=True,
                                                         transition=dict(duration=0))]),
                                   dict(label="Pause", method="animate",
                                        args=[[None], dict(mode="immediate", frame=dict(duration=0, redraw=False))])])],
        sliders=[dict(active=0, steps=steps, currentvalue=dict(prefix="t = ", suffix=" s"), x=0.15, len=0.8)])
    return fig


def report_html(model, t_end: float = 2.0, dt: float = 0.02, study=None) -> str:
    """The report as one HTML string (see the module docstring); study: a
    StudyResult to add as a section (histograms, tornado charts)."""
    import plotly.offline

    from .equations import equations
    from .statics import loads
    from .travel import transmission_angles, travel

    if not (math.isfinite(t_end) and t_end > 0 and math.isfinite(dt) and 0 < dt <= t_end):
        raise ModelError("--t-end/--dt", f"need 0 < dt <= t_end, got t_end = {t_end:g}, dt = {dt:g}")
    kin = Kinematics(model)
    st = kin.structure
    parts, figs = [], []
    u = model.units
    parts.append(f"<h1>{html.escape(model.name or 'aerolink model')}</h1>")
    parts.append(f"<p>Units: {u.length}, {u.angle}, {u.force}; {len(model.bodies)} moving bodies, "
                 f"{len(model.points)} points, {len(model.constraints)} constraints, {len(model.drivers)} drivers; "
                 f"solved by {kin.method}.</p>")
    parts.append("<h2>Structure</h2>" + _table(st.table, ["i", "j", "body_i", "body_j", "type", "location", "equations"]))
    parts.append(f"<p>Sum of equations {st.constraint_count}; Grubler-Kutzbach M = 6 ({st.bodies} - 1) - "
                 f"{st.constraint_count} = <b>{st.gruebler}</b>; true mobility n - rank = {st.coordinates} - {st.rank} = "
                 f"<b>{st.mobility}</b>; redundant equations: "
                 f"{html.escape(', '.join(r['equation'] for r in st.redundant) or 'none')}; "
                 f"degrees of freedom with the drivers: {st.dof_with_drivers}.</p>")
    if st.blocks:
        parts.append("<p>Solving order: " + html.escape("; ".join(
            f"[{', '.join(b['equations'])}] -> [{', '.join(b['unknowns'])}]" for b in st.blocks)) + "</p>")

    times = np.arange(int(math.floor(t_end / dt + 1e-9)) + 1) * dt
    parts.append(f"<h2>Motion</h2><p>t = 0 to {times[-1]:g} s, every {dt:g} s.</p>")
    res = None
    try:
        res = kin.simulate(times)
    except SolveError as e:
        parts.append(f'<p class="error">The simulation stops: {html.escape(str(e))}</p>')
    if res is not None:
        figs.append(("motion", _motion_figure(res, model)))
        figs.append(("linkage3d", _animation(kin, res)))

    if len(model.drivers) == 1:
        driver = next(iter(model.drivers))
        unit = model.driver_unit(driver)
        try:
            tr = travel(model, driver)
        except (SolveError, ModelError) as e:
            tr = None
            parts.append(f'<p class="error">No travel summary: {html.escape(str(e))}</p>')
        if tr is not None:
            lo, hi = tr.ends["negative"]["value"], tr.ends["positive"]["value"]
            values = np.linspace(lo, hi, 201)
            sw = kin.sweep(driver, values)
            parts.append("<h2>Travel</h2><pre>" + html.escape(str(tr)) + "</pre>")
            from .statics import surface_signs

            signs = surface_signs(kin)
            if model.surfaces:
                defl = {n: signs[n] * sw.coordinate(s.body) for n, s in model.surfaces.items()}
                gear = {n: signs[n] * sw.qd[:, sw.coordinates.index(s.body)] for n, s in model.surfaces.items()}
                figs.append(("deflection", _lines(values, defl, "Surface deflection against input (trailing edge down "
                                                  "positive)", f"{driver} [{unit}]", f"deflection [{u.angle}]")))
                figs.append(("gearing", _lines(values, gear, "Gearing", f"{driver} [{unit}]",
                                               f"d(deflection)/d({driver}) [{u.angle}/{unit}]")))
            else:
                figs.append(("deflection", _lines(values, {c: sw.q[:, j] for j, c in enumerate(sw.coordinates)},
                                                  "Coordinates against input", f"{driver} [{unit}]", "q")))
            margins = {f"transmission {k}": v for k, v in transmission_angles(kin, sw).items()}
            figs.append(("transmission", _lines(values, margins, "Transmission angles (90 deg best, 0 at dead centre)",
                                                f"{driver} [{unit}]", "deg")))
            if sw.toggle_ratio:
                figs.append(("toggle", _lines(values, {f"toggle {k}": v for k, v in sw.toggle_ratio.items()},
                                              "Toggle ratio |d|/sqrt(a^2+b^2) (1 = dead centre)", f"{driver} [{unit}]", "")))
            if model.surfaces or model.loads:
                ld = loads(model, driver, values, kin)
                series = {f"effort {k}": v for k, v in ld.effort.items()} | {f"force {k}": v for k, v in ld.force.items()}
                figs.append(("loads", _lines(values, series, f"Driver effort and rod forces (tension positive), "
                                             f"{u.force} and {u.force}*{u.length}", f"{driver} [{unit}]", "")))

    parts.append("<h2>Plots</h2>" + "".join(_figure_html(f, name) for name, f in figs))
    if study is not None:
        from .study import study_section

        parts.append("<h2>Tolerance study</h2>" + study_section(study))
    eq = equations(model)
    parts.append("<h2>Equations</h2><p>Body coordinates: "
                 + html.escape(", ".join(f"{k} = {v:g}" for k, v in eq.values.items())) + "</p>" + eq.mathml())
    style = ("body{font-family:sans-serif;max-width:1200px;margin:auto;padding:1em}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;font-size:90%}.error{color:#a00}math{margin:0.4em 0}pre{white-space:pre-wrap}")
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + html.escape(model.name or "aerolink report")
            + f"</title><style>{style}</style><script type='text/javascript'>{plotly.offline.get_plotlyjs()}</script>"
            "</head><body>" + "\n".join(parts) + "</body></html>")


def write_report(model, path, t_end: float = 2.0, dt: float = 0.02, study=None) -> None:
    """Write the report to `path`, whole or not at all."""
    from .tables import write_text

    write_text(path, report_html(model, t_end, dt, study))
