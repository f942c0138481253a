"""Plots of result objects (matplotlib), kept apart from the analyses."""
from __future__ import annotations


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


def plot_kinematics(result, path=None):
    """Coordinates and their first and second derivatives against time or input.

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
    xlabel = "time [s]" if result.variable == "time" else f"{result.driver} [input]"
    per = "/s" if result.variable == "time" else "/input"
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 9), layout="constrained")
    for j, name in enumerate(result.coordinates):
        unit = u["angle"] if result.is_angle[j] else u["length"]
        for ax, arr in zip(axes, (result.q, result.qd, result.qdd)):
            ax.plot(result.values, arr[:, j], label=f"{name} [{unit}]")
    axes[0].set_ylabel("q")
    axes[1].set_ylabel(f"dq ({per})")
    axes[2].set_ylabel(f"d2q ({per}^2)")
    axes[2].set_xlabel(xlabel)
    axes[0].legend(fontsize="small", ncol=2)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def repr_html(obj) -> str:
    """HTML for Jupyter: a short title and the first rows of the object's table."""
    import html

    df = obj.to_pandas()
    title = type(obj).__name__
    n = len(df)
    head = df.head(10).to_html(float_format=lambda x: f"{x:.6g}", max_cols=12)
    return f"<div><b>{html.escape(title)}</b> ({n} rows)</div>{head}"


def plot_loads(result, path=None):
    """Driver efforts and rod forces against the input (matplotlib)."""
    plt = _pyplot(path)

    u = result.units
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 7), layout="constrained")
    x = result.kinematics.values
    for name, v in result.effort.items():
        axes[0].plot(x, v, label=f"effort {name}")
    for name, v in result.force.items():
        axes[1].plot(x, v, label=f"force {name}")
    axes[0].set_ylabel(f"effort [{u['force']}*{u['length']} or {u['force']}]")
    axes[1].set_ylabel(f"rod force, tension + [{u['force']}]")
    axes[1].set_xlabel(f"{result.kinematics.driver} [input]")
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
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 7), layout="constrained")
    for j, name in enumerate(k.coordinates):
        axes[0].plot(k.values, k.q[:, j], label=f"{name} [{u['angle'] if k.is_angle[j] else u['length']}]")
    axes[0].set_ylabel("q")
    energy = {"kinetic": result.kinetic, "potential": result.potential, "dissipated": result.dissipated,
              "applied (work in)": result.applied,
              "balance": result.kinetic + result.potential + result.dissipated - result.applied}
    for name, e in energy.items():
        axes[1].plot(k.values, e, label=name, linestyle="--" if name == "balance" else "-")
    axes[1].set_ylabel(f"energy [{u['force']} {u['length']}]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(fontsize="small", ncol=2)
        ax.grid(True, alpha=0.3)
    return _finish(fig, path)


def plot_modes(result, path=None):
    """Mode shapes as bars over the independent coordinates, one panel per mode."""
    plt = _pyplot(path)

    m = len(result.frequencies)
    fig, axes = plt.subplots(m, 1, sharex=True, figsize=(8, 2.2 * m + 1), layout="constrained", squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        ax.bar(range(len(result.coordinates)), result.shapes[:, i])
        ax.set_ylabel(f"{result.frequencies[i]:.4g} Hz")
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xticks(range(len(result.coordinates)), result.coordinates, rotation=30)
    return _finish(fig, path)
