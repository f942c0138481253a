"""The fixed-step simulator (aerolink.realtime) against closed forms and the adaptive reference.

- Reruns are bit-identical: two simulators with the same inputs, 1000 steps, equal with ==.
- RK4's order: a bar on a torsion spring without gravity is the oscillator
  theta = theta0 cos(omega t), omega = sqrt(k / (m L^2)); halving dt divides the error by 16.
- The seed with masses and hinge moments (examples/aileron.yaml, released from 5 deg of
  stick) at dt = 1 ms over 1 s against forward dynamics at rtol 1e-10: max stick error
  3.4e-6 deg measured, kept below 7e-6 deg.
- Joint stops: IFToMM A01 (1 kg at 1 m) falling from horizontal onto a stop at -60 deg hits it
  at omega = sqrt(2 g sin 60 / L); it rebounds at e omega and the stop takes (1 - e^2) of the
  kinetic energy m g L sin 60, to the step's tolerance (g dt in speed); the energy balance
  K + P + dissipated - applied holds to 2 m g L omega dt (the position correction's work).
- Rod forces (outputs force:<rod>: virtual work along each rod's length, in the kernel)
  against the statics of the run's states (every joint's reaction, rt.run(...).loads): to
  1e-9 of the peak (1e-14 measured) through stop impacts, a stop holding, position inputs,
  every force element and a rod driver (whose force is its effort, not an output).
- Inputs: an effort T against a damped torsion spring k settles at T / k; a surface's
  constant hinge moment H against the spring deflects it H / k, and scale:<surface> = 2
  doubles that.
"""
import math
from pathlib import Path

import numpy as np
import pytest

import aerolink as al
from aerolink.dynamics import Dynamics
from aerolink.errors import SolveError
from aerolink.realtime import RealTime, realtime
from test_forward import DROP, pendulum_on_stop
from test_friction_dynamics import slider

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
G = 9.81


def bar_on_spring(stiffness, damping=0.0, theta0=0.0, hinge_moment=None):
    """A01's bar (1 kg at 1 m, m L^2 = 1 kg m^2) without gravity on a torsion spring (N m/rad)
    about 0; with a hinge moment, the bar is a surface with its trailing edge at the tip."""
    d = al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml").to_dict()
    d["gravity"] = [0.0, 0.0, 0.0]
    d["elements"] = {"k": {"type": "torsion_spring", "coordinate": "bar", "stiffness": stiffness,
                           "damping": damping}}
    d["initial"] = {"bar": {"q": theta0, "qd": 0.0}}
    if hinge_moment is not None:
        d["up"] = [0.0, 1.0, 0.0]
        d["surfaces"] = {"flap": {"body": "bar", "trailing_edge": "tip", "hinge_moment": {"constant": hinge_moment}}}
    return al.model_from_dict(d)


def test_reruns_are_bit_identical():
    m = al.load(EXAMPLES / "aileron.yaml")
    runs = []
    for _ in range(2):
        rt = realtime(m, 1e-3)
        rt.set_input("roll_input", 2000.0)          # N mm on the stick
        rt.set_input("scale:right", 1.3)
        runs.append(rt.run(1.0).to_pandas())
    a, b = runs
    assert len(a) == 1001 and list(a.columns) == list(b.columns)
    for col in a.columns:
        assert (a[col].to_numpy() == b[col].to_numpy()).all(), col
    rt = realtime(m, 1e-3)                          # single steps and a reset: the same numbers
    rt.set_input("roll_input", 2000.0)
    rt.set_input("scale:right", 1.3)
    rt.step(500)
    rt.reset()
    for _ in range(1000):
        rt.step()
    assert rt.output("q:stick") == a["q:stick"].iloc[-1] and rt.output("qd:aileron_l") == a["qd:aileron_l"].iloc[-1]


