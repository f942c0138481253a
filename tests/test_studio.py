"""aerolink studio (aerolink.studio) through its HTTP API, with Starlette's test client.

- Without the token, or with a Host header other than localhost / 127.0.0.1, every request
  gets 403 (the page, plotly.js, the API).
- Editing point C's x by +0.5 gives a summary equal to `aerolink travel --json` of a copy of
  the model file with that edit (the JSON compared whole); undo gives the original's, redo
  the edit's again.
- Saving writes the model's own file: it differs from the original only in that number, the
  comments are kept, MODEL.bak holds the previous text, and the saved file travels as the
  page showed.
- An edit the linkage cannot assemble keeps the page working: the state carries the reason
  and no summary; undo brings the summary back.
- The page is served with plotly.js from the installed package (no CDN) and puts file text
  in as text (no innerHTML).
"""
import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from aerolink import ModelError
from aerolink.cli import main

pytest.importorskip("starlette", reason="the studio extra (starlette) is not installed")
from starlette.testclient import TestClient  # noqa: E402

from aerolink.studio import PAGE, Studio, app  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TOKEN = "t0ken-for-the-tests"


@pytest.fixture
def seed(tmp_path):
    path = tmp_path / "aileron.yaml"
    shutil.copy(ROOT / "examples" / "aileron.yaml", path)
    return path


def client(path):
    return TestClient(app(Studio(path), TOKEN), base_url="http://127.0.0.1:8050")


