"""The FMI 2.0 co-simulation FMU (aerolink.fmu) against independent routes.

- fmpy (an independent FMI implementation) validates the model description, and reads
  the variables, the GUID and the co-simulation capabilities back from it.
- The C port of the kernels against the numba kernels (aerolink._kernels.derivative),
  through ctypes on the FMU's own sources: dy/dt and the whole out buffer (Mr, Fr,
  energies, q, b, B, the multiplier) to 1e-12 of each part's largest entry, at random
  states of models with every force element, a table hinge moment, a slider, tilted
  axes, coupler and dot blocks, bushings, and k = 1, 2 and 3 (the LU solve), with a
  held coordinate too.
- The FMU simulated by fmpy over 1 s at 1 ms with driver efforts and a hinge-moment
  scale that change during the run against aerolink.realtime's rt.step() at the same
  inputs: every output to 1e-9 (of its largest value), with stop impacts on the way
  (the seed), k = 2 (two_inputs: 2e-10 measured, the LU solve's rounding against
  LAPACK's grown through a near toggle) and k = 3; reset reruns are bit-identical.
- Position inputs (inputs position:<driver>): fmpy's runs of a sampled 2 Hz, 10 deg motion of
  the seed's stick and of two_inputs' crank (its other driver under an effort input) against
  realtime(model, dt, positions=[...]) fed the same samples: every output, the driven
  driver's effort:<driver> among them, to 1e-9 (measured: to rounding, 1e-15 of the peak); a
  position driven into a stop nothing else can keep it off is an fmi2Error at the step
  aerolink.realtime raises its SolveError, the instance then going on from its last state;
  an unknown position name, or a driver by effort and by position, is refused at export.
- Rod forces (outputs force:<rod>): the C evaluation with a sample per rod equals the numba
  one to 1e-12 (and leaves the rest of out bit for bit as it was); fmpy's force:CD along a run
  into the stops equals the statics of the simulator's states (rt.run(...).loads) to 1e-9.
- Two instances of one FMU and an instance of another model's FMU in one process:
  different inputs, each equal to its own simulator run.
- fmpy's own build (CMake) compiles the FMU's sources alone into a binary that runs the
  same; a C program runs the shipped binary through dlopen, without Python.
- Bad input through the FMI API (unknown value references, NaN, a step that is not a
  multiple of dt, calls out of order, a wrong GUID, model exchange, a dead centre) gives
  fmi2Error with a logged message, never a crash; the instance then goes on from its state.
"""
import ctypes
import shutil
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from test_dynamics import crank_rocker
from test_reduced import seed_everything, two_inputs

import aerolink as al
from aerolink import _layout as layout
from aerolink.reduced import SINGULAR
from aerolink import fmu
from aerolink.dynamics import Dynamics
from aerolink.realtime import realtime

pytestmark = [pytest.mark.skipif(fmu.compiler() is None, reason="no C compiler (cc or gcc) to build an FMU with"),
              pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the tests read binaries/linux64")]
fmpy = pytest.importorskip("fmpy", reason="fmpy (an independent FMI implementation) validates the FMU")
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2StepFinishedTYPE,
)

ROOT = Path(__file__).resolve().parents[1]


def seed():
    """The seed with masses, hinge moments and stops 20 up / 15 down (examples/aileron.yaml)."""
    return al.load(ROOT / "examples" / "aileron.yaml")


def seed_all_elements():
    """test_reduced's seed with every force element, without the stick's force law (an FMU
    takes the efforts as inputs), and a mass balance on a fixed joint on the right aileron
    (a fixed block of the closed form)."""
    d = seed_everything().to_dict()
    del d["drivers"]["roll_input"]["force"]
    d["bodies"]["balance"] = {"joint": {"type": "fixed", "parent": "aileron_r"}, "mass": 0.6,
                              "com": [560, 2580, 10], "inertia": [50, 60, 70, 1, 2, 3]}
    return al.model_from_dict(d)


def four_bar_compliant():
    return al.load(ROOT / "examples" / "iftomm" / "a02_four_bar_compliant.yaml")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """name -> (model, path of its FMU, unzipped folder); built on first use."""
    folder = tmp_path_factory.mktemp("fmu")
    cache = {}

    def get(name, make, inputs=None):
        if name not in cache:
            path = fmu.export(make(), folder / f"{name}.fmu", inputs=inputs)
            unzipped = folder / name
            with zipfile.ZipFile(path) as z:
                z.extractall(unzipped)
            cache[name] = make(), path, unzipped
        return cache[name]

    return get


# ---- the model description --------------------------------------------------------------


