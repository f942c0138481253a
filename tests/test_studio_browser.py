"""aerolink studio in a real browser: headless Chromium (Debian's package) driven by Playwright.

The page opens with its token, shows the summary, the 3-D view changes when a driver's slider
moves, editing point C's x by +0.5 gives the summary of `aerolink travel --json` on the edited
file, undo and redo work from their buttons, a rod made too short turns its row red with the
reason (undo clears it), save writes the file, the CAD solids of examples/aileron_cad are drawn
and move with the slider, a STEP product named with markup reaches the page escaped (nothing
runs), and the console has no errors.  `.ci/run` installs chromium and sets AEROLINK_BROWSER_TESTS=1 (a missing browser is then
a failure, not a skip).
"""
import contextlib
import json
import os
import shutil
import socket
import threading
import time
from pathlib import Path

import pytest

from aerolink.cli import main

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
REQUIRED = os.environ.get("AEROLINK_BROWSER_TESTS") == "1"
if CHROMIUM is None and not REQUIRED:
    pytest.skip("chromium is not installed (.ci/run installs it)", allow_module_level=True)
pytest.importorskip("starlette", reason="the studio extra (starlette) is not installed")
uvicorn = pytest.importorskip("uvicorn")
if REQUIRED:
    from playwright import sync_api as playwright
else:
    playwright = pytest.importorskip("playwright.sync_api")

from aerolink.studio import Studio, app  # noqa: E402

TOKEN = "browser-test-token"


@pytest.fixture
def served(tmp_path):
    path = tmp_path / "aileron.yaml"
    shutil.copy(ROOT / "examples" / "aileron.yaml", path)
    with _serve(path) as url:
        yield path, url


