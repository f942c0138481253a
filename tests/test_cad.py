"""STEP geometry (aerolink.cad) against closed forms, on files built with gmsh (tests/stepfiles.py).

- Bores and pins: a plate with two bores at known centres and radii, a block with a tilted
  bore along (1, 2, 2) / 3, a pin, and a box with a filleted edge (a quarter cylinder: not
  a bore): each found to 1e-9 (centre, axis, radius, length), kinds right, the fillet not listed.
- Mass properties from the B-rep's volume integrals: a box, a cylinder and a box minus a
  cylinder against the closed forms and the parallel-axis theorem, to 1e-9 relative; a box
  turned 30 deg about (1, 1, 1) gives R diag(I) R^T, the products of inertia in the model's
  convention (the tensor's entries, Ixy = -integral x y dm), to 1e-9.
- Units: the same plate written in metres and in inches gives the same holes and mass
  properties in mm (1e-9); a model in metres takes a file in mm.
- Through the model file: bodies.<b>.geometry with a density gives the body's mass, com and
  inertia; an explicit mass wins; check prints and check --json gives mass_properties with
  their sources.
- Bad files (not STEP, empty, no solids, a solid out of range or not named, a 100 MB file,
  the extra not installed): one line, exit 2.
"""
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

import aerolink as al
from aerolink import cad
from aerolink.cli import main

pytest.importorskip("OCP", reason="the CAD extra (cadquery-ocp) is not installed")
stepfiles = pytest.importorskip("stepfiles", reason="gmsh builds the test files")

ROOT = Path(__file__).resolve().parents[1]
TILT = np.array([0.0, math.sin(math.radians(30)), math.cos(math.radians(30))])


def plate(occ, s):
    """A 100 x 60 x 10 plate with bores r 4 at (20, 20) and r 6 at (70, 40); a pin r 5, 30 long
    along y from (200, 0, 0); a 40 x 40 x 40 block at x = 300 with a bore r 3 along TILT (30 deg
    from z in the y z plane) through its centre; a 20 x 20 x 20 box with one edge filleted r 4."""
    b = occ.addBox(0, 0, 0, 100 * s, 60 * s, 10 * s)
    h1 = occ.addCylinder(20 * s, 20 * s, -1 * s, 0, 0, 12 * s, 4 * s)
    h2 = occ.addCylinder(70 * s, 40 * s, -1 * s, 0, 0, 12 * s, 6 * s)
    occ.cut([(3, b)], [(3, h1), (3, h2)])
    occ.addCylinder(200 * s, 0, 0, 0, 30 * s, 0, 5 * s)
    blk = occ.addBox(300 * s, 0, 0, 40 * s, 40 * s, 40 * s)
    c = np.array([320.0, 20.0, 20.0])
    start = (c - 60 * TILT) * s
    bore = occ.addCylinder(*start, *(120 * TILT * s), 3 * s)
    occ.cut([(3, blk)], [(3, bore)])
    fb = occ.addBox(400 * s, 0, 0, 20 * s, 20 * s, 20 * s)
    occ.synchronize()
    edge = [t for d, t in occ.getEntities(1)
            if np.allclose(occ.getCenterOfMass(1, t), (410 * s, 20 * s, 20 * s), atol=1e-9)]
    occ.fillet([fb], edge, [4 * s])