def test_fmpy_validates_the_description(exported):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    model, path, unzipped = exported("seed", seed)
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == "seed" and md.modelExchange is None
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    rt = realtime(model, 1e-3)
    by = {v.name: v for v in md.modelVariables}
    assert by["dt"].causality == "parameter" and by["dt"].variability == "fixed" and float(by["dt"].start) == 1e-3
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    assert inputs == ["effort:roll_input", "scale:right", "scale:left"]
    assert [float(by[n].start) for n in inputs] == [0.0, 1.0, 1.0]
    assert all(by[n].variability == "continuous" for n in inputs)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == [n for n in rt.outputs if not n.startswith("effort:")]      # the simulator's outputs
    assert [u.variable.name for u in md.outputs] == outputs
    assert (unzipped / "binaries" / "linux64" / "seed.so").is_file()
    sources = {p.name for p in (unzipped / "sources").iterdir()}
    assert {"aerolink_kernel.c", "fmi2_aerolink.c", "model_data.c", "fmi2Functions.h"} <= sources
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert sorted(listed) == sorted(s for s in sources if s.endswith(".c"))
    assert md.guid in (unzipped / "sources" / "model_data.c").read_text()


def test_inputs_and_outputs_can_be_picked(tmp_path):
    from fmpy import read_model_description

    path = fmu.export(seed(), tmp_path / "seed.fmu", dt=2e-3, inputs=["scale:left"],
                      outputs="deflection:right, energy.kinetic")
    md = read_model_description(str(path))
    assert [(v.name, v.causality) for v in md.modelVariables] == [
        ("dt", "parameter"), ("scale:left", "input"), ("deflection:right", "output"), ("energy.kinetic", "output")]
    assert float(md.modelVariables[0].start) == 2e-3 and md.defaultExperiment.stepSize == "0.002"


def test_a_rod_force_output_equals_the_statics_of_the_same_run(tmp_path):
    # the stick pushed into a stop by its effort input; fmpy's force:CD against the reactions of
    # every joint at the simulator's states (rt.run(...).loads, statics of d'Alembert's wrenches)
    path = fmu.export(seed(), tmp_path / "seed.fmu", outputs="deflection:right, force:CD")
    md = fmpy.read_model_description(str(path))
    assert [v.name for v in md.modelVariables if v.causality == "output"] == ["deflection:right", "force:CD"]
    table = np.array([(0.0, 2.0e5), (2.0, 2.0e5)], dtype=[("time", float), ("effort:roll_input", float)])
    got = fmpy.simulate_fmu(str(path), stop_time=0.5, output_interval=1e-3, input=table,
                            output=["deflection:right", "force:CD"])
    rt = realtime(seed(), 1e-3)
    rt.set_input("roll_input", 2.0e5)
    loads = rt.run(0.5).loads.columns()
    peak = np.abs(loads["force:CD"]).max()
    assert got["deflection:right"].min() < -19.0 and peak > 1e3     # N: on the stop, loaded
    assert np.abs(got["force:CD"] - loads["force:CD"]).max() <= 1e-9 * peak


@pytest.mark.parametrize("kwargs, location, text", [
    ({"dt": 0.0}, "dt", "positive"), ({"dt": float("nan")}, "dt", "positive"), ({"dt": "1e-3"}, "dt", "positive"),
    ({"inputs": ["effort:nothing"]}, "inputs", "unknown input 'effort:nothing'"),
    ({"outputs": ["q:wing"]}, "outputs", "unknown output 'q:wing'"),
    ({"outputs": ["force:wing"]}, "outputs", "unknown output 'force:wing'.*force:AB"),
    ({"inputs": ["position:nope"]}, "inputs", "unknown input 'position:nope'"),
    ({"inputs": "position:roll_input, effort:roll_input"}, "inputs", "by its effort or by its position, not both"),
    ({"outputs": ["effort:roll_input"]}, "outputs", "ask for position:roll_input among the inputs"),
])
def test_bad_arguments_are_model_errors(tmp_path, kwargs, location, text):
    with pytest.raises(al.ModelError, match=text) as e:
        fmu.export(seed(), tmp_path / "x.fmu", **kwargs)
    assert e.value.location == location and "\n" not in str(e.value)


def test_a_model_on_the_general_route_is_refused(tmp_path):
    with pytest.raises(al.ModelError, match="needs the general \\(Newton\\) route") as e:
        fmu.export(al.load(ROOT / "examples" / "iftomm" / "a03_andrews.yaml"), tmp_path / "x.fmu")
    assert e.value.location == "constraints" and not (tmp_path / "x.fmu").exists()


def test_a_force_law_is_refused(tmp_path):
    with pytest.raises(al.ModelError, match="input effort:roll_input") as e:
        fmu.export(seed_everything(), tmp_path / "x.fmu")
    assert e.value.location == "drivers.roll_input.force"


def test_no_compiler_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    with pytest.raises(al.ModelError, match="no C compiler found") as e:
        fmu.export(seed(), tmp_path / "x.fmu")
    assert "\n" not in str(e.value) and not (tmp_path / "x.fmu").exists()


# ---- the C kernels against the numba kernels --------------------------------------------