@contextlib.contextmanager
def _serve(path):
    """The studio of the model file at path on a free port: its URL with the token."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app(Studio(path), TOKEN), host="127.0.0.1", port=port,
                                           log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    for _ in range(200):
        if server.started:
            break
        time.sleep(0.05)
    try:
        yield f"http://127.0.0.1:{port}/?token={TOKEN}"
    finally:
        server.should_exit = True
        thread.join(10)


@contextlib.contextmanager
def _page(url, errors: list):
    """A headless Chromium page at url; console errors and page errors go into errors."""
    with playwright.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=[
            "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"])
        page = browser.new_page()
        page.set_default_timeout(120_000)
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(url)
        yield page
        browser.close()


def test_the_studio_in_headless_chromium(served, tmp_path, capsys):
    assert CHROMIUM is not None, "chromium must be installed for the browser tests"
    path, url = served
    original = path.read_text()
    errors = []
    with _page(url, errors) as page:
        summary = page.get_by_test_id("summary")
        page.wait_for_function("document.querySelector('[data-testid=summary]').dataset.json !== 'null'")
        opened = json.loads(summary.get_attribute("data-json"))
        # the slider moves the 3-D view
        before = page.evaluate("document.getElementById('view3d').data[0].z")
        page.evaluate("""() => { const s = document.querySelector('[data-testid=driver-roll_input]');
                                 s.value = 10; s.dispatchEvent(new Event('input')); }""")
        page.wait_for_function(f"JSON.stringify(document.getElementById('view3d').data[0].z) !== '{json.dumps(before)}'")
        # point C's x by +0.5
        box = page.get_by_test_id("point-C-x")
        x = float(box.input_value())
        box.fill(repr(x + 0.5))
        box.dispatch_event("change")
        page.wait_for_function("(JSON.parse(document.querySelector('[data-testid=summary]').dataset.json)"
                               " || {surfaces: {right: {}}})"
                               f".surfaces.right.gearing_neutral !== {opened['surfaces']['right']['gearing_neutral']!r}")
        edited = json.loads(summary.get_attribute("data-json"))
        copy = tmp_path / "copy.yaml"
        line = next(ln for ln in original.splitlines() if ln.strip().startswith("C:"))
        copy.write_text(original.replace(line, line.replace(f"[{x:g},", f"[{x + 0.5:g},")))
        assert main(["travel", str(copy), "--json"]) == 0
        assert edited == json.loads(capsys.readouterr().out)
        page.get_by_test_id("undo").click()
        page.wait_for_function("(JSON.parse(document.querySelector('[data-testid=summary]').dataset.json)"
                               " || {surfaces: {right: {}}})"
                               f".surfaces.right.gearing_neutral === {opened['surfaces']['right']['gearing_neutral']!r}")
        page.get_by_test_id("redo").click()
        page.wait_for_function("(JSON.parse(document.querySelector('[data-testid=summary]').dataset.json)"
                               " || {surfaces: {right: {}}})"
                               f".surfaces.right.gearing_neutral === {edited['surfaces']['right']['gearing_neutral']!r}")
        # an edit the linkage cannot assemble: its row turns red with the reason, the page goes on
        page.get_by_test_id("length-CD").fill("10")
        page.get_by_test_id("length-CD").dispatch_event("change")
        page.wait_for_function("document.querySelector('[data-testid=summary]').dataset.json === 'null'")
        row = page.locator("tr.bad")
        assert row.count() == 1 and "rod CD length" in row.inner_text() and "constraint CD misses by" in row.inner_text()
        page.get_by_test_id("undo").click()
        page.wait_for_function("(JSON.parse(document.querySelector('[data-testid=summary]').dataset.json)"
                               " || {surfaces: {right: {}}})"
                               f".surfaces.right.gearing_neutral === {edited['surfaces']['right']['gearing_neutral']!r}")
        assert page.locator("tr.bad").count() == 0
        page.get_by_test_id("save").click()
        page.wait_for_function("document.getElementById('status').textContent === 'saved'")
    assert errors == []
    changed = [(a, b) for a, b in zip(original.splitlines(), path.read_text().splitlines()) if a != b]
    assert len(changed) == 1 and f"{x + 0.5:g}" in changed[0][1]


def test_the_cad_solids_in_the_3d_view(tmp_path):
    pytest.importorskip("OCP", reason="the CAD extra is not installed")
    folder = tmp_path / "cad"
    shutil.copytree(ROOT / "examples" / "aileron_cad", folder)
    errors = []
    with _serve(folder / "aileron_cad.yaml") as url, _page(url, errors) as page:
        meshes = "document.getElementById('view3d').data.filter(t => t.type === 'mesh3d')"
        page.wait_for_function(f"document.getElementById('view3d').data && {meshes}.length > 0")
        stick = f"{meshes}.find(t => t.name.startsWith('stick ')).z"
        page.evaluate(f"window.before = JSON.stringify({stick})")
        page.evaluate("""() => { const s = document.querySelector('[data-testid=driver-roll_input]');
                                 s.value = 10; s.dispatchEvent(new Event('input')); }""")
        page.wait_for_function(f"JSON.stringify({stick}) !== window.before")
    assert errors == []


def test_a_hostile_solid_name_reaches_the_page_as_text(tmp_path):
    # a STEP product named with markup: the page's traces carry it escaped, nothing runs
    pytest.importorskip("OCP", reason="the CAD extra is not installed")
    stepfiles = pytest.importorskip("stepfiles", reason="gmsh builds the test files")
    import yaml

    evil = "<img src=x onerror=window.pwned=1>"

    def parts(occ, s):
        occ.addBox(0, 0, 0, 100, 20, 5)
        occ.addBox(130, -200, -50, 50, 600, 100)

    stepfiles.write(tmp_path / "parts.step", parts, [evil, "block"])
    model = {"name": "evil", "bodies": {"plate": {
        "joint": {"type": "revolute", "parent": "ground", "origin": [0, 0, 0], "axis": [0, 0, 1]},
        "geometry": {"file": "parts.step", "solid": 1}}},
        "points": {"tip": {"body": "plate", "at": [100, 10, 0]}},
        "ground_geometry": {"file": "parts.step", "solid": "block"},
        "drivers": {"turn": {"coordinate": "plate", "motion": {"type": "sine", "amplitude": 20, "frequency": 1}}}}
    (tmp_path / "evil.yaml").write_text(yaml.safe_dump(model))
    errors = []
    with _serve(tmp_path / "evil.yaml") as url, _page(url, errors) as page:
        meshes = "document.getElementById('view3d').data.filter(t => t.type === 'mesh3d')"
        page.wait_for_function(f"document.getElementById('view3d').data && {meshes}.length > 0")
        names = page.evaluate(f"{meshes}.map(t => t.name)")
        box = page.locator("#view3d").bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)   # (a hover label)
        assert any("&lt;img" in n for n in names) and not any("<img" in n for n in names)
        assert page.evaluate("window.pwned === undefined && document.querySelectorAll('img').length === 0")
    assert errors == []