NAMES = ["plate", "pin", "block", "filleted"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("step")
    return {unit: stepfiles.write(folder / f"plate_{unit}.step", plate, NAMES, unit) for unit in ("mm", "m", "in")}


def bore_length(half, r, tilt_deg):
    """The extent along its axis of a bore of radius r through a cube's centre (half its side),
    tilted tilt_deg from the normal of the two faces it leaves by: its wall reaches
    t = (half + r sin a) / cos a either way."""
    a = math.radians(tilt_deg)
    return 2 * (half + r * math.sin(a)) / math.cos(a)


def test_bores_and_pins_are_found_to_1e_9(files):
    step = cad.read(files["mm"])
    assert [(s.index, s.name) for s in step.solids] == [(1, "plate"), (2, "pin"), (3, "block"), (4, "filleted")]
    holes = cad.holes(step)
    want = [(1, "plate", (20, 20, 5), (0, 0, 1), 4, 10, "bore"), (1, "plate", (70, 40, 5), (0, 0, 1), 6, 10, "bore"),
            (2, "pin", (200, 15, 0), (0, 1, 0), 5, 30, "pin"),
            (3, "block", (320, 20, 20), tuple(TILT), 3, bore_length(20.0, 3.0, 30.0), "bore")]
    got = sorted(holes, key=lambda h: (h.solid, h.center))
    assert len(got) == len(want)                      # the fillet is a quarter cylinder: not listed
    for h, (solid, name, c, u, r, L, kind) in zip(got, want):
        assert (h.solid, h.name, h.kind) == (solid, name, kind)
        assert np.abs(np.array(h.center) - c).max() < 1e-9 and np.abs(np.array(h.axis) - u).max() < 1e-9
        assert abs(h.radius - r) < 1e-9 and abs(h.length - L) < 1e-9, (h, L)


def test_mass_properties_equal_the_closed_forms(tmp_path):
    rho = 2.7e-6                                     # kg/mm^3, aluminium
    a, b, c = 80.0, 30.0, 12.0
    r, h = 5.0, 12.0                                 # a hole through the box's thickness at (20, 10)

    def parts(occ, s):
        occ.addBox(0, 0, 0, a, b, c)
        occ.addCylinder(200, 0, 0, 0, 0, 50, 10)
        box = occ.addBox(400, 0, 0, a, b, c)
        hole = occ.addCylinder(420, 10, 0, 0, 0, h, r)
        occ.cut([(3, box)], [(3, hole)])

    step = cad.read(stepfiles.write(tmp_path / "parts.step", parts, ["box", "cyl", "holed"]))
    box, cyl, holed = step.solids
    m, com, I = cad.mass_properties([box], rho, 1.0)
    M = rho * a * b * c
    assert abs(m - M) < 1e-9 * M and np.abs(com - (a / 2, b / 2, c / 2)).max() < 1e-9 * a
    want = M / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    assert np.abs(I - want).max() < 1e-9 * np.abs(want).max()
    m, com, I = cad.mass_properties([cyl], rho, 1.0)
    Mc = rho * math.pi * 100 * 50
    want = np.diag([Mc * (3 * 100 + 2500) / 12, Mc * (3 * 100 + 2500) / 12, Mc * 100 / 2])
    assert abs(m - Mc) < 1e-9 * Mc and np.abs(com - (200, 0, 25)).max() < 1e-9 * 50
    assert np.abs(I - want).max() < 1e-9 * np.abs(want).max()
    # the box minus the cylinder: the parallel-axis theorem on both, about the remainder's centre
    m, com, I = cad.mass_properties([holed], rho, 1.0)
    mh = rho * math.pi * r * r * h
    cb, ch = np.array([400 + a / 2, b / 2, c / 2]), np.array([420.0, 10.0, h / 2])
    mr = M - mh
    cr = (M * cb - mh * ch) / mr

    def shifted(mass, Ic, at):
        d = at - cr
        return Ic + mass * (d @ d * np.eye(3) - np.outer(d, d))

    Ih = np.diag([mh * (3 * r * r + h * h) / 12, mh * (3 * r * r + h * h) / 12, mh * r * r / 2])
    want = shifted(M, M / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b]), cb) - shifted(mh, Ih, ch)
    assert abs(m - mr) < 1e-9 * mr and np.abs(com - cr).max() < 1e-9 * a
    assert np.abs(I - want).max() < 1e-9 * np.abs(want).max()
    assert want[0, 1] != 0.0                           # off the axes: products of inertia