KERNEL_MODELS = {"seed_all_elements": seed_all_elements, "two_inputs": two_inputs,
                 "cardan_rack": lambda: al.load(ROOT / "examples" / "cardan_rack.yaml"),
                 "four_bar_compliant": four_bar_compliant}


def c_kernel(unzipped, target):
    """The FMU's sources built with the kernel's functions visible, for ctypes."""
    lib = ctypes.CDLL(str(fmu.build(unzipped / "sources", target, hidden=False)))
    lib.al_work_new.restype = ctypes.c_void_p
    lib.al_work_new.argtypes = [ctypes.c_void_p]
    lib.al_work_free.argtypes = [ctypes.c_void_p]
    d = ctypes.POINTER(ctypes.c_double)
    lib.al_derivative.restype = ctypes.c_int64
    lib.al_derivative.argtypes = [ctypes.c_void_p, ctypes.c_void_p, d, d, d, ctypes.c_int64, d, d]
    return lib, ctypes.addressof(ctypes.c_char.in_dll(lib, "AL_MODEL"))


def c_rods_model(lib):
    """AL_MODEL_RODS: the model with a driver column more per rod of Compiled.rods."""
    return ctypes.addressof(ctypes.c_char.in_dll(lib, "AL_MODEL_RODS"))


def ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


@pytest.mark.parametrize("name", list(KERNEL_MODELS))
def test_c_derivative_equals_the_numba_kernel(exported, tmp_path, name):
    model, _, unzipped = exported(name, KERNEL_MODELS[name])
    c = Dynamics(model).compiled
    k, n = c.k, c.n
    lib, model_ptr = c_kernel(unzipped, tmp_path / "kernel.so")
    work = lib.al_work_new(model_ptr)
    rods_ptr = c_rods_model(lib)
    work_rods = lib.al_work_new(rods_ptr)
    out_rods = np.zeros(c.out.shape[0] + len(c.rods))
    assert work and work_rods
    rng = np.random.default_rng(5)
    out = np.zeros_like(c.out)
    checked = 0
    fo = c.FO[layout.DRIVEN]
    try:
        for trial in range(18):
            y = np.concatenate([rng.normal(scale=0.03, size=k), rng.normal(scale=2.0, size=k), rng.normal(size=2)])
            fext = rng.normal(scale=10.0, size=k)
            # from trial 9 on, the first driver is moved by position (its acceleration given; with
            # k = 1 nothing is left to hold a stop)
            held = -1 if trial % 3 or (trial >= 9 and k == 1) else trial % k
            c.DF[fo:fo + 2] = (1.0, rng.normal(scale=50.0)) if trial >= 9 else (0.0, 0.0)
            if trial >= 9:
                fext[0] = 0.0
            c.out[:] = 0.0
            c.derivative(y, fext, -1)          # both continue from the same configuration
            out[:] = c.out
            try:
                want = c.derivative(y, fext, held).copy()
            except al.SolveError:                 # a stop held on what only the position moves
                want = None
            status = lib.al_derivative(model_ptr, work, ptr(c.DF), ptr(y), ptr(fext), held, ptr(out),
                                       ptr(yd := np.zeros(2 * k + 2)))
            if want is None:                      # AL_SINGULAR (aerolink_kernel.h) is -2
                assert c.status == SINGULAR and status == -2
                continue
            assert status == c.status
            if status >= 0:
                continue
            checked += 1
            parts = {"Mr": slice(0, k * k), "Fr": slice(k * k, k * k + k), "energies": slice(k * k + k, k * k + k + 4),
                     "q": slice(k * k + k + 4, k * k + k + 4 + n), "b": slice(k * k + k + 4 + n, k * k + k + 4 + 2 * n),
                     "B": slice(k * k + k + 4 + 2 * n, k * k + k + 4 + 2 * n + k * n),
                     "efforts": slice(k * k + k + 4 + 2 * n + k * n, -2), "multiplier": slice(-2, -1)}
            for part, s in parts.items():
                scale = max(np.abs(c.out[s]).max(), 1e-300)
                assert np.abs(out[s] - c.out[s]).max() <= 1e-12 * scale, (part, out[s], c.out[s])
            scale = np.maximum(np.abs(want).max(), 1e-300)
            assert np.abs(yd - want).max() <= 1e-12 * scale
            if c.rods:                            # the rods' forces, each from a sample of its own
                qo = k * k + k + 4
                out_rods[qo:qo + n] = out[qo:qo + n]
                assert lib.al_derivative(rods_ptr, work_rods, ptr(c.DF), ptr(y), ptr(fext), held, ptr(out_rods),
                                         ptr(np.zeros(2 * k + 2))) == -1
                force = c.rod_forces(y, fext, held, c.DF)
                e = qo + 2 * n + k * n + k
                assert np.abs(out_rods[e:e + len(c.rods)] - force).max() <= 1e-12 * np.abs(force).max()
                assert np.array_equal(out_rods[:e], out[:e])      # the extra samples change nothing else
    finally:
        lib.al_work_free(work)
        lib.al_work_free(work_rods)
    assert checked >= 12


