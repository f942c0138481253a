"""Plots of result objects (matplotlib), kept apart from the analyses.

Axis titles name the quantity and its unit (``angle [deg]``, ``rate [deg/s]``);
the helpers here that make them are shared with the HTML report.
"""
from __future__ import annotations

import numpy as np


def _pyplot(path):
    """pyplot, on the non-interactive Agg backend when the figure goes to a file."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, path):
    """Save the figure to `path` (format by extension), whole or not at all, and return it."""
    if path is not None:
        import matplotlib.pyplot as plt

        from .tables import atomic_write

        fmt = str(path).rsplit(".", 1)[-1] if "." in str(path) else "png"
        atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=120))
        plt.close(fig)
    return fig


LINESTYLES = ("-", "--", ":", "-.")
"""Line styles cycled with the colours, so that curves lying on top of each other
stay visible (the one drawn last is broken by gaps)."""


def coincident(curves: dict) -> dict:
    """{name: earlier name} for each curve equal to an earlier one (to 1e-9 of the
    largest value), so that a legend can say so; curves: {name: (N,) array}."""
    out, seen = {}, []
    for name, y in curves.items():
        y = np.asarray(y, dtype=float)
        scale = 1e-9 * max(1.0, float(np.nanmax(np.abs(y))) if np.isfinite(y).any() else 1.0)
        for other, z in seen:
            if z.shape == y.shape and np.allclose(y, z, rtol=0, atol=scale, equal_nan=True):
                out[name] = other
                break
        seen.append((name, y))
    return out


def quantity_labels(is_angle: bool, units: dict, variable: str = "time", driver: str | None = None,
                    driver_unit: str | None = None) -> tuple[str, str, str]:
    """Axis titles (quantity and unit) of a coordinate and its first and second
    derivatives with respect to time, or to a swept driver's value."""
    what, rate = ("angle", "rate") if is_angle else ("position", "velocity")
    u = units["angle"] if is_angle else units["length"]
    if variable == "time":
        return f"{what} [{u}]", f"{rate} [{u}/s]", f"acceleration [{u}/s^2]"
    d = driver_unit or "input"
    return (f"{what} [{u}]", f"d({what})/d({driver}) [{u}/{d}]", f"d2({what})/d({driver})^2 [{u}/{d}^2]")


def driver_unit(result) -> str:
    """The unit of a sweep's driver (KinematicsResult of a sweep): a coordinate driver
    sets its coordinate to the driver's value (q = value, dq/dvalue = 1), so the
    driver has that coordinate's unit; a rod driver's value is a length."""
    u = result.units
    ok = np.isfinite(result.q).all(axis=1)             # variants that could not assemble are NaN rows
    for j in range(len(result.coordinates)):
        if ok.any() and np.allclose(result.q[ok, j], result.values[ok]) and np.allclose(result.qd[ok, j], 1.0):
            return u["angle"] if result.is_angle[j] else u["length"]
    return u["length"]


def plot_kinematics(result, path=None):
    """Coordinates and their first and second derivatives against time or input.

    One column of axes for the angles and one for the lengths (when there are
    both); curves cycle colours and line styles, and a curve equal to an earlier
    one says so in the legend.

    Parameters
    ----------
    result : KinematicsResult
    path : file name to save the figure to (PNG, PDF, SVG by extension), optional

    Returns
    -------
    matplotlib Figure
    """
    plt = _pyplot(path)

    u = result.units
    sweep = result.variable != "time"
    dunit = driver_unit(result) if sweep else None
    xlabel = f"{result.driver} [{dunit}]" if sweep else "time [s]"
    kinds = [k for k in (True, False) if any(bool(a) == k for a in result.is_angle)]
    fig, axes = plt.subplots(3, len(kinds), sharex=True, figsize=(8 * len(kinds), 9), layout="constrained",
                             squeeze=False)
    for col, kind in enumerate(kinds):
        labels = quantity_labels(kind, u, result.variable, result.driver, dunit)
        cols = [j for j, a in enumerate(result.is_angle) if bool(a) == kind]
        same = coincident({result.coordinates[j]: result.q[:, j] for j in cols})
        for i, j in enumerate(cols):
            name = result.coordinates[j]
            label = name + (f" (same as {same[name]})" if name in same else "")
            style = dict(color=f"C{i % 10}", linestyle=LINESTYLES[i % len(LINESTYLES)])
            for ax, arr in zip(axes[:, col], (result.q, result.qd, result.qdd)):
                ax.plot(result.values, arr[:, j], label=label, **style)
        for ax, label in zip(axes[:, col], labels):
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes[2, col].set_xlabel(xlabel)
        axes[0, col].legend(fontsize="small", ncol=2)
    return _finish(fig, path)


def repr_html(obj) -> str:
    """HTML for Jupyter: a short title and the first rows of the object's table."""
    import html

    df = obj.to_pandas()
    title = type(obj).__name__
    n = len(df)
    head = df.head(10).to_html(float_format=lambda x: f"{x:.6g}", max_cols=12)
    return f"<div><b>{html.escape(title)}</b> ({n} rows)</div>{head}"