def test_a_tilted_box_gives_the_products_of_inertia_in_the_models_convention(tmp_path):
    a, b, c, rho = 60.0, 20.0, 10.0, 1e-6
    axis, angle = (1.0, 1.0, 1.0), 30.0

    def tilted(occ, s):
        box = occ.addBox(-a / 2, -b / 2, -c / 2, a, b, c)
        stepfiles.rotate_about(occ, [box], axis, angle)
        occ.translate([(3, box)], 10, 20, 30)

    step = cad.read(stepfiles.write(tmp_path / "tilted.step", tilted, ["tilted"]))
    m, com, I = cad.mass_properties(step.solids, rho, 1.0)
    R = stepfiles.rotation(axis, angle)
    M = rho * a * b * c
    want = R @ (M / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])) @ R.T
    assert np.abs(com - (10, 20, 30)).max() < 1e-9 * a
    assert np.abs(I - want).max() < 1e-9 * np.abs(want).max()
    # the tensor's entry: Ixy = -integral x y dm, negative for a box whose long axis leans into x y > 0
    assert want[0, 1] < 0.0 and np.sign(I[0, 1]) == np.sign(want[0, 1])


def test_a_file_in_metres_or_inches_gives_the_same_in_mm(files):
    ref = cad.read(files["mm"])
    for unit in ("m", "in"):
        step = cad.read(files[unit])
        for h, g in zip(cad.holes(ref), cad.holes(step)):
            assert np.abs(np.array(h.center) - g.center).max() < 1e-9 * 400
            assert abs(h.radius - g.radius) < 1e-9 * 10 and abs(h.length - g.length) < 1e-9 * 100
        m0, c0, I0 = cad.mass_properties(ref.solids[:1], 1.0, 1.0)
        m1, c1, I1 = cad.mass_properties(step.solids[:1], 1.0, 1.0)
        assert abs(m1 - m0) < 1e-9 * m0 and np.abs(c1 - c0).max() < 1e-9 * 100
        assert np.abs(I1 - I0).max() < 1e-9 * np.abs(I0).max()


# ---- through the model file -----------------------------------------------------------------

def pendulum(tmp_path, geometry, units="mm", extra=None):
    """A01's bar with the given geometry on it, written beside the STEP file."""
    d = al.load(ROOT / "examples" / "iftomm" / "a01_pendulum.yaml").to_dict()
    body = next(iter(d["bodies"]))
    for key in ("mass", "com", "inertia"):
        d["bodies"][body].pop(key, None)
    d["bodies"][body]["geometry"] = geometry
    d["bodies"][body].update(extra or {})
    d["units"]["length"] = units
    path = tmp_path / "model.yaml"
    path.write_text(_yaml(d))
    return path, body


def _yaml(d) -> str:
    import yaml

    return yaml.safe_dump(d, sort_keys=False)


