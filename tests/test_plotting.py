"""Matplotlib plots of result objects: axis titles give the quantity and its unit, curves
that lie on top of each other stay visible, efforts and rod forces on axes of their own."""
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import aerolink
from aerolink.plotting import coincident, driver_unit, effort_units, plot_kinematics, plot_loads
from aerolink.statics import loads

matplotlib.use("Agg")
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def seed():
    return aerolink.load(ROOT / "examples" / "aileron.yaml")


def _lines(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_time_plot_titles_and_equal_curves(seed, tmp_path):
    res = aerolink.simulate(seed, np.linspace(0, 2, 41))
    fig = plot_kinematics(res, tmp_path / "k.png")
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == ["angle [deg]", "rate [deg/s]", "acceleration [deg/s^2]"]
    assert axes[2].get_xlabel() == "time [s]"
    assert (tmp_path / "k.png").stat().st_size > 10_000
    # the idler turns with the stick (a parallelogram: equal arms, EF parallel to y)
    q = dict(zip(res.coordinates, res.q.T))
    assert np.allclose(q["idler"], q["stick"], atol=1e-9)
    lines = _lines(axes[0])
    assert "idler (same as stick)" in lines
    assert lines["idler (same as stick)"].get_linestyle() != lines["stick"].get_linestyle()


def test_sweep_plot_names_the_driver_and_its_unit(seed):
    values = np.linspace(-10, 10, 21)
    from aerolink.kinematics import Kinematics

    res = Kinematics(seed).sweep("roll_input", values)
    assert driver_unit(res) == "deg"
    fig = plot_kinematics(res)
    assert fig.axes[2].get_xlabel() == "roll_input [deg]"
    assert fig.axes[1].get_ylabel() == "d(angle)/d(roll_input) [deg/deg]"
    assert fig.axes[2].get_ylabel() == "d2(angle)/d(roll_input)^2 [deg/deg^2]"


def test_mixed_coordinates_in_metres():
    from aerolink.kinematics import Kinematics

    model = aerolink.load(ROOT / "tests" / "models" / "haug_slider_crank.yaml")
    fig = plot_kinematics(Kinematics(model).simulate(np.linspace(0, 1, 11)))
    labels = {ax.get_ylabel() for ax in fig.axes}
    assert labels == {"angle [deg]", "rate [deg/s]", "acceleration [deg/s^2]",
                      "position [m]", "velocity [m/s]", "acceleration [m/s^2]"}


def test_loads_plot_efforts_apart_from_rod_forces(seed):
    ld = loads(seed, "roll_input", np.linspace(-10, 10, 11))
    assert effort_units(ld) == {"roll_input": "N*mm"}
    fig = plot_loads(ld)
    top, bottom = fig.axes
    assert top.get_ylabel() == "driver torque [N*mm]" and bottom.get_ylabel() == "rod force, tension + [N]"
    assert set(_lines(top)) == {"effort roll_input"}
    assert {n.split(" ")[1] for n in _lines(bottom)} == set(seed.constraints)
    assert bottom.get_xlabel() == "roll_input [deg]"
    flap = aerolink.load(ROOT / "examples" / "flap.yaml")           # a rod driver: effort = -actuator force
    ld = loads(flap, "stroke", np.linspace(0, 50, 11))
    assert np.allclose(ld.effort["stroke"], -ld.force["actuator"])
    assert effort_units(ld) == {"stroke": "N"} and driver_unit(ld.kinematics) == "mm"
    assert plot_loads(ld).axes[0].get_ylabel() == "driver force [N]"


def test_coincident():
    x = np.linspace(0, 1, 5)
    assert coincident({"a": x, "b": x * 2, "c": x + 0.0, "d": x * 2 + 1e-12}) == {"c": "a", "d": "b"}


def test_dynamics_and_modes_plots_name_their_quantities():
    """The IFToMM A01 pendulum in m and kg: angle in deg, energies in N*m; its one mode."""
    from aerolink.dynamics import Dynamics
    from aerolink.plotting import plot_dynamics, plot_modes

    model = aerolink.load(ROOT / "examples" / "iftomm" / "a01_pendulum.yaml")
    run = Dynamics(model).run(np.linspace(0.0, 1.0, 101))
    fig = plot_dynamics(run)
    assert [ax.get_ylabel() for ax in fig.axes] == ["angle [deg]", "energy [N*m]"]
    assert fig.axes[1].get_xlabel() == "time [s]"
    styles = [line.get_linestyle() for line in fig.axes[1].get_lines()]
    assert len(set(styles)) > 1
    modes = Dynamics(model).modes([-90.0])
    fig = plot_modes(modes)
    assert fig.axes[0].get_ylabel().startswith(f"mode 1, {modes.frequencies[0]:.4g} Hz")
    assert [t.get_text() for t in fig.axes[-1].get_xticklabels()] == [
        f"{c} [{u}]" for c, u in zip(modes.coordinates, modes.units)]


def test_jupyter_html_escapes_names():
    import pandas as pd

    from aerolink.plotting import repr_html

    payload = "<img src=x onerror=alert(1)>"

    class Table:
        def to_pandas(self):
            return pd.DataFrame({f"q:{payload}": [1.0], "name": [payload]})

    out = repr_html(Table())
    assert payload not in out and out.count("&lt;img src=x onerror=alert(1)&gt;") == 2