def effort_units(result) -> dict:
    """{driver: unit} of the efforts of a LoadsResult: a rod driver's effort is the
    rod's force (force unit); a coordinate driver's is a torque (force x length)
    for an angle, a force for a length.  The swept driver's kind comes from the
    sweep (:func:`driver_unit`); a held coordinate driver's kind is not in the
    result, and maps to None."""
    u, kin = result.units, result.kinematics
    torque, force = f"{u['force']}*{u['length']}", u["force"]
    out = {}
    for name, e in result.effort.items():
        if any(np.allclose(e, -f) for f in result.force.values()):
            out[name] = force
        elif name == kin.driver:
            out[name] = torque if driver_unit(kin) == u["angle"] else force
        else:
            out[name] = None
    return out


def plot_loads(result, path=None):
    """Driver efforts (torques and forces on axes of their own) and rod forces
    against the input (matplotlib)."""
    plt = _pyplot(path)

    u = result.units
    units = effort_units(result)
    groups = {}
    for name, unit in units.items():
        groups.setdefault(unit, []).append(name)
    fig, axes = plt.subplots(len(groups) + 1, 1, sharex=True, figsize=(8, 3.5 * (len(groups) + 1)),
                             layout="constrained", squeeze=False)
    axes = axes[:, 0]
    kin = result.kinematics
    x = kin.values
    for ax, (unit, names) in zip(axes, groups.items()):
        for i, name in enumerate(names):
            ax.plot(x, result.effort[name], label=f"effort {name}", color=f"C{i % 10}",
                    linestyle=LINESTYLES[i % len(LINESTYLES)])
        what = {u["force"]: "driver force"}.get(unit, "driver torque")
        ax.set_ylabel(f"{what} [{unit}]" if unit else f"driver effort [{u['force']}*{u['length']} or {u['force']}]")
    same = coincident(result.force)
    for i, (name, v) in enumerate(result.force.items()):
        axes[-1].plot(x, v, label=f"force {name}" + (f" (same as {same[name]})" if name in same else ""),
                      color=f"C{i % 10}", linestyle=LINESTYLES[i % len(LINESTYLES)])
    axes[-1].set_ylabel(f"rod force, tension + [{u['force']}]")
    axes[-1].set_xlabel(f"{kin.driver} [{driver_unit(kin)}]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    return _finish(fig, path)


def plot_dynamics(result, path=None):
    """A forward run: coordinates against time, and the energies with their balance
    (kinetic + potential + dissipated - applied, constant when the run is right).

    Parameters
    ----------
    result : DynamicsResult
    path : file name to save the figure to (PNG, PDF, SVG by extension), optional
    """
    plt = _pyplot(path)

    k = result.kinematics
    u = k.units
    kinds = [a for a in (True, False) if any(bool(b) == a for b in k.is_angle)]
    fig, axes = plt.subplots(len(kinds) + 1, 1, sharex=True, figsize=(8, 3.5 * (len(kinds) + 1)),
                             layout="constrained", squeeze=False)
    axes = axes[:, 0]
    for ax, kind in zip(axes, kinds):
        cols = [j for j, a in enumerate(k.is_angle) if bool(a) == kind]
        same = coincident({k.coordinates[j]: k.q[:, j] for j in cols})
        for i, j in enumerate(cols):
            name = k.coordinates[j]
            ax.plot(k.values, k.q[:, j], label=name + (f" (same as {same[name]})" if name in same else ""),
                    color=f"C{i % 10}", linestyle=LINESTYLES[i % len(LINESTYLES)])
        ax.set_ylabel(quantity_labels(kind, u)[0])
    energy = {"kinetic": result.kinetic, "potential": result.potential, "dissipated": result.dissipated,
              "applied (work in)": result.applied,
              "balance": result.kinetic + result.potential + result.dissipated - result.applied}
    same = coincident(energy)
    for i, (name, e) in enumerate(energy.items()):
        axes[-1].plot(k.values, e, label=name + (f" (same as {same[name]})" if name in same else ""),
                      color=f"C{i % 10}", linestyle=LINESTYLES[i % len(LINESTYLES)])
    axes[-1].set_ylabel(f"energy [{u['force']}*{u['length']}]")
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_modes(result, path=None):
    """Mode shapes as bars over the independent coordinates, one panel per mode: each
    shape in the coordinates' model units, scaled to a largest component of 1."""
    plt = _pyplot(path)

    m = len(result.frequencies)
    fig, axes = plt.subplots(m, 1, sharex=True, figsize=(8, 2.2 * m + 1), layout="constrained", squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.bar(range(len(result.coordinates)), result.normalised[:, i])
        ax.set_ylabel(f"mode {i + 1}, {result.frequencies[i]:.4g} Hz\n(largest = 1)")
        ax.grid(True, alpha=0.3)
    ticks = [f"{c} [{u}]" for c, u in zip(result.coordinates, result.units)]
    axes[-1, 0].set_xticks(range(len(result.coordinates)), ticks, rotation=30)
    return _finish(fig, path)