# ---- fmpy runs against the fixed-step simulator ------------------------------------------


def rt_run(model, changes, t_end, dt=1e-3):
    """aerolink.realtime with inputs {time: {name: value}} applied from the first step that
    starts at or after that time; the outputs at the start (at the first inputs: a rod's
    force takes its efforts at once) and after each step, as {name: (N + 1,)}."""
    rt = realtime(model, dt)
    names = [x for x in rt.outputs if not x.startswith("effort:")]
    pending = sorted(changes.items())

    def apply(t):
        while pending and pending[0][0] <= t:
            for key, value in pending.pop(0)[1].items():
                rt.set_input(key.removeprefix("effort:"), value)

    apply(0.0)
    rows = [[rt.output(x) for x in names]]
    for i in range(round(t_end / dt)):
        apply(i * dt)
        rt.step()
        rows.append([rt.output(x) for x in names])
    return {x: np.array(col) for x, col in zip(names, zip(*rows))}


def fmpy_input(changes, t_end, dt=1e-3):
    """fmpy's input table for {time: {name: value}} (times on communication points): each
    value held from its time on, ramped over the step before (a jump would be an event,
    where fmpy shortens the communication step), so that fmpy's interpolation at the
    communication points gives the held values."""
    names = sorted({key for values in changes.values() for key in values})
    held = {key: (1.0 if key.startswith("scale:") else 0.0) for key in names}
    rows = []
    for t, values in sorted(changes.items()):
        if t > 0:
            rows.append((t - dt, *[held[x] for x in names]))
        held |= values
        rows.append((t, *[held[x] for x in names]))
    rows.append((t_end + 1.0, *[held[x] for x in names]))
    return np.array(rows, dtype=[("time", float)] + [(x, float) for x in names])


RUNS = {
    # the stick pushed into the right aileron's stops and back (stop impacts), and the
    # dynamic pressure changing on one side
    "seed": (seed, {0.0: {"effort:roll_input": 2.0e5}, 0.3: {"scale:left": 1.8},
                    0.45: {"effort:roll_input": -3.0e5}, 0.8: {"effort:roll_input": 0.0, "scale:right": 0.4}}),
    "seed_all_elements": (seed_all_elements, {0.0: {"effort:roll_input": 5.0e4}, 0.5: {"scale:left": 0.5}}),
    "two_inputs": (two_inputs, {0.0: {"effort:a": 2.0, "effort:b": -0.5}, 0.6: {"effort:b": 1.0}}),
    # k = 3: one driver and two coordinates the drivers leave free (no effort inputs)
    "four_bar_compliant": (four_bar_compliant, {0.0: {"effort:swing": 5.0}, 0.5: {"effort:swing": -5.0}}),
}


@pytest.mark.parametrize("name", list(RUNS))
def test_fmpy_run_equals_the_fixed_step_simulator(exported, name):
    make, changes = RUNS[name]
    model, path, _ = exported(name, make)
    want = rt_run(model, changes, 1.0)
    got = fmpy.simulate_fmu(str(path), stop_time=1.0, output_interval=1e-3, input=fmpy_input(changes, 1.0),
                            output=list(want))
    assert len(got) == 1001 and np.allclose(got["time"], np.arange(1001) * 1e-3, rtol=0, atol=1e-12)
    for key, values in want.items():
        scale = max(np.abs(values).max(), 1e-12)
        assert np.abs(got[key] - values).max() <= 1e-9 * scale, key
    inputs = [v.name for v in fmpy.read_model_description(str(path)).modelVariables if v.causality == "input"]
    assert inputs == [f"effort:{x}" if not x.startswith("scale:") else x for x in realtime(model, 1e-3).inputs]
    if name == "seed":                          # the stops acted: the dissipated energy is the impacts'
        assert want["energy.dissipated"][-1] > 0.0
        assert want["deflection:right"].max() > 15.0 - 0.5 and want["deflection:right"].min() < -20.0 + 0.5


# ---- position inputs ----------------------------------------------------------------------


def raised_cosine(start, amplitude, t):
    """A 2 Hz motion from start, at rest there, to start + amplitude and back."""
    return start + 0.5 * amplitude * (1.0 - np.cos(4.0 * np.pi * t))


POSITION_RUNS = {
    # the seed's stick from its initial 5 deg to -5 deg and back, twice in 0.5 s
    "seed_position": (seed, ["position:roll_input"],
                      lambda t: {"position:roll_input": raised_cosine(5.0, -10.0, t)}),
    # k = 2: the crank a driven 10 deg, the arm b released under an effort that changes
    "two_inputs_position": (two_inputs, ["position:a", "effort:b"],
                            lambda t: {"position:a": raised_cosine(0.0, 10.0, t),
                                       "effort:b": np.where(t < 0.25, -0.5, 1.0)}),
}