def test_a_body_takes_its_mass_properties_from_its_solids(files, tmp_path, capsys):
    (tmp_path / "parts.step").write_bytes(files["mm"].read_bytes())
    rho = 2.7e-6
    path, body = pendulum(tmp_path, {"file": "parts.step", "solid": "plate", "density": rho}, "mm")
    model = al.load(path)
    b = model.bodies[body]
    m, com, I = cad.mass_properties(cad.read(files["mm"]).solids[:1], rho, 1.0)
    assert b.mass == pytest.approx(m, rel=1e-12) and np.allclose(b.com, com, rtol=0, atol=1e-9)
    assert np.allclose(b.inertia, [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]], rtol=1e-12)
    assert model.mass_report()[body]["source"] == f"solids plate of parts.step, density {rho:g}"
    assert main(["check", str(path)]) == 0
    assert f"mass properties   {body}: {m:.6g} kg, from solids plate of parts.step" in capsys.readouterr().out
    assert main(["check", str(path), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["mass_properties"][body]
    assert got["mass"] == pytest.approx(m, rel=1e-12) and got["source"].startswith("solids plate")
    # selected by index, the same; a model in metres takes the same file (density in kg/m^3)
    by_index, _ = pendulum(tmp_path, {"file": "parts.step", "solid": 1, "density": rho})
    assert al.load(by_index).bodies[body].mass == pytest.approx(m, rel=1e-12)
    metres, _ = pendulum(tmp_path, {"file": "parts.step", "solid": [1], "density": rho * 1e9}, "m")
    bm = al.load(metres).bodies[body]
    assert bm.mass == pytest.approx(m, rel=1e-12) and np.allclose(bm.com, com * 1e-3, rtol=0, atol=1e-12)
    assert np.allclose(bm.inertia[0], I[0, 0] * 1e-6, rtol=1e-12)


def test_an_explicit_mass_wins(files, tmp_path):
    (tmp_path / "parts.step").write_bytes(files["mm"].read_bytes())
    path, body = pendulum(tmp_path, {"file": "parts.step", "solid": "pin", "density": 1.0},
                          extra={"mass": 2.0, "com": [1.0, 2.0, 3.0]})
    model = al.load(path)
    assert model.bodies[body].mass == 2.0 and model.mass_report()[body]["source"] == "explicit"


@pytest.mark.parametrize("make, solid, text", [
    (lambda p: p.write_text("hello\n"), 1, "is not a STEP file"),
    (lambda p: p.write_bytes(b""), 1, "is empty"),
    (None, 9, "solid 9 is out of range: parts.step has 4 solids"),
    (None, "wing", "no solid named 'wing' in parts.step (its names: block, filleted, pin, plate)"),
    (lambda p: os.truncate(p, 100 * 2**20), 1, "100 MB: larger than the 64 MB read"),     # sparse
])
def test_bad_geometry_is_one_line_and_exit_2(files, tmp_path, capsys, make, solid, text):
    target = tmp_path / "parts.step"
    target.write_bytes(files["mm"].read_bytes())
    if make is not None:
        make(target)
    path, body = pendulum(tmp_path, {"file": "parts.step", "solid": solid, "density": 1.0})
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err and f"bodies.{body}.geometry" in err, err


def test_a_file_with_no_solids_is_refused(tmp_path, capsys):
    def sheet(occ, s):
        occ.addRectangle(0, 0, 0, 10, 10)

    path = stepfiles.write(tmp_path / "sheet.step", sheet)
    assert main(["cad", "holes", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has no solids" in err


def test_cad_holes_command(files, capsys):
    assert main(["cad", "holes", str(files["mm"]), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["unit"] == "mm" and len(got["holes"]) == 4
    assert got["holes"][0] == {"solid": 1, "name": "plate", "center": pytest.approx([20, 20, 5], abs=1e-9),
                               "axis": pytest.approx([0, 0, 1], abs=1e-12), "radius": pytest.approx(4.0, abs=1e-9),
                               "length": pytest.approx(10.0, abs=1e-9), "kind": "bore"}
    assert main(["cad", "holes", str(files["mm"])]) == 0
    out = capsys.readouterr().out
    assert "4 solids, 4 bores and pins (mm)" in out and "block" in out


def test_without_the_extra_every_cad_command_names_the_install(monkeypatch, files, tmp_path, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "OCP", None)          # import OCP fails
    cad._CACHE.clear()
    assert main(["cad", "holes", str(files["mm"])]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install -e '.[cad]'" in err
    (tmp_path / "parts.step").write_bytes(files["mm"].read_bytes())
    path, _ = pendulum(tmp_path, {"file": "parts.step", "solid": 1, "density": 1.0})
    assert main(["check", str(path)]) == 2
    assert "pip install -e '.[cad]'" in capsys.readouterr().err


# ---- cad fit -----------------------------------------------------------------------------------

FIT_MODEL = """\
# a bellcrank on a pivot, drawn by hand (the holes are off by a few tenths)
name: fit
units: {length: mm, angle: deg}
bodies:
  crank:
    joint: {type: revolute, parent: ground, origin: [20.3, 19.8, 5.0], axis: [0.0, 0.02, 1.0]}  # pivot
    geometry: {file: parts.step, solid: plate}
points:
  arm: {body: crank, at: [70.2, 40.0, 5.4]}     # rod end
  far: {body: crank, at: [95.0, 5.0, 5.0]}      # no bore here
drivers:
  turn: {coordinate: crank, motion: {type: constant, value: 0}}
"""


def test_cad_fit_snaps_to_the_bores_and_keeps_the_file(files, tmp_path, capsys):
    (tmp_path / "parts.step").write_bytes(files["mm"].read_bytes())
    src = tmp_path / "model.yaml"
    src.write_text(FIT_MODEL)
    out = tmp_path / "fitted.yaml"
    assert main(["cad", "fit", str(src), "-o", str(out), "--tolerance", "1.0"]) == 0
    table = capsys.readouterr().out
    fitted = al.load(out)
    assert np.abs(np.array(fitted.points["arm"].at) - (70, 40, 5)).max() < 1e-9
    assert np.abs(np.array(fitted.bodies["crank"].joint.origin) - (20, 20, 5)).max() < 1e-9
    axis = np.array(fitted.bodies["crank"].joint.axis)
    assert np.abs(axis / np.linalg.norm(axis) - (0, 0, 1)).max() < 1e-12
    assert fitted.points["far"].at == (95.0, 5.0, 5.0)              # nothing in range: left as it was
    assert "points.far.at" in table and "no bore within 1" in table
    assert f"{math.hypot(0.2, 0.4):.6g} mm" in table and "wrote" in table
    # only the numbers of the moved entries changed; the comments and layout are kept
    before, after = FIT_MODEL.splitlines(), out.read_text().splitlines()
    changed = [(a, b) for a, b in zip(before, after) if a != b]
    assert len(before) == len(after) and len(changed) == 2
    assert all("# pivot" in b or "# rod end" in b for _, b in changed)
    assert "origin: [20.0, 20.0, 5.0]" in changed[0][1] and "at: [70.0, 40.0, 5.0]" in changed[1][1]
    # never over its input, and a model that is not YAML is refused
    assert main(["cad", "fit", str(src), "-o", str(src)]) == 2
    assert capsys.readouterr().err.count("\n") == 1 and src.read_text() == FIT_MODEL


# ---- the report's 3-D view ---------------------------------------------------------------------

def test_the_3d_view_draws_the_solids_moving_with_their_bodies(tmp_path):
    from aerolink import report
    from aerolink.kinematics import Kinematics

    def parts(occ, s):
        occ.addBox(0, 0, 0, 100, 20, 5)
        occ.addBox(130, -200, -50, 50, 400, 100)

    stepfiles.write(tmp_path / "parts.step", parts, ["plate", "<b>block</b>"])
    d = {"name": "plate", "units": {"length": "mm", "angle": "deg"},
         "bodies": {"plate": {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0],
                                        "axis": [0, 0, 1]}, "geometry": {"file": "parts.step", "solid": "plate"}}},
         "ground_geometry": {"file": "parts.step", "solid": 2},
         "drivers": {"turn": {"coordinate": "plate", "motion": {"type": "sine", "amplitude": 30, "frequency": 1}}}}
    (tmp_path / "m.yaml").write_text(_yaml(d))
    kin = Kinematics(al.load(tmp_path / "m.yaml"))
    times = np.linspace(0, 1, 41)
    fig = report._linkage_figure(kin, kin.simulate(times))
    meshes = {t.name: i for i, t in enumerate(fig.data) if t.type == "mesh3d"}
    assert set(meshes) == {"plate", "ground"}
    ground = fig.data[meshes["ground"]]
    assert set(ground.text) == {"&lt;b&gt;block&lt;/b&gt;"}           # a name from the file, escaped
    assert all(meshes["ground"] not in f.traces for f in fig.frames)  # the structure stays put
    for k, frame in enumerate(fig.frames):
        theta = np.radians(30 * np.sin(2 * np.pi * times[k]))
        xyz = next(tr for i, tr in zip(frame.traces, frame.data) if i == meshes["plate"])
        X = np.stack([np.asarray(xyz.x, float), np.asarray(xyz.y, float), np.asarray(xyz.z, float)], 1)
        c, s_ = np.cos(theta), np.sin(theta)
        local = X @ np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]])      # back to the design position
        assert np.abs(local.min(axis=0) - (0, 0, 0)).max() < 1e-4
        assert np.abs(local.max(axis=0) - (100, 20, 5)).max() < 1e-4


def test_cad_fit_into_another_folder_keeps_the_geometry_found(files, tmp_path, capsys):
    (tmp_path / "parts.step").write_bytes(files["mm"].read_bytes())
    (tmp_path / "model.yaml").write_text(FIT_MODEL)
    (tmp_path / "out").mkdir()
    out = tmp_path / "out" / "fitted.yaml"
    assert main(["cad", "fit", str(tmp_path / "model.yaml"), "-o", str(out)]) == 0
    assert "file: ../parts.step" in out.read_text()
    assert al.load(out).points["arm"].at == pytest.approx((70, 40, 5), abs=1e-9)


def test_the_example_recovers_the_seeds_hard_points(tmp_path, capsys):
    # examples/aileron_cad: F and C drawn off their bores; cad fit gives back the seed's points
    example = ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"
    out = tmp_path / "fitted.yaml"
    assert main(["cad", "fit", str(example), "-o", str(out)]) == 0
    fitted, seed = al.load(out), al.load(ROOT / "examples" / "aileron.yaml")
    for p in seed.points:
        if p not in ("TE_r", "TE_l", "grip"):
            assert np.abs(np.array(fitted.points[p].at) - seed.points[p].at).max() < 1e-9, p
    for b in seed.bodies:
        assert np.abs(np.array(fitted.bodies[b].joint.origin) - seed.bodies[b].joint.origin).max() < 1e-9
    assert fitted.mass_report()["aileron_r"]["source"] == "explicit"
    assert fitted.mass_report()["stick"]["source"].startswith("solids stick of parts.step")


def test_convert_writes_geometry_files_relative_to_the_output(tmp_path):
    # a model read from a file holds its geometry files absolute; written elsewhere, they are
    # given relative to the new file, which then reads as the original does
    out = tmp_path / "sub" / "copy.yaml"
    out.parent.mkdir()
    assert main(["convert", str(ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"), str(out)]) == 0
    text = out.read_text()
    assert "/examples/aileron_cad/parts.step" in text and not any(
        line.split("file: ")[1].startswith("/") for line in text.splitlines() if "file: " in line)
    again, first = al.load(out), al.load(ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml")
    assert again.bodies["stick"].mass == first.bodies["stick"].mass
    # the solids' mass properties are not written as if given: the density gives them again
    assert "mass" not in yaml.safe_load(text)["bodies"]["stick"]
    assert again.mass_report()["stick"]["source"].startswith("solids stick of parts.step")


def test_the_fitted_example_differs_in_the_moved_numbers_only(tmp_path, capsys, monkeypatch):
    # written into another folder, from a third working folder: F and C back on their bores
    # (their lines only, comments kept), the geometry files relative to the new folder
    example = ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"
    (tmp_path / "out").mkdir()
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "out" / "fitted.yaml"
    assert main(["cad", "fit", str(example), "-o", str(out)]) == 0
    changed = [(a, b) for a, b in zip(example.read_text().splitlines(), out.read_text().splitlines()) if a != b]
    assert len(example.read_text().splitlines()) == len(out.read_text().splitlines())
    moved = [b for a, b in changed if "file: " not in a]
    assert [line.split(":")[0].strip() for line in moved] == ["F", "C"]
    assert "[80.0, 0, 100.0]" in moved[0] and "[-51.423, 2561.284, -120]" in moved[1]
    assert all("# " in b for b in moved)                                          # the comments kept
    for a, b in changed:
        if "file: " in a:
            assert a.replace("file: parts.step", "file: " + os.path.relpath(example.parent / "parts.step", out.parent)) == b


def test_rig_of_a_cad_model_into_another_folder(tmp_path, capsys, monkeypatch):
    # the rigged file keeps its geometry (relative to where it goes) and its masses from the solids
    example = ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "rigged.yaml"
    assert main(["rig", str(example), "--hold", "aileron_r=2", "--adjust", "CD", "-o", str(out)]) == 0
    rigged = al.load(out)
    assert rigged.mass_report()["stick"]["source"].startswith("solids stick of parts.step")
    assert "mass" not in yaml.safe_load(out.read_text())["bodies"]["stick"]
    assert al.Kinematics(rigged).sweep("roll_input", [0.0]).coordinate("aileron_r")[0] == pytest.approx(2.0, abs=1e-9)
