"""The STEP export (aerolink.cad_export), read back with gmsh (its own OpenCASCADE build).

- A plate turning about z, exported with its driver at 30 deg: gmsh's volume of the exported
  solid equals the plate's (1e-9) and its centroid is the design centroid turned 30 deg (1e-9).
- The seed (no CAD geometry): one product per body and rod, named after them; gmsh reads
  every solid, and the rods' tubes have the volume pi r^2 L of their design lengths (1e-9).
- examples/aileron_cad at 10 deg of stick: one product per body, named after it; the stick's
  solid has the part's volume and its centroid turned 10 deg about x (1e-9).
"""
import math

import numpy as np
import pytest
import yaml

import aerolink as al
from aerolink.cli import main

pytest.importorskip("OCP", reason="the CAD extra (cadquery-ocp) is not installed")
stepfiles = pytest.importorskip("stepfiles", reason="gmsh builds and reads the test files")
import gmsh  # noqa: E402

from aerolink import cad, cad_export  # noqa: E402

ROOT = __import__("pathlib").Path(__file__).resolve().parents[1]


def gmsh_solids(path):
    """[(volume, centroid)] of every solid gmsh reads from path."""
    stepfiles._start()
    gmsh.open(str(path))
    return [(gmsh.model.occ.getMass(3, t), np.array(gmsh.model.occ.getCenterOfMass(3, t)))
            for _, t in gmsh.model.getEntities(3)]


def test_a_body_with_cad_geometry_is_exported_at_its_pose(tmp_path, capsys):
    def parts(occ, s):
        occ.addBox(0, 0, 0, 100, 20, 5)

    stepfiles.write(tmp_path / "parts.step", parts, ["plate"])
    d = {"name": "plate", "units": {"length": "mm", "angle": "deg"},
         "bodies": {"plate": {"joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0],
                                        "axis": [0, 0, 1]}, "geometry": {"file": "parts.step", "solid": 1}}},
         "drivers": {"turn": {"coordinate": "plate", "motion": {"type": "constant", "value": 0}}}}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(d))
    out = tmp_path / "at30.step"
    assert main(["cad", "export", str(tmp_path / "m.yaml"), "-o", str(out), "--driver", "turn", "--at", "30"]) == 0
    assert "turn = 30" in capsys.readouterr().out
    ((v, c),) = gmsh_solids(out)
    a = math.radians(30)
    assert abs(v - 100 * 20 * 5) < 1e-9 * v
    assert np.abs(c - (50 * math.cos(a) - 10 * math.sin(a), 50 * math.sin(a) + 10 * math.cos(a), 2.5)).max() < 1e-9
    assert [s.name for s in cad.read(out).solids] == ["plate"]
    assert main(["cad", "export", str(tmp_path / "m.yaml"), "-o", str(out), "--driver", "turn"]) == 2
    assert "--driver and --at go together" in capsys.readouterr().err
    before = (tmp_path / "parts.step").read_bytes()                  # never over the model's own parts
    assert main(["cad", "export", str(tmp_path / "m.yaml"), "-o", str(tmp_path / "parts.step")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "geometry files" in err and (tmp_path / "parts.step").read_bytes() == before


def test_the_seed_exports_a_product_per_body_and_rod(tmp_path):
    model = al.load(ROOT / "examples" / "aileron.yaml")
    out = cad_export.export(model, tmp_path / "seed.step")
    names = [s.name.split("#")[0] for s in cad.read(out).solids]
    rods = [n for n, c in model.constraints.items() if c.type == "rod"]
    assert set(names) == set(model.bodies) | set(rods)
    solids = gmsh_solids(out)
    assert len(solids) == len(names)
    r = cad_export.RADIUS * model.size()
    volumes = sorted(v for v, _ in solids)
    for name in rods:                           # each tube is pi r^2 L, L its design length
        a, b = (np.array(model.points[p].at) for p in model.constraints[name].between)
        want = math.pi * r * r * np.linalg.norm(b - a)
        assert min(abs(v - want) for v in volumes) < 1e-9 * want, name


def test_the_cad_example_exports_one_named_product_per_body(tmp_path, capsys):
    # examples/aileron_cad with the stick at 10 deg: each body's solid is one product named after
    # the body; gmsh's volume of the stick's is the part's and its centroid the part's turned
    # 10 deg about x through the origin (the stick's pivot)
    example = ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"
    out = tmp_path / "linkage.step"
    assert main(["cad", "export", str(example), "-o", str(out), "--driver", "roll_input", "--at", "10"]) == 0
    names = [s.name for s in cad.read(out).solids]
    assert names[:6] == ["stick", "idler", "bellcrank_r", "aileron_r", "bellcrank_l", "aileron_l"]
    (v0, c0), = [(v, c) for (v, c), s in zip(gmsh_solids(ROOT / "examples" / "aileron_cad" / "parts.step"),
                                             cad.read(ROOT / "examples" / "aileron_cad" / "parts.step").solids)
                 if s.name == "stick"]
    v1, c1 = gmsh_solids(out)[0]
    a = math.radians(10)
    Rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    assert abs(v1 - v0) < 1e-9 * v0 and np.abs(c1 - Rx @ c0).max() < 1e-9 * 600