def rt_samples(model, positions, signals, n, dt=1e-3):
    """aerolink.realtime with positions, each input set to its sample at t before the step
    from t; the outputs at the start (evaluated at the first samples, as an FMU's after its
    initialization with them) and after each step, as {name: (n + 1,)}."""
    rt = realtime(model, dt, positions=positions)

    def feed(t):
        for key, value in signals(t).items():
            rt.set_input(key.removeprefix("effort:"), float(value))

    feed(0.0)
    rt.reset()                                  # the start's evaluation at the efforts of t = 0
    rows = [[rt.output(x) for x in rt.outputs]]
    for i in range(n):
        feed(i * dt)
        rt.step()
        rows.append([rt.output(x) for x in rt.outputs])
    return {x: np.array(col) for x, col in zip(rt.outputs, zip(*rows))}


@pytest.mark.parametrize("name", list(POSITION_RUNS))
def test_fmpy_run_with_position_inputs_equals_the_fixed_step_simulator(exported, name):
    from fmpy.validation import validate_fmu

    make, inputs, signals = POSITION_RUNS[name]
    model, path, _ = exported(name, make, inputs)
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    by = {v.name: v for v in md.modelVariables}
    driven = [x.removeprefix("position:") for x in inputs if x.startswith("position:")]
    assert [v.name for v in md.modelVariables if v.causality == "input"] == inputs
    n, dt = 500, 1e-3
    times = dt * np.arange(n + 1)
    table = np.array([(t, *signals(t).values()) for t in [*times, times[-1] + 1.0]],
                     dtype=[("time", float)] + [(x, float) for x in signals(0.0)])
    want = rt_samples(model, driven, signals, n, dt)
    for d in driven:                            # the input starts where the driver is; its effort an output
        p = by[f"position:{d}"]
        assert p.causality == "input" and p.variability == "continuous"
        assert abs(float(p.start) - want[f"q:{model.drivers[d].coordinate or d}"][0]) <= 1e-12
        assert by[f"effort:{d}"].causality == "output"
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outputs == [x for x in want if not (x.startswith("effort:") and x[7:] not in driven)]
    got = fmpy.simulate_fmu(str(path), stop_time=n * dt, output_interval=dt, input=table, output=outputs)
    assert len(got) == n + 1 and np.allclose(got["time"], times, rtol=0, atol=1e-12)
    for key in outputs:                         # measured: 7.6e-15 (seed), 0 (two_inputs)
        scale = max(np.abs(want[key]).max(), 1e-12)
        assert np.abs(got[key] - want[key]).max() <= 1e-9 * scale, key
    for d in driven:                            # the motion took an effort
        assert np.abs(want[f"effort:{d}"]).max() > 0.0


def test_a_position_input_into_a_stop_is_an_fmi_error(exported):
    """test_realtime's case: the seed's stick ramped by position until the right aileron passes
    its stop, which only the stick moves: fmi2Error at the step realtime stops at, logged,
    and the instance goes on from the last good state."""
    _, path, unzipped = exported("seed_position", seed, ["position:roll_input"])
    rt = realtime(seed(), 1e-3, positions=["roll_input"])
    log = Logged()
    s, vr = open_instance(path, unzipped, "stop", log)
    failed = None
    try:
        start(s)
        for i in range(2000):
            s.setReal([vr["position:roll_input"]], [0.05 * i])
            before = s.getReal([vr["q:stick"], vr["qd:stick"], vr["effort:roll_input"]])
            try:
                s.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
            except FMICallException:
                failed = i
                break
        assert failed is not None and log.messages[-1][0] == 3
        assert any("the position inputs drive a coordinate into its stop, and no released coordinate can keep it "
                   "there" in m for _, m in log.messages)
        assert s.getReal([vr["q:stick"], vr["qd:stick"], vr["effort:roll_input"]]) == before
        s.setReal([vr["position:roll_input"]], [0.05 * (failed - 1)])     # back where it was: it goes on
        s.doStep(currentCommunicationPoint=failed * 1e-3, communicationStepSize=1e-3)
        assert abs(s.getReal([vr["q:stick"]])[0] - 0.05 * (failed - 1)) < 1e-9
    finally:
        s.terminate()
        s.freeInstance()
    with pytest.raises(al.SolveError, match="position inputs drive a coordinate into its stop"):
        for i in range(2000):
            rt.set_input("position:roll_input", 0.05 * i)
            rt.step()
    assert rt.steps == failed                  # the same step fails
    assert abs(rt.output("q:stick") - before[0]) <= 1e-9 * abs(before[0])


# ---- instances, and the FMI API's errors ------------------------------------------------


class Logged:
    """fmi2 callbacks that keep the logged messages."""

    def __init__(self):
        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks.stepFinished = fmi2StepFinishedTYPE()
        self.callbacks.componentEnvironment = None


