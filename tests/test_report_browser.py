"""The HTML report in a real browser: headless Chromium (Debian's package).

The page must load from a file with no network and no console errors, show
every plot and the 3-D view, and its animation must advance when Play is
clicked.  A screenshot is saved beside the report.  A report of a model whose
names carry a script payload runs no script and creates no element from it.
Every view of the 3-D scene (whole linkage, plan, each loop's close-up) holds
its points over the whole motion, projected by plotly's own camera matrices.  `.ci/run` installs
chromium and sets AEROLINK_BROWSER_TESTS=1, which turns a missing browser into
a failure instead of a skip.
"""
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import aerolink
from aerolink import report as report_module
from aerolink.cli import main
from aerolink.study import StudyResult

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
REQUIRED = os.environ.get("AEROLINK_BROWSER_TESTS") == "1"
HANG_GUARD = 180_000
"""ms: a generous limit on any one browser step (a 5 MB page on a loaded machine takes
tens of seconds to parse), only so that a hung browser fails instead of waiting forever."""

if CHROMIUM is None and not REQUIRED:
    pytest.skip("chromium is not installed (.ci/run installs it)", allow_module_level=True)
if REQUIRED:
    from playwright import sync_api as playwright
else:
    playwright = pytest.importorskip("playwright.sync_api")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "aileron.html"
    assert main(["report", str(ROOT / "examples" / "aileron.yaml"), "-o", str(out)]) == 0
    return out


def test_report_in_headless_chromium(report):
    assert CHROMIUM is not None, "chromium must be installed for the browser tests"
    errors = []
    with playwright.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=[
            "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
            "--disable-component-update", "--disable-sync"])
        page = browser.new_page(viewport={"width": 1300, "height": 1000})
        page.set_default_timeout(HANG_GUARD)
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        requests = []
        page.on("request", lambda r: requests.append(r.url))
        page.goto(report.as_uri())
        page.wait_for_function("document.querySelectorAll('.js-plotly-plot').length >= 6", timeout=HANG_GUARD)
        n_plots = page.evaluate("document.querySelectorAll('.js-plotly-plot').length")
        assert n_plots >= 6
        # the 3-D view is a WebGL scene with one trace per body, rods, axes and ground points
        traces = page.evaluate("document.getElementById('linkage3d').data.length")
        assert traces == 6 + 3
        assert page.evaluate("document.querySelectorAll('#linkage3d .gl-container').length") == 1
        # the equations are MathML
        assert page.evaluate("document.querySelectorAll('math').length") > 20
        page.wait_for_timeout(1000)
        frame0 = page.evaluate("document.getElementById('linkage3d')._fullLayout.sliders[0].active")
        assert frame0 == 0                              # the animation waits for Play
        page.locator("#linkage3d .updatemenu-button", has_text="Play").click()
        page.wait_for_function("document.getElementById('linkage3d')._fullLayout.sliders[0].active > 3",
                               timeout=HANG_GUARD)
        frame1 = page.evaluate("document.getElementById('linkage3d')._fullLayout.sliders[0].active")
        assert frame1 > frame0
        page.screenshot(path=str(report.with_suffix(".png")), full_page=True)
        browser.close()
    assert report.with_suffix(".png").stat().st_size > 10_000
    assert errors == [], errors
    assert all(u.startswith(("file:", "data:", "about:")) for u in requests), requests


LAUNCH = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
          "--disable-component-update", "--disable-sync"]
PAYLOAD = "<img src=x onerror=alert(1)>"


def _hostile_study():
    rng = np.random.default_rng(0)
    p = rng.normal(size=100)
    name, param = f"max({PAYLOAD})", f"points.{PAYLOAD}.at"
    s = {"mean": 0.0, "std": 1.0, "min": -3.0, "max": 3.0, "p00135": -3.0, "p99865": 3.0, "src": {param: 1.0}}
    return StudyResult({param: p, name: 2 * p, "failed": np.zeros(100, bool)},
                       {"samples": 100, "design": PAYLOAD, "failed": 0, "responses": {name: s}})


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """The seed under a hostile name, with hostile equation names (as a model with such
    names would give them) and a hostile study section."""
    import aerolink.equations as equations_module

    d = tmp_path_factory.mktemp("hostile")
    text = re.sub(r"^name: .*$", f'name: "{PAYLOAD}"', (ROOT / "examples" / "aileron.yaml").read_text(),
                  count=1, flags=re.M)
    (d / "m.yaml").write_text(text)
    model = aerolink.load(d / "m.yaml")
    real = equations_module.equations

    def equations(m):
        eq = real(m)
        eq.blocks.append((f"Constraint {PAYLOAD}", [(sp.Symbol(PAYLOAD), sp.Symbol(f"X_{PAYLOAD}dot"))]))
        return eq

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(equations_module, "equations", equations)
        report_module.write_report(model, d / "hostile.html", t_end=0.4, dt=0.1, study=_hostile_study())
    return d / "hostile.html"


def _browser(pw):
    assert CHROMIUM is not None, "chromium must be installed for the browser tests"
    return pw.chromium.launch(executable_path=CHROMIUM, headless=True, args=LAUNCH)