def travel_json(path, capsys) -> dict:
    assert main(["travel", str(path), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_curves_meet_the_summary(seed):
    # deflection and gearing against input: at the ends and at 0 the travel summary's numbers
    st = client(seed).get("/api/state", params={"token": TOKEN}).json()
    c, s = st["curves"], st["summary"]
    assert len(c["input"]) == 121 and c["input"][60] == 0.0
    assert c["input"][0] == s["ends"]["negative"]["value"] and c["input"][-1] == s["ends"]["positive"]["value"]
    for name, r in s["surfaces"].items():
        assert abs(c["deflection"][name][0] - r["deflection_at_negative"]) < 1e-9
        assert abs(c["deflection"][name][-1] - r["deflection_at_positive"]) < 1e-9
        assert abs(c["gearing"][name][60] - r["gearing_neutral"]) < 1e-9
        assert min(c["gearing"][name]) >= r["gearing_min"] - 1e-9 and max(c["gearing"][name]) <= r["gearing_max"] + 1e-9


def test_requests_need_the_token_and_a_local_host(seed):
    c = client(seed)
    for url in ("/", "/plotly.min.js", "/api/state"):
        assert c.get(url).status_code == 403
        assert c.get(url, params={"token": "wrong"}).status_code == 403
        assert c.get(url, params={"token": TOKEN}, headers={"host": "evil.example.com"}).status_code == 403
        assert c.get(url, params={"token": TOKEN}).status_code == 200
    assert c.post("/api/undo", json={}).status_code == 403
    assert c.get("/", params={"token": TOKEN}, headers={"host": "localhost:8050"}).status_code == 200


def test_an_edit_gives_the_summary_of_travel_on_the_edited_file(seed, tmp_path, capsys):
    c = client(seed)
    opened = c.get("/api/state", params={"token": TOKEN}).json()
    assert opened["summary"] == travel_json(seed, capsys)
    x = opened["points"]["C"][0]
    st = c.post("/api/edit", params={"token": TOKEN}, json={"kind": "point", "name": "C", "axis": 0,
                                                            "value": x + 0.5}).json()
    copy = tmp_path / "copy.yaml"
    text = seed.read_text()
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("C:"))
    copy.write_text(text.replace(line, line.replace(f"[{x:g},", f"[{x + 0.5:g},")))
    assert st["error"] is None and st["summary"] == travel_json(copy, capsys)
    assert st["summary"] != opened["summary"] and st["opened"] == opened["summary"]
    assert st["can_undo"] and not st["can_redo"]
    back = c.post("/api/undo", params={"token": TOKEN}, json={}).json()
    assert back["summary"] == opened["summary"] and back["can_redo"]
    again = c.post("/api/redo", params={"token": TOKEN}, json={}).json()
    assert again["summary"] == st["summary"]


def test_save_changes_that_number_only_and_keeps_a_backup(seed, capsys):
    c = client(seed)
    before = seed.read_text()
    x = c.get("/api/state", params={"token": TOKEN}).json()["points"]["C"][0]
    st = c.post("/api/edit", params={"token": TOKEN}, json={"kind": "point", "name": "C", "axis": 0,
                                                            "value": x + 0.5}).json()
    saved = c.post("/api/save", params={"token": TOKEN}, json={}).json()
    assert saved["saved"] == str(seed)
    after = seed.read_text()
    changed = [(a, b) for a, b in zip(before.splitlines(), after.splitlines()) if a != b]
    assert len(before.splitlines()) == len(after.splitlines()) and len(changed) == 1
    assert changed[0][0].replace(f"{x:g}", f"{x + 0.5:g}") == changed[0][1]
    assert after.count("#") == before.count("#")                       # the comments are kept
    assert Path(str(seed) + ".bak").read_text() == before
    assert travel_json(seed, capsys) == st["summary"]
    # a link at MODEL.bak is replaced, not written through
    target = seed.parent / "elsewhere.txt"
    target.write_text("keep")
    Path(str(seed) + ".bak").unlink()
    Path(str(seed) + ".bak").symlink_to(target)
    c.post("/api/edit", params={"token": TOKEN}, json={"kind": "point", "name": "C", "axis": 0, "value": x})
    assert c.post("/api/save", params={"token": TOKEN}, json={}).status_code == 200
    assert target.read_text() == "keep" and not Path(str(seed) + ".bak").is_symlink()


def test_an_edit_that_cannot_assemble_shows_its_reason(seed):
    c = client(seed)
    good = c.get("/api/state", params={"token": TOKEN}).json()
    st = c.post("/api/edit", params={"token": TOKEN}, json={"kind": "length", "name": "CD", "axis": 0,
                                                            "value": 10.0}).json()      # far too short
    assert st["summary"] is None and st["error"]["reason"] and st["pose"] is None
    assert st["error"]["entry"] == ["length", "CD"]                    # the row the page turns red
    assert c.post("/api/save", params={"token": TOKEN}, json={}).status_code == 400   # not saved
    assert c.post("/api/undo", params={"token": TOKEN}, json={}).json()["summary"] == good["summary"]
    bad = c.post("/api/edit", params={"token": TOKEN}, json={"kind": "point", "name": "nope", "axis": 0,
                                                             "value": 1.0})
    assert bad.status_code == 400 and "no such entry" in bad.json()["error"]["reason"]
    assert c.post("/api/edit", params={"token": TOKEN}, content=b"not json").status_code == 400
    for body in (b'{"kind": "point", "name": "C", "axis": 1e400, "value": 1}',
                 b'{"kind": "point", "name": "C", "axis": 0, "value": NaN}',
                 b'{"driver": "roll_input", "value": Infinity}'):
        action = "move" if b"driver" in body else "edit"
        assert c.post(f"/api/{action}", params={"token": TOKEN}, content=body).status_code == 400, body
    assert c.get("/api/state", params={"token": TOKEN}).json()["summary"] == good["summary"]


def test_the_page_loads_plotly_locally_and_sets_file_text_as_text():
    assert '"src": "plotly.min.js?token="' in PAGE and "cdn" not in PAGE.lower() and "http" not in PAGE
    assert "innerHTML" not in PAGE and "textContent" in PAGE
    for testid in ("summary", "save", "undo", "redo"):
        assert f'data-testid="{testid}"' in PAGE
    assert re.search(r"data-testid.: `driver-\$\{d\}`", PAGE) and "`${kind}-${name}-${" in PAGE


def test_the_command_refuses_a_remote_host_without_allow_remote(seed, capsys):
    assert main(["studio", str(seed), "--host", "0.0.0.0", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--allow-remote" in err


def test_a_slider_per_driver_and_the_summary_of_the_one_named(tmp_path, capsys):
    # the seed with an actuator in rod CD: a second driver, so the studio needs --driver; the
    # actuator's slider lengthens CD by its value (the pose's C-D distance, from the points)
    data = yaml.safe_load((ROOT / "examples" / "aileron.yaml").read_text())
    data["drivers"]["trim"] = {"constraint": "CD", "motion": {"type": "constant", "value": 0}}
    path = tmp_path / "two.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ModelError, match="--driver"):
        Studio(path)
    c = TestClient(app(Studio(path, "roll_input"), TOKEN), base_url="http://127.0.0.1:8050")
    st = c.get("/api/state", params={"token": TOKEN}).json()
    assert set(st["drivers"]) == {"roll_input", "trim"} and st["drivers"]["trim"]["unit"] == "mm"
    assert st["drivers"]["trim"]["min"] < 0 < st["drivers"]["trim"]["max"]
    assert main(["travel", str(path), "--driver", "roll_input", "--json"]) == 0
    assert st["summary"] == json.loads(capsys.readouterr().out)
    design = math.dist(data["points"]["C"]["at"], data["points"]["D"]["at"])
    for driver, value in (("trim", 5.0), ("roll_input", 8.0)):
        st = c.post("/api/move", params={"token": TOKEN}, json={"driver": driver, "value": value}).json()
    pose = st["pose"]["points"]
    assert math.dist(pose["C"], pose["D"]) == pytest.approx(design + 5.0, abs=1e-9)
    # the stick turns about x through the origin: grip at 600 mm above it, 8 deg over
    assert pose["grip"] == pytest.approx([0.0, -600 * math.sin(math.radians(8)), 600 * math.cos(math.radians(8))],
                                         abs=1e-9)


def test_the_cad_solids_move_with_their_bodies():
    pytest.importorskip("OCP", reason="the CAD extra is not installed")
    path = ROOT / "examples" / "aileron_cad" / "aileron_cad.yaml"
    c = TestClient(app(Studio(path), TOKEN), base_url="http://127.0.0.1:8050")
    solids = c.get("/api/solids", params={"token": TOKEN}).json()
    assert {"stick", "bellcrank_r", "aileron_r"} <= {m["body"] for m in solids["meshes"]}
    for m in solids["meshes"]:
        assert len(m["x"]) == len(m["y"]) == len(m["z"]) and max(m["i"] + m["j"] + m["k"]) < len(m["x"])
    st = c.post("/api/move", params={"token": TOKEN}, json={"driver": "roll_input", "value": 10.0}).json()
    f = np.array(st["pose"]["frames"]["stick"])
    a = math.radians(10)                  # a turn of 10 deg about x through the origin (Rodrigues)
    R = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    np.testing.assert_allclose(f[:9].reshape(3, 3), R, atol=1e-12)
    np.testing.assert_allclose(f[9:], 0.0, atol=1e-9)


def test_save_of_a_cad_model_from_another_working_folder(tmp_path, monkeypatch):
    # the geometry files are the model file's, not the working folder's; the masses the solids
    # give are not written into the file
    pytest.importorskip("OCP", reason="the CAD extra is not installed")
    folder = tmp_path / "cad"
    shutil.copytree(ROOT / "examples" / "aileron_cad", folder)
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    path = folder / "aileron_cad.yaml"
    before = path.read_text()
    c = TestClient(app(Studio(path), TOKEN), base_url="http://127.0.0.1:8050")
    c.post("/api/edit", params={"token": TOKEN}, json={"kind": "point", "name": "F", "axis": 0, "value": 80.0})
    assert c.post("/api/save", params={"token": TOKEN}, json={}).status_code == 200
    changed = [(a, b) for a, b in zip(before.splitlines(), path.read_text().splitlines()) if a != b]
    assert len(changed) == 1 and changed[0][1].strip().startswith("F:") and "[80.0, 0, 99.7]" in changed[0][1]