def open_instance(path, unzipped, name, log=None):
    from fmpy import read_model_description

    md = read_model_description(str(path))
    s = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipped), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate(callbacks=None if log is None else log.callbacks)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr


def start(s):
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()


def test_instances_are_independent(exported):
    _, path, unzipped = exported("seed", seed)
    _, path2, unzipped2 = exported("two_inputs", two_inputs)
    a, vr = open_instance(path, unzipped, "a")
    b, _ = open_instance(path, unzipped, "b")
    c, vr2 = open_instance(path2, unzipped2, "c")
    try:
        for s in (a, b, c):
            start(s)
        a.setReal([vr["effort:roll_input"]], [4.0e4])
        b.setReal([vr["effort:roll_input"]], [-4.0e4])
        b.setReal([vr["scale:right"]], [0.5])
        c.setReal([vr2["effort:a"], vr2["effort:b"]], [2.0, -0.5])
        qa, qb, qc = [], [], []
        for i in range(300):                    # interleaved
            for s in (a, b, c):
                s.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
            qa.append(a.getReal([vr["q:stick"]])[0])
            qb.append(b.getReal([vr["q:stick"]])[0])
            qc.append(c.getReal([vr2["q:crank"]])[0])
    finally:
        for s in (a, b, c):
            s.terminate()
            s.freeInstance()
    want_a = rt_run(seed(), {0.0: {"effort:roll_input": 4.0e4}}, 0.3)["q:stick"][1:]
    want_b = rt_run(seed(), {0.0: {"effort:roll_input": -4.0e4, "scale:right": 0.5}}, 0.3)["q:stick"][1:]
    want_c = rt_run(two_inputs(), {0.0: {"effort:a": 2.0, "effort:b": -0.5}}, 0.3)["q:crank"][1:]
    for got, want in ((qa, want_a), (qb, want_b), (qc, want_c)):
        assert np.abs(np.array(got) - want).max() <= 1e-9 * np.abs(want).max()
    assert np.abs(want_a - want_b).max() > 1.0        # deg: the inputs made a difference


def test_a_communication_step_of_several_fixed_steps(exported):
    _, path, unzipped = exported("seed", seed)
    s, vr = open_instance(path, unzipped, "multi")
    try:
        start(s)
        s.setReal([vr["effort:roll_input"]], [2.0e5])
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.05)     # 50 steps of dt
        got = s.getReal([vr["q:stick"], vr["energy.kinetic"]])
    finally:
        s.terminate()
        s.freeInstance()
    want = rt_run(seed(), {0.0: {"effort:roll_input": 2.0e5}}, 0.05)
    assert abs(got[0] - want["q:stick"][-1]) <= 1e-9 * abs(want["q:stick"][-1])
    assert abs(got[1] - want["energy.kinetic"][-1]) <= 1e-9 * abs(want["energy.kinetic"][-1])


def test_bad_calls_are_fmi_errors_and_the_instance_goes_on(exported):
    _, path, unzipped = exported("seed", seed)
    log = Logged()
    s, vr = open_instance(path, unzipped, "bad", log)
    try:
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)    # not initialized
        start(s)
        bad = [
            lambda: s.setReal([10**6], [1.0]),                                  # no such variable
            lambda: s.getReal([len(vr)]),
            lambda: s.setReal([vr["effort:roll_input"]], [float("nan")]),
            lambda: s.setReal([vr["scale:left"]], [float("inf")]),
            lambda: s.setReal([vr["q:stick"]], [1.0]),                          # an output
            lambda: s.setReal([vr["dt"]], [2e-3]),                              # fixed once initialized
            lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.5e-3),   # not a multiple
            lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.0),
            lambda: s.doStep(currentCommunicationPoint=0.0, communicationStepSize=-1e-3),
            lambda: s.getInteger([0]),
            lambda: s.getFMUstate(),
        ]
        for i, call in enumerate(bad):
            n = len(log.messages)
            with pytest.raises(FMICallException):
                call()
            assert len(log.messages) > n and log.messages[-1][0] == 3, i      # fmi2Error, logged
        assert any("unknown value reference 1000000" in m for _, m in log.messages)
        assert any("not a finite number" in m for _, m in log.messages)
        assert any("not a multiple of dt" in m for _, m in log.messages)
        s.setReal([vr["effort:roll_input"]], [1e300])                          # finite, but far too large
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert log.messages[-1][0] == 3 and "the state stays at" in log.messages[-1][1]
        # the rejected calls changed nothing: the run equals a clean one
        s.setReal([vr["effort:roll_input"]], [1.0e5])
        for i in range(100):
            s.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
        got = s.getReal([vr["q:stick"]])[0]
    finally:
        s.terminate()
        s.freeInstance()
    want = rt_run(seed(), {0.0: {"effort:roll_input": 1.0e5}}, 0.1)["q:stick"][-1]
    assert abs(got - want) <= 1e-9 * abs(want)