def test_hostile_names_run_no_script(hostile):
    dialogs, errors = [], []
    with playwright.sync_playwright() as pw:
        browser = _browser(pw)
        page = browser.new_page(viewport={"width": 1300, "height": 1000})
        page.set_default_timeout(HANG_GUARD)

        def on_dialog(d):
            dialogs.append(d.message)
            d.dismiss()

        page.on("dialog", on_dialog)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(hostile.as_uri())
        page.wait_for_function("document.querySelectorAll('.js-plotly-plot').length >= 6", timeout=HANG_GUARD)
        page.wait_for_timeout(1000)                 # time for an image error handler to fire
        assert page.evaluate("document.querySelectorAll('img, [onerror]').length") == 0
        # the names are shown as text
        assert page.evaluate("document.querySelector('h1').textContent") == PAYLOAD
        assert page.evaluate("document.title") == PAYLOAD
        assert page.evaluate(f"[...document.querySelectorAll('h4')].some(h => h.textContent === 'Constraint {PAYLOAD}')")
        assert page.evaluate(f"[...document.querySelectorAll('mi')].some(m => m.textContent === {PAYLOAD!r})")
        assert PAYLOAD in page.evaluate("document.getElementById('hist0').textContent")   # plot title, as text
        browser.close()
    assert dialogs == [] and errors == [], (dialogs, errors)


PROJECT = """(pts) => {
    const sc = document.getElementById('linkage3d')._fullLayout.scene._scene;
    const cp = sc.glplot.cameraParams, ds = sc.dataScale;
    const mul = (M, v) => { const r = [0, 0, 0, 0];
        for (let i = 0; i < 4; i++) for (let n = 0; n < 4; n++) r[n] += M[4 * i + n] * v[i]; return r; };
    return pts.map(p => { const c = mul(cp.projection, mul(cp.view, mul(cp.model, [p[0] * ds[0], p[1] * ds[1], p[2] * ds[2], 1])));
        return [c[0] / c[3], c[1] / c[3], c[3]]; });
}"""


def _elevator_yaml(path):
    path.write_text("""name: elevator circuit, 4 m push rod
bodies:
  stick:     {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 1, 0]}}
  bellcrank: {joint: {type: revolute, parent: ground, origin: [4000, 0, 0], axis: [0, 1, 0]}}
  elevator:  {joint: {type: revolute, parent: ground, origin: [4300, 0, 0], axis: [0, 1, 0]}}
points:
  S:    {body: stick, at: [0, 0, -100]}
  grip: {body: stick, at: [0, 0, 500]}
  B1:   {body: bellcrank, at: [4000, 0, -100]}
  B2:   {body: bellcrank, at: [4000, 0, 100]}
  H:    {body: elevator, at: [4300, 0, 100]}
  TE:   {body: elevator, at: [4800, 0, 0]}
constraints:
  push: {type: rod, between: [S, B1]}
  link: {type: rod, between: [B2, H]}
drivers:
  pitch_input: {coordinate: stick, motion: {type: sine, amplitude: 12, frequency: 0.5}}
""")
    return path


@pytest.mark.parametrize("which", ["aileron", "elevator"])
def test_every_view_holds_the_whole_motion(tmp_path, which):
    src = ROOT / "examples" / "aileron.yaml" if which == "aileron" else _elevator_yaml(tmp_path / "e.yaml")
    model = aerolink.load(src)
    out = tmp_path / "r.html"
    report_module.write_report(model, out)                       # t = 0 to 2 s every 0.02 s
    res = aerolink.simulate(model, np.arange(101) * 0.02)     # the same samples, simulated apart
    loops = report_module.loop_bodies(model)
    with playwright.sync_playwright() as pw:
        browser = _browser(pw)
        page = browser.new_page(viewport={"width": 1300, "height": 1000})
        page.set_default_timeout(HANG_GUARD)
        page.goto(out.as_uri())
        page.wait_for_function("document.getElementById('linkage3d')?._fullLayout?.scene?._scene?.glplot",
                               timeout=HANG_GUARD)
        labels = page.evaluate("document.getElementById('linkage3d').layout.updatemenus[1].buttons.map(b => b.label)")
        assert labels == ["whole linkage", "plan view"] + [f"loop {c}" for c in model.constraints]
        for k, label in enumerate(labels):
            page.evaluate(f"Plotly.relayout('linkage3d', document.getElementById('linkage3d').layout"
                          f".updatemenus[1].buttons[{k}].args[0])")
            page.wait_for_timeout(400)
            if label.startswith("loop "):
                c = label[5:]
                names = set(model.constraints[c].between) | {p for p, pt in model.points.items()
                                                             if pt.body in loops[c]}
            else:
                names = set(model.points)
            pts = np.concatenate([res.point(p) for p in sorted(names)])
            ndc = np.array(page.evaluate(PROJECT, pts.tolist()))
            assert np.all(ndc[:, 2] > 0), label                         # in front of the camera
            assert np.abs(ndc[:, :2]).max() <= 1.0, (label, np.abs(ndc[:, :2]).max(axis=0))
            assert np.abs(ndc[:, :2]).max() > 0.3, label                 # and not lost in the distance
        page.locator("#linkage3d").screenshot(path=str(tmp_path / f"{which}.png"))
        browser.close()