def test_rk4_error_falls_sixteen_fold_per_halved_step():
    k, theta0 = (2 * np.pi) ** 2, 10.0                 # omega = 2 pi rad/s
    errors = []
    for dt in (0.02, 0.01, 0.005):
        r = realtime(bar_on_spring(k, theta0=theta0), dt).run(1.0).to_pandas()
        exact = theta0 * np.cos(2 * np.pi * r["time"].to_numpy())
        errors.append(np.abs(r["q:bar"].to_numpy() - exact).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert errors[-1] < 1e-5                            # deg
    assert np.all((ratios > 14.0) & (ratios < 18.0)), ratios


def test_seed_against_the_adaptive_reference():
    m = al.load(EXAMPLES / "aileron.yaml")
    ref = Dynamics(m).run(np.linspace(0.0, 1.0, 1001), rtol=1e-10)
    r = realtime(m, 1e-3).run(1.0).to_pandas()
    err = np.abs(r["q:stick"].to_numpy() - ref.kinematics.coordinate("stick")).max()
    assert err < 7e-6                                   # deg (3.4e-6 measured)
    aileron = np.abs(r["q:aileron_r"].to_numpy() - ref.kinematics.coordinate("aileron_r")).max()
    assert aileron < 1e-5
    E = ref.kinetic + ref.potential + ref.dissipated - ref.applied
    E_rt = (r["energy.kinetic"] + r["energy.potential"] + r["energy.dissipated"] - r["energy.applied"]).to_numpy()
    assert np.abs(E_rt - E_rt[0]).max() < 1e-5 * r["energy.kinetic"].max()
    assert np.allclose(r["energy.kinetic"], ref.kinetic, rtol=0, atol=1e-4 * ref.kinetic.max())
    assert np.abs(E - E[0]).max() < 1e-6 * ref.kinetic.max()


# ---- joint stops ------------------------------------------------------------------------------
OMEGA_HIT = math.sqrt(2 * G * math.sin(math.radians(60.0)))       # rad/s at the stop (L = 1 m)


@pytest.mark.parametrize("e", [0.5, 1.0])
def test_stop_rebound_and_energy(e):
    dt = 1e-3
    r = realtime(pendulum_on_stop(e), dt).run(1.2).to_pandas()
    q, qd, diss = r["q:bar"].to_numpy(), np.radians(r["qd:bar"].to_numpy()), r["energy.dissipated"].to_numpy()
    assert q.min() >= -60.0 - 1e-9
    hit = np.argmax(qd > 0.0)                           # the first step after the impact
    assert qd[hit - 1] < -0.9 * OMEGA_HIT
    assert abs(qd[hit] - e * OMEGA_HIT) < e * G * dt                  # rebound e times the impact speed
    assert abs(diss[hit] - (1 - e * e) * DROP) < (1 - e * e) * DROP * 2 * G * dt / OMEGA_HIT + 1e-12
    assert np.all(diss[:hit] == 0.0)
    E = (r["energy.kinetic"] + r["energy.potential"] + diss - r["energy.applied"]).to_numpy()
    assert np.abs(E - E[0]).max() < 2 * G * OMEGA_HIT * dt            # J
    if e == 1.0:
        assert abs(q[hit:].max()) < 0.05                              # deg: back up to horizontal
    else:                                           # sin(peak) = -sin 60 (1 - e^2)
        peak = math.degrees(math.asin(-math.sin(math.radians(60.0)) * (1 - e * e)))
        assert abs(q[hit:hit + 600].max() - peak) < 0.1


def test_plastic_stop_brings_the_bar_to_rest_on_it():
    dt = 1e-3
    r = realtime(pendulum_on_stop(0.0), dt).run(1.0).to_pandas()
    q = r["q:bar"].to_numpy()
    assert np.abs(q[r["time"] > 0.6] + 60.0).max() < 1e-9
    assert abs(r["energy.dissipated"].iloc[-1] - DROP) < 2 * G * OMEGA_HIT * dt
    assert abs(r["energy.kinetic"].iloc[-1]) < 1e-6


# ---- inputs -----------------------------------------------------------------------------------
@pytest.mark.parametrize("how", ["input", "force law"])
def test_constant_effort_against_a_damped_spring_settles_at_effort_over_k(how):
    k = (2 * np.pi) ** 2
    m = bar_on_spring(k, damping=2 * 0.7 * 2 * np.pi)                        # zeta = 0.7
    if how == "input":
        rt = realtime(m, 1e-3)
        rt.set_input("swing", 3.0)                      # N m
    else:
        d = m.to_dict()
        d["drivers"]["swing"]["force"] = {"type": "constant", "value": 3.0}
        rt = realtime(al.model_from_dict(d), 1e-3)
    rt.step(4000)
    assert rt.time == pytest.approx(4.0)
    assert rt.output("q:bar") == pytest.approx(math.degrees(3.0 / k), rel=1e-6)
    assert rt.output("effort:swing") == 3.0
    assert abs(rt.output("qd:bar")) < 1e-5
    assert rt.output("energy.applied") == pytest.approx(3.0 * 3.0 / k, rel=1e-5)     # T theta


def test_hinge_moment_scale_doubles_the_deflection():
    k, H = (2 * np.pi) ** 2, 2.0                        # N m/rad, N m
    out = []
    for scale in (1.0, 2.0):
        rt = realtime(bar_on_spring(k, damping=2 * 0.7 * 2 * np.pi, hinge_moment=H), 1e-3)
        rt.set_input("scale:flap", scale)
        rt.step(4000)
        out.append(rt.output("deflection:flap"))
    assert out[0] == pytest.approx(math.degrees(H / k), rel=1e-6)      # a positive H: trailing edge down
    assert out[1] == pytest.approx(2 * out[0], rel=1e-6)


def test_the_package_attribute_builds_a_simulator():
    """aerolink.realtime is this module once imported (as here): calling it builds a RealTime."""
    assert isinstance(al.realtime(bar_on_spring(1.0)), RealTime)


def test_reset_to_a_given_state():
    k = (2 * np.pi) ** 2
    rt = realtime(bar_on_spring(k, theta0=10.0), 1e-3)
    rt.step(100)
    rt.reset({"bar": (0.0, 360.0)})                     # deg, deg/s: theta = 360 / omega sin(omega t)
    assert rt.time == 0.0 and rt.output("q:bar") == 0.0
    rt.step(250)
    assert rt.output("q:bar") == pytest.approx(360.0 / (2 * np.pi) * math.sin(2 * np.pi * 0.25), rel=1e-8)
    rt.reset()
    assert rt.output("q:bar") == pytest.approx(10.0, rel=1e-12) and rt.output("qd:bar") == 0.0


# ---- errors -----------------------------------------------------------------------------------
def test_bad_names_and_values_are_model_errors():
    rt = realtime(al.load(EXAMPLES / "aileron.yaml"), 1e-3)
    with pytest.raises(al.ModelError, match=r"unknown input.*roll_input, scale:right, scale:left"):
        rt.set_input("stick", 1.0)
    with pytest.raises(al.ModelError, match="unknown input"):
        rt.set_input("scale:rudder", 1.0)
    for bad in (math.nan, math.inf, "1"):
        with pytest.raises(al.ModelError) as e:
            rt.set_input("roll_input", bad)
        assert e.value.location == "inputs.roll_input"
    with pytest.raises(al.ModelError, match="unknown output"):
        rt.output("q:rudder")
    with pytest.raises(al.ModelError) as e:
        rt.reset({"aileron_r": (1.0, 0.0)})
    assert e.value.location == "initial.aileron_r"
    with pytest.raises(al.ModelError):
        rt.step(-1)
    assert rt.time == 0.0 and rt.output("q:stick") == pytest.approx(5.0, rel=1e-12)


@pytest.mark.parametrize("dt", [0.0, -1e-3, math.nan, math.inf, "1e-3", [1e-3, 2e-3]])
def test_bad_dt_is_a_model_error(dt):
    with pytest.raises(al.ModelError) as e:
        RealTime(al.load(EXAMPLES / "iftomm" / "a01_pendulum.yaml"), dt)
    assert e.value.location == "dt"


@pytest.mark.parametrize("model, location, why", [
    (lambda: al.load(EXAMPLES / "iftomm" / "a03_andrews.yaml"), "constraints", "no closed-form solution"),
    (lambda: al.load(EXAMPLES / "cessna_aileron.yaml"), "elements.", "a cable element"),
    (lambda: slider({"mu": 0.0, "preload": 2.0}), "bodies.s", "joint friction"),
])
def test_a_model_on_the_general_route_is_refused(model, location, why):
    with pytest.raises(al.ModelError, match="needs the general \\(Newton\\) route") as e:
        realtime(model(), 1e-3)
    assert e.value.location.startswith(location) and why in e.value.message
    assert "\n" not in str(e.value)


def test_initial_position_beyond_a_stop_is_bad_input():
    with pytest.raises(al.ModelError) as e:
        realtime(pendulum_on_stop(0.5, q0=-70.0), 1e-3)
    assert e.value.location == "bodies.bar.joint.min"
    rt = realtime(pendulum_on_stop(0.5), 1e-3)
    rt.step(100)
    t, y, q = rt.time, rt.state, rt.output("q:bar")
    with pytest.raises(al.ModelError) as e:
        rt.reset({"bar": (-70.0, 0.0)})
    assert e.value.location == "bodies.bar.joint.min"
    assert rt.time == t and (rt.state == y).all() and rt.output("q:bar") == q     # left as it was
    assert q == pytest.approx(-math.degrees(0.5 * G * 0.1 ** 2), rel=1e-3)        # falling: -g t^2 / 2


def test_a_dead_centre_is_a_solve_error_and_keeps_the_state():
    """test_dynamics' crank-rocker with the rocker as the independent coordinate, thrown at
    300 rad/s: within a few steps it passes the extreme the crank can follow (crank and
    coupler in line), which the closed form reports as a dead centre of the coupler."""
    from test_dynamics import crank_rocker

    d = crank_rocker().to_dict()
    d["drivers"]["drive"]["coordinate"] = "rocker"
    rt = realtime(al.model_from_dict(d), 1e-3)
    rt.reset({"rocker": (0.0, 300.0)})
    with pytest.raises(SolveError, match="dead centre or singular position of rod coupler"):
        rt.step(100)
    t, y, q = rt.time, rt.state, rt.output("q:crank")
    assert 0.0 < t < 0.01
    with pytest.raises(SolveError):
        rt.step()
    assert rt.time == t and (rt.state == y).all() and rt.output("q:crank") == q


def test_the_command_line_runs_the_same_fixed_step_simulator(tmp_path):
    import pandas as pd

    from aerolink.cli import main

    out = tmp_path / "rt.parquet"
    seed = EXAMPLES / "aileron.yaml"
    assert main(["dynamics", str(seed), "--t-end", "0.05", "--dt", "0.01", "--fixed-step", "1e-3", "-o", str(out)]) == 0
    cli = pd.read_parquet(out)
    ref = realtime(al.load(seed), 1e-3).run(0.05, 10).to_pandas()
    assert np.array_equal(cli["time"].to_numpy(), ref["time"].to_numpy())
    assert np.array_equal(cli["q:stick"].to_numpy(), ref["q:stick"].to_numpy())        # the same steps, bit for bit
    assert main(["dynamics", str(seed), "--t-end", "0.05", "--dt", "0.0015", "--fixed-step", "1e-3"]) == 2
    for extra in (["--method", "RK45"], ["--rtol", "1e-6"]):       # a fixed step takes no tolerance or method
        assert main(["dynamics", str(seed), "--t-end", "0.05", "--dt", "0.01", "--fixed-step", "1e-3", *extra]) == 2


# ---- what the review found -------------------------------------------------------------------

def test_a_step_too_long_for_the_stiffest_mode_is_refused():
    """The members example's rods as EA/L springs ring up to about 4.1 kHz: RK4 at 1 ms would blow
    up (omega dt > 2.78), so the step is refused in one line, for the simulator and the FMU alike."""
    d = al.load(EXAMPLES / "aileron_members.yaml").to_dict()
    for c in d["constraints"].values():
        c.pop("free_play", None)
    for b in d["bodies"].values():
        b["joint"].pop("friction", None)
    m = al.model_from_dict(d)
    f = np.abs(Dynamics(m).modes().frequencies).max()
    with pytest.raises(al.ModelError, match=r"^dt: RK4 at dt = 0.001 s is unstable") as e:
        realtime(m, 1e-3)
    assert f"{2.78 / (2 * math.pi * f):.3g}" in str(e.value)
    rt = realtime(m, 2.0 / (2 * math.pi * f))                # inside the limit: it runs and stays bounded
    r = rt.run(0.02).to_pandas()
    assert np.abs(r["q:stick"]).max() < 10.0


def test_a_bar_resting_on_its_stop_stays_at_rest():
    """Once the rebounds are below what one step's fall gives, the bar rests on the stop (held by
    its multiplier): no chatter, no energy lost at rest."""
    r = realtime(pendulum_on_stop(0.5), 1e-3).run(3.0).to_pandas()
    late = r["time"] > 2.0
    assert np.abs(r["qd:bar"][late]).max() == 0.0
    assert np.ptp(r["energy.dissipated"][late]) == 0.0
    assert abs(r["energy.dissipated"].iloc[-1] - DROP) < 0.02                # J: all the fall's energy


def test_the_loads_of_a_run_on_a_stop_carry_the_stops_force():
    # resting on the stop (e = 0) under a torque 10 sin(pi t / 2) N m until it lifts at 0.3263 s:
    # the effort is the torque applied, the stop takes the rest (m g L cos 60 - the torque), and
    # the pivot carries the weight, m g = 9.81 N
    law = {"type": "sine", "amplitude": 10.0, "frequency": 0.25}
    rt = realtime(pendulum_on_stop(0.0, law, q0=-60.0), 1e-3)
    r = rt.run(0.3, 10)
    loads, t = r.loads.columns(), r.time
    assert np.abs(r.columns()["q:bar"] + 60.0).max() < 1e-9         # it rests on the stop
    assert np.abs(loads["effort:swing"] - 10.0 * np.sin(np.pi * t / 2)).max() < 1e-9
    assert np.abs(loads["reaction:bar.fx"][1:]).max() < 1e-9
    assert np.abs(loads["reaction:bar.fy"][1:] - 9.81).max() < 1e-9


def test_force_laws_are_sampled_at_each_stage():
    d = al.load(EXAMPLES / "aileron.yaml").to_dict()
    d["drivers"]["roll_input"]["force"] = {"type": "sine", "amplitude": 5e3, "frequency": 2.0}
    m = al.model_from_dict(d)
    ref = Dynamics(m).run(np.linspace(0, 1.0, 1001), rtol=1e-10).kinematics.q[:, 0]
    errors = [np.abs(realtime(m, dt).run(1.0, every=round(1e-3 / dt)).to_pandas()["q:stick"].to_numpy() - ref).max()
              for dt in (1e-3, 5e-4)]
    assert errors[0] < 1e-5 and errors[0] / errors[1] > 12.0             # fourth order (3.4e-6 deg measured)


def test_the_stop_passed_first_is_the_one_corrected():
    """The seed thrown at 1000 deg/s: after every step both ailerons are within their stops (the
    binding one takes the impulse, not the first in file order)."""
    rt = realtime(al.load(EXAMPLES / "aileron.yaml"), 1e-3)
    rt.reset({"stick": (0.0, 1000.0)})
    r = rt.run(0.3).to_pandas()
    for s in ("aileron_r", "aileron_l"):
        assert r[f"q:{s}"].min() > -20.0 - 0.01 and r[f"q:{s}"].max() < 15.0 + 0.01


# ---- position inputs ---------------------------------------------------------------------

def _driven_sine(dt, amplitude=10.0, frequency=2.0, t_end=1.0):
    """The seed with its stick moved by a position input sampled from a sine every dt:
    (times, effort outputs, right aileron deflections) after each step."""
    rt = realtime(SEED_MODEL(), dt, positions=["roll_input"])
    times = dt * np.arange(1, round(t_end / dt) + 1)
    E, Q = [], []
    for t in times:
        rt.set_input("position:roll_input", amplitude * math.sin(2 * math.pi * frequency * t))
        rt.step()
        E.append(rt.output("effort:roll_input"))
        Q.append(rt.output("deflection:right"))
    return times, np.array(E), np.array(Q)


def SEED_MODEL():
    return al.load(EXAMPLES / "aileron.yaml")


def test_a_position_input_at_rest_takes_the_static_effort():
    # held still, the effort a position takes is the statics' (gravity, hinge moments), exactly
    from aerolink.statics import loads

    model = SEED_MODEL()
    rt = realtime(model, 1e-3, positions="roll_input")
    assert rt.inputs[0] == "position:roll_input" and "roll_input" not in rt.inputs
    for v in (-12.0, 0.0, 7.5):
        rt.set_input("position:roll_input", v)
        rt.step(4)                                   # the parabola comes to rest at the input
        assert math.isclose(rt.output("q:stick"), v, rel_tol=1e-12, abs_tol=1e-12)
        static = loads(model, "roll_input", [v]).columns()["effort:roll_input"][0]
        assert math.isclose(rt.output("effort:roll_input"), static, rel_tol=1e-9, abs_tol=1e-6)


def test_a_moving_position_input_takes_the_inverse_dynamics_effort():
    # a 2 Hz, 10 deg stick sine: the efforts equal inverse dynamics' along the same motion, to the
    # error of the inputs' extrapolated second difference (second order: it falls 4x when the step
    # halves); the ailerons follow the closed-form kinematics exactly
    from aerolink.dynamics import inverse

    d = SEED_MODEL().to_dict()
    d["drivers"]["roll_input"]["motion"] = {"type": "sine", "amplitude": 10.0, "frequency": 2.0}
    moved = al.model_from_dict(d)
    errs = []
    for dt in (2e-3, 1e-3):
        times, E, Q = _driven_sine(dt)
        ref = inverse(moved, times).columns()
        err = np.abs(E - ref["effort:roll_input"])[3:]           # (the first steps start the sine from rest)
        errs.append(err.max() / np.abs(ref["effort:roll_input"]).max())
        assert np.allclose(Q, ref["deflection:right"], rtol=0, atol=1e-9)
    assert errs[1] < 5e-5                                # 0.0017 % of the peak effort at 1 ms
    assert 3.5 < errs[0] / errs[1] < 4.5


def test_a_released_coordinate_follows_the_same_path_under_position_input():
    # two inputs: run b released and a under a constant effort, record a's path; drive a by
    # that path: b moves as before, and a's effort output is the effort that made the path.  The
    # motion is violent (b turns 101 deg in 0.2 s against a stiff bushing), so both errors are
    # checked for their second order in the step
    from test_reduced import two_inputs

    model = two_inputs()
    errors = []
    for dt in (1e-3, 5e-4):
        n = round(0.2 / dt)
        free = realtime(model, dt)
        free.set_input("a", 0.3)
        path, b_free = [], []
        for _ in range(n):
            free.step()
            path.append(free.output("q:crank"))
            b_free.append(free.output("q:arm"))
        driven = realtime(model, dt, positions=["a"])
        b_driven, effort = [], []
        for v in path:
            driven.set_input("position:a", v)
            driven.step()
            b_driven.append(driven.output("q:arm"))
            effort.append(driven.output("effort:a"))
        assert np.ptp(b_free) > 100.0                     # it moves (deg)
        errors.append((np.abs(np.array(b_driven) - b_free).max(), np.abs(np.array(effort)[n // 4:] - 0.3).max()))
    (b1, e1), (b2, e2) = errors
    assert b2 < 5e-3 and e2 < 0.1 * 0.3                  # measured 0.0042 deg and 0.026 at 0.5 ms
    assert 3.5 < b1 / b2 < 4.5 and 3.5 < e1 / e2 < 4.5


def test_position_input_errors():
    model = SEED_MODEL()
    with pytest.raises(al.ModelError, match="positions.nope"):
        realtime(model, 1e-3, positions=["nope"])
    rt = realtime(model, 1e-3, positions=["roll_input"])
    with pytest.raises(al.ModelError, match="inputs.roll_input"):
        rt.set_input("roll_input", 1.0)                 # its effort is an output now
    d = model.to_dict()
    d["drivers"]["roll_input"]["force"] = {"type": "constant", "value": 1.0}
    with pytest.raises(al.ModelError, match="drivers.roll_input.force"):
        realtime(al.model_from_dict(d), 1e-3, positions=["roll_input"])


def test_a_position_input_into_a_stop_is_a_solve_error():
    # only the stick moves the ailerons: driven past an aileron's stop, nothing can keep it off;
    # the failed step leaves the simulator as it was, so that stepping on (with the input set
    # back) repeats, bit for bit, a run that never failed
    rt = realtime(SEED_MODEL(), 1e-3, positions=["roll_input"])
    with pytest.raises(SolveError, match="position inputs drive a coordinate into its stop"):
        for i in range(2000):
            before = rt.state
            rt.set_input("position:roll_input", 0.05 * i)
            rt.step()
    failed = i
    assert 0 < failed < 2000 and rt.output("q:stick") < 0.05 * failed
    assert np.array_equal(rt.state, before)
    again = realtime(SEED_MODEL(), 1e-3, positions=["roll_input"])
    for j in range(failed):
        again.set_input("position:roll_input", 0.05 * j)
        again.step()
    for sim in (rt, again):
        for v in (0.05 * (failed - 1), 0.05 * (failed - 2), 0.05 * (failed - 3)):
            sim.set_input("position:roll_input", v)
            sim.step()
    assert np.array_equal(rt.state, again.state)
    assert rt.output("effort:roll_input") == again.output("effort:roll_input")


# ---- loads along a run -------------------------------------------------------------------

def test_a_runs_loads_give_back_its_efforts():
    # the statics of d'Alembert's wrenches (aerolink loads' route) against the kernel's Kane
    # equations: a released driver's effort is its input, a driven one's what the kernel gave
    model = SEED_MODEL()
    rt = realtime(model, 1e-3)
    rt.set_input("roll_input", 3000.0)
    loads = rt.run(0.2, 10).loads.columns()
    assert np.abs(loads["effort:roll_input"] - 3000.0).max() < 1e-9 * 3000.0
    driven = realtime(model, 1e-3, positions=["roll_input"])
    res = None
    for i in range(1, 201):
        driven.set_input("position:roll_input", 5.0 - 4.0 * math.sin(math.pi * i / 200))
        res = driven.run(i * 1e-3)
        if i == 100:
            mid = res
    for r in (mid, res):
        out, loads = r.columns(), r.loads.columns()
        assert abs(loads["effort:roll_input"][-1] - out["effort:roll_input"][-1]) < 1e-9 * 2e5


def test_a_runs_rod_forces_follow_inverse_dynamics():
    # the stick on a 2 Hz, 10 deg sine by position: the rod forces along the run against inverse
    # dynamics on the exact motion (its own kinematics), to the position inputs' second order
    from aerolink.dynamics import inverse

    d = SEED_MODEL().to_dict()
    d["drivers"]["roll_input"]["motion"] = {"type": "sine", "amplitude": 10.0, "frequency": 2.0}
    moved = al.model_from_dict(d)
    rt = realtime(SEED_MODEL(), 1e-3, positions=["roll_input"])
    times = 1e-3 * np.arange(1, 501)
    rows = []
    for t in times:
        rt.set_input("position:roll_input", 10.0 * math.sin(4 * math.pi * t))
        rows.append(rt.run(t).loads.columns())
    ref = inverse(moved, times).columns()
    for rod in ("CD", "AB", "C1D1", "EF"):
        got = np.array([r[f"force:{rod}"][-1] for r in rows])
        peak = np.abs(ref[f"force:{rod}"]).max()
        # measured 8.0e-6 to 8.3e-6 of the peak (the first steps start the sine from 5 deg at rest),
        # 4x less at 0.5 ms
        assert np.abs(got - ref[f"force:{rod}"])[3:].max() < 2e-5 * peak


def test_the_loads_of_a_run_with_a_scaled_hinge_moment_are_refused():
    rt = realtime(SEED_MODEL(), 1e-3)
    rt.set_input("scale:right", 1.5)
    result = rt.run(0.01)
    with pytest.raises(al.ModelError, match="inputs.scale:right"):
        result.loads


def test_a_released_drivers_effort_output_is_the_input_held():
    # as the FMU's effort input reads back: the value set, before and after the steps it acts on
    rt = realtime(SEED_MODEL(), 1e-3)
    rt.set_input("roll_input", 5.0)
    assert rt.output("effort:roll_input") == 5.0
    assert list(rt.run(0.003).columns()["effort:roll_input"]) == [5.0] * 4


# ---- rod forces as outputs -----------------------------------------------------------------

def _rod_forces_against_the_runs_statics(rt, t_end, every=5):
    """The largest difference of the force:<rod> outputs of a run from its loads (the statics
    of d'Alembert's wrenches: an independent route), relative to each rod's peak; and the peaks."""
    r = rt.run(t_end, every)
    out, loads = r.columns(), r.loads.columns()
    rods = [x[6:] for x in rt.outputs if x.startswith("force:")]
    assert rods
    worst, peaks = 0.0, {}
    for rod in rods:
        peaks[rod] = np.abs(loads[f"force:{rod}"]).max()
        worst = max(worst, np.abs(out[f"force:{rod}"] - loads[f"force:{rod}"]).max() / peaks[rod])
    return worst, peaks, out


def test_rod_force_outputs_equal_the_statics_of_the_run_through_stop_impacts():
    # the seed's stick pushed into the right aileron's stops: virtual work along each rod's length
    # (the kernel) against the reactions of every joint (statics), at each sample; measured 1e-14
    rt = realtime(SEED_MODEL(), 1e-3)
    rt.set_input("roll_input", 2.0e5)
    worst, peaks, out = _rod_forces_against_the_runs_statics(rt, 0.6)
    assert worst < 1e-9
    assert out["deflection:right"].min() < -19.0 and min(peaks.values()) > 100.0      # on the stop; N: loaded
    rt.set_input("roll_input", -3.0e5)
    worst, _, out = _rod_forces_against_the_runs_statics(rt, 1.0)
    assert worst < 1e-9 and rt.output("force:EF") == out["force:EF"][-1]


def test_rod_force_outputs_take_a_held_stop_and_every_element():
    # the seed with every force element, a table hinge moment, a force law and a rod with lumped
    # mass; the stick held hard against a stop (the stop's multiplier holds it) at the end
    from test_reduced import seed_everything

    rt = realtime(seed_everything(), 1e-3)
    rt.set_input("roll_input", 4.0e5)
    worst, _, out = _rod_forces_against_the_runs_statics(rt, 1.5)
    assert worst < 1e-9
    assert rt._held[0] >= 0                              # resting on a stop at the end
    assert np.ptp(out["q:stick"][-20:]) == 0.0


def test_rod_force_outputs_with_position_inputs():
    rt = realtime(SEED_MODEL(), 1e-3, positions=["roll_input"])
    worst_all = 0.0
    for i in range(1, 101):
        rt.set_input("position:roll_input", 5.0 - 8.0 * math.sin(math.pi * i / 100))
        worst, *_ = _rod_forces_against_the_runs_statics(rt, i * 1e-3, 1)
        worst_all = max(worst_all, worst)
    assert worst_all < 1e-9


def test_a_driven_rods_force_is_its_drivers_effort_and_the_others_are_outputs():
    # the flap's actuator is a rod driver: its force is effort:<driver>; the push rod's output, with
    # the actuator's length a driver column of its own, equals the run's statics (0 measured)
    d = al.load(EXAMPLES / "flap.yaml").to_dict()
    for body in d["bodies"].values():
        o = body["joint"]["origin"]
        body.update(mass=2.0, com=[o[0] + 50, o[1] + 20, o[2]], inertia=[4e3, 5e3, 6e3, 0, 0, 0])
    rt = realtime(al.model_from_dict(d), 1e-3)
    cm, c = rt.dyn.cm, rt.dyn.compiled
    driven = {cm.rod_names[r] for r in cm.driver_rod if r >= 0}
    assert driven == {"actuator"} and c.rods == ("push_rod",)
    assert "force:actuator" not in rt.outputs and "effort:stroke" in rt.outputs
    rt.set_input("stroke", 100.0)
    worst, peaks, _ = _rod_forces_against_the_runs_statics(rt, 0.3)
    assert worst < 1e-9 and peaks["push_rod"] > 10.0