def test_a_wrong_guid_or_model_exchange_is_refused(exported):
    from fmpy import read_model_description

    _, path, unzipped = exported("seed", seed)
    md = read_model_description(str(path))
    log = Logged()
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=str(unzipped),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(callbacks=log.callbacks)
    assert "GUID" in log.messages[-1][1]
    s.freeLibrary()
    lib = ctypes.CDLL(str(unzipped / "binaries" / "linux64" / "seed.so"))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    assert lib.fmi2Instantiate(b"x", 0, md.guid.encode(), b"", ctypes.byref(log.callbacks), 0, 0) is None
    assert "co-simulation only" in log.messages[-1][1]


def test_a_dead_centre_is_an_fmi_error_and_keeps_the_state(exported):
    """test_realtime's case: test_dynamics' crank-rocker with the rocker as the independent
    coordinate, thrown at 300 rad/s, passes within a few steps the extreme the crank can
    follow (crank and coupler in line), a dead centre of the coupler."""
    def thrown():
        d = crank_rocker().to_dict()
        d["drivers"]["drive"]["coordinate"] = "rocker"
        d["initial"] = {"rocker": {"q": 0.0, "qd": 300.0}}
        return al.model_from_dict(d)

    _, path, unzipped = exported("thrown", thrown)
    log = Logged()
    s, vr = open_instance(path, unzipped, "dc", log)
    try:
        start(s)
        t, failed = 0.0, False
        for _ in range(100):
            before = s.getReal([vr["q:crank"], vr["qd:rocker"]])
            try:
                s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            except FMICallException:
                failed = True
                break
            t += 1e-3
        assert failed and 0.0 < t < 0.01
        assert any("dead centre" in m for _, m in log.messages)
        assert s.getReal([vr["q:crank"], vr["qd:rocker"]]) == before      # the state of the last good step
        with pytest.raises(FMICallException):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
    finally:
        s.terminate()
        s.freeInstance()


def test_reset_reruns_bit_identically_and_equal_inputs_give_equal_instances(exported):
    _, path, unzipped = exported("seed", seed)
    a, vr = open_instance(path, unzipped, "a")
    b, _ = open_instance(path, unzipped, "b")
    out = [vr[x] for x in ("q:stick", "qd:aileron_r", "energy.kinetic", "energy.dissipated")]

    def run(s):
        start(s)
        rows = []
        for i in range(400):
            s.setReal([vr["effort:roll_input"]], [2.0e5 if i < 200 else -2.0e5])
            s.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
            rows.append(s.getReal(out))
        return np.array(rows)

    try:
        first = run(a)
        a.reset()
        again = run(a)
        other = run(b)
    finally:
        for s in (a, b):
            s.terminate()
            s.freeInstance()
    assert first[-1, 3] > 0.0                          # through stop impacts
    assert (first == again).all() and (first == other).all()


def test_dt_is_a_parameter_before_initialization(exported):
    model, path, unzipped = exported("seed", seed)
    s, vr = open_instance(path, unzipped, "dt")
    try:
        s.setReal([vr["dt"]], [2e-3])
        start(s)
        s.setReal([vr["effort:roll_input"]], [1.0e5])
        for i in range(50):
            s.doStep(currentCommunicationPoint=i * 2e-3, communicationStepSize=2e-3)
        got = s.getReal([vr["q:stick"], vr["dt"]])
    finally:
        s.terminate()
        s.freeInstance()
    want = rt_run(model, {0.0: {"effort:roll_input": 1.0e5}}, 0.1, dt=2e-3)["q:stick"][-1]
    assert got[1] == 2e-3 and abs(got[0] - want) <= 1e-9 * abs(want)


DRIVER = r"""
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include "fmi2Functions.h"
static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...) {
    (void)e; (void)n; (void)s; (void)c; fprintf(stderr, "%s\n", m);
}
int main(int argc, char **argv) {
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) return 3;
    fmi2Component (*inst)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean,
                          fmi2Boolean) = dlsym(lib, "fmi2Instantiate");
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real)
        = dlsym(lib, "fmi2SetupExperiment");
    fmi2Status (*enter)(fmi2Component) = dlsym(lib, "fmi2EnterInitializationMode");
    fmi2Status (*leave)(fmi2Component) = dlsym(lib, "fmi2ExitInitializationMode");
    fmi2Status (*set)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]) = dlsym(lib, "fmi2SetReal");
    fmi2Status (*get)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]) = dlsym(lib, "fmi2GetReal");
    fmi2Status (*step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) = dlsym(lib, "fmi2DoStep");
    void (*release)(fmi2Component) = dlsym(lib, "fmi2FreeInstance");
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = inst("c", fmi2CoSimulation, argv[2], "", &cb, 0, 0);
    if (!c || setup(c, 0, 0.0, 0.0, 0, 0.0) || enter(c) || leave(c)) return 4;
    fmi2ValueReference u = atoi(argv[3]), y = atoi(argv[4]);
    fmi2Real v = atof(argv[5]), q;
    if (set(c, &u, 1, &v)) return 5;
    for (int i = 0; i < 200; i++)
        if (step(c, i * 1e-3, 1e-3, 1)) return 6;
    if (get(c, &y, 1, &q)) return 7;
    printf("%.17g\n", q);
    release(c);
    return 0;
}
"""


def test_the_binary_runs_from_c_without_python(exported, tmp_path):
    """A C program loads binaries/linux64/seed.so with dlopen and steps it: no Python in
    the process (the library's dynamic dependencies are C and the maths library only)."""
    import subprocess

    from fmpy import read_model_description

    model, path, unzipped = exported("seed", seed)
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    so = unzipped / "binaries" / "linux64" / "seed.so"
    (tmp_path / "main.c").write_text(DRIVER)
    exe = tmp_path / "main"
    subprocess.run([fmu.compiler(), "-O2", "-std=c11", "-I", str(unzipped / "sources"), "-o", str(exe),
                    str(tmp_path / "main.c"), "-ldl"], check=True)
    done = subprocess.run([str(exe), str(so), md.guid, str(vr["effort:roll_input"]), str(vr["q:stick"]), "1e5"],
                          check=False, capture_output=True, text=True, timeout=60, env={})
    assert done.returncode == 0, done.stderr
    want = rt_run(model, {0.0: {"effort:roll_input": 1.0e5}}, 0.2)["q:stick"][-1]
    assert abs(float(done.stdout) - want) <= 1e-9 * abs(want)
    needed = subprocess.run(["readelf", "-d", str(so)], check=True, capture_output=True, text=True).stdout
    libs = {line.split("[")[1].split("]")[0] for line in needed.splitlines() if "(NEEDED)" in line}
    assert libs <= {"libm.so.6", "libc.so.6"} and not any("python" in x for x in libs)


def test_path_and_identifier_are_checked(tmp_path):
    from fmpy import read_model_description

    path = fmu.export(seed(), tmp_path / "staged.tmp", identifier="seed_v2")
    assert read_model_description(str(path)).coSimulation.modelIdentifier == "seed_v2"
    assert "binaries/linux64/seed_v2.so" in zipfile.ZipFile(path).namelist()
    for kwargs, location in (({"path": tmp_path / "x.zip"}, "path"), ({"path": tmp_path / "no" / "x.fmu"}, "path"),
                             ({"path": tmp_path / "x.fmu", "identifier": "2 bad"}, "identifier")):
        with pytest.raises(al.ModelError) as e:
            fmu.export(seed(), **kwargs)
        assert e.value.location == location


@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy builds FMU sources with CMake")
def test_fmpy_builds_the_sources_alone(exported, tmp_path):
    """The sources/ of the FMU, without its binary, built by fmpy's own build (CMake, its
    compiler flags), run as the shipped binary does."""
    from fmpy.build import build_platform_binary

    model, path, _ = exported("seed", seed)
    folder = tmp_path / "seed"
    with zipfile.ZipFile(path) as z:
        z.extractall(folder, [n for n in z.namelist() if not n.startswith("binaries/")])
    (tmp_path / "build").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "build")
    assert (folder / "binaries" / "linux64" / "seed.so").is_file()
    changes = {0.0: {"effort:roll_input": 1.5e5}}
    want = rt_run(model, changes, 0.3)
    got = fmpy.simulate_fmu(str(folder), stop_time=0.3, output_interval=1e-3, input=fmpy_input(changes, 0.3),
                            output=["q:stick", "energy.kinetic"])
    for key in ("q:stick", "energy.kinetic"):
        assert np.abs(got[key] - want[key]).max() <= 1e-9 * np.abs(want[key]).max()


def test_the_command_line_writes_the_fmu_and_refuses_in_one_line(tmp_path, capsys):
    import zipfile

    from aerolink.cli import main

    out = tmp_path / "seed-v2.fmu"                       # the identifier: the file's stem made a C name
    assert main(["fmu", str(ROOT / "examples" / "aileron.yaml"), "-o", str(out), "--dt", "0.002"]) == 0
    with zipfile.ZipFile(out) as z:
        assert {"modelDescription.xml", "binaries/linux64/seed_v2.so"} <= set(z.namelist())
    md = fmpy.read_model_description(str(out))
    assert md.coSimulation.modelIdentifier == "seed_v2"
    assert [v.start for v in md.modelVariables if v.name == "dt"] == ["0.002"]
    capsys.readouterr()
    assert main(["fmu", str(ROOT / "examples" / "cessna_aileron.yaml"), "-o", str(tmp_path / "c.fmu")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "general (Newton) route" in err and not (tmp_path / "c.fmu").exists()
