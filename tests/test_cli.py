"""Command line: ``aerolink check | simulate | sweep`` through ``aerolink.cli.main([...])``.

Exit codes: 0 success, 2 bad input (one line on stderr, no traceback,
nothing written), 3 a linkage that cannot be solved (toggle, assembly, no
convergence; nothing written).  The toggle reference: the seed linkage cannot
pass a stick angle of about 39.2 deg, rod CD goes over centre;
recomputed below from the RSSR closed form of docs/references.md.
"""
from __future__ import annotations

import csv
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aerolink.cli import main

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "examples" / "aileron.yaml"
DATA = Path(__file__).resolve().parent / "data"

BODIES = ["stick", "idler", "bellcrank_r", "aileron_r", "bellcrank_l", "aileron_l"]
POINTS = ["A", "F", "E", "A1", "B", "C", "D", "B1", "C1", "D1", "TE_r", "TE_l", "grip"]
SUFFIXES = ["x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def files(d: Path) -> set[str]:
    return {p.name for p in d.iterdir()}


def one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# ---- check ---------------------------------------------------------------------------------

def test_check_text(capsys):
    assert main(["check", str(SEED)]) == 0
    out = capsys.readouterr().out
    assert "35" in out
    for name in ("stick", "EF", "CD", "C1D1"):
        assert name in out
    assert re.search(r"M\s*=.*=\s*1\b", out)


def test_check_json(capsys):
    assert main(["check", str(SEED), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["constraint_count"] == 35
    assert d["gruebler"] == 1
    assert d["mobility"] == 1
    assert d["redundant"] == []
    assert d["dof_with_drivers"] == 0
    assert len(d["table"]) == 11


def test_check_json_four_bar(capsys):
    assert main(["check", str(DATA / "four_bar.yaml"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert (d["gruebler"], d["mobility"], len(d["redundant"])) == (-2, 1, 3)


# ---- simulate ------------------------------------------------------------------------------

def expected_columns(first: str) -> list[str]:
    cols = [first]
    for prefix in ("q", "qd", "qdd"):
        cols += [f"{prefix}:{b}" for b in BODIES]
    for p in POINTS:
        cols += [f"{p}.{s}" for s in SUFFIXES]
    return cols


def test_simulate_writes_the_csv(tmp_path, capsys):
    out = tmp_path / "run.csv"
    assert main(["simulate", str(SEED), "--t-end", "1", "--dt", "0.1", "-o", str(out)]) == 0
    header, data = read_csv(out)
    assert set(header) == set(expected_columns("time"))
    assert header[0] == "time"
    assert len(header) == 1 + 3 * 6 + 9 * len(POINTS)
    assert data.shape[0] == 11                               # t = 0, 0.1, ..., 1
    np.testing.assert_allclose(data[:, 0], np.linspace(0, 1, 11), atol=1e-12)
    col = {h: data[:, i] for i, h in enumerate(header)}
    # the stick follows its driver: 14.5 sin(pi t) deg
    np.testing.assert_allclose(col["q:stick"], 14.5 * np.sin(np.pi * col["time"]), atol=1e-7)
    np.testing.assert_allclose(col["qd:stick"], 14.5 * np.pi * np.cos(np.pi * col["time"]), atol=1e-6)
    # A = (-80, 0, -120) turns with the stick about the x axis (right-handed): x stays -80,
    # (y, z) = (120 sin q, -120 cos q)
    q = np.radians(col["q:stick"])
    np.testing.assert_allclose(col["A.x"], -80, atol=1e-7)
    np.testing.assert_allclose(col["A.y"], 120 * np.sin(q), atol=1e-7)
    np.testing.assert_allclose(col["A.z"], -120 * np.cos(q), atol=1e-7)
    assert "samples" in capsys.readouterr().out
    assert files(tmp_path) == {"run.csv"}                   # no temporary file left behind


@pytest.mark.parametrize("t_end, dt, rows", [("0", "0.1", 1), ("0.7", "0.1", 8), ("0.9", "0.3", 4),
                                             ("1", "0.25", 5), ("1.05", "0.5", 3)])
def test_simulate_row_count(tmp_path, t_end, dt, rows):
    out = tmp_path / "run.csv"
    assert main(["simulate", str(SEED), "--t-end", t_end, "--dt", dt, "-o", str(out)]) == 0
    _, data = read_csv(out)
    assert data.shape[0] == rows
    np.testing.assert_allclose(data[:, 0], np.arange(rows) * float(dt), atol=1e-12)


def test_simulate_plot_writes_a_png(tmp_path):
    png = tmp_path / "run.png"
    assert main(["simulate", str(SEED), "--t-end", "0.5", "--dt", "0.1", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert files(tmp_path) == {"run.png"}


def test_simulate_without_output_prints_a_summary(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", str(SEED), "--t-end", "0.2", "--dt", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "stick" in out and "aileron_l" in out
    assert files(tmp_path) == set()


# ---- sweep ---------------------------------------------------------------------------------

def test_sweep_writes_the_input_column(tmp_path):
    out = tmp_path / "sweep.csv"
    assert main(["sweep", str(SEED), "--driver", "roll_input", "--from", "0", "--to", "30", "--steps", "7",
                 "-o", str(out)]) == 0
    header, data = read_csv(out)
    assert header[0] == "input" and "time" not in header
    assert set(header) == set(expected_columns("input"))
    assert data.shape[0] == 7
    col = {h: data[:, i] for i, h in enumerate(header)}
    np.testing.assert_allclose(col["input"], np.linspace(0, 30, 7), atol=1e-12)
    np.testing.assert_allclose(col["q:stick"], col["input"], atol=1e-7)
    np.testing.assert_allclose(col["qd:stick"], 1.0, atol=1e-9)     # d(stick)/d(input)
    np.testing.assert_allclose(col["qdd:stick"], 0.0, atol=1e-9)


def test_sweep_single_step(tmp_path):
    out = tmp_path / "one.csv"
    assert main(["sweep", str(SEED), "--driver", "roll_input", "--from", "5", "--to", "5", "--steps", "1",
                 "-o", str(out)]) == 0
    _, data = read_csv(out)
    assert data.shape[0] == 1


# ---- bad input: exit 2, one line, nothing written ------------------------------------------

def _bad_model(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(SEED.read_text().replace("origin: [0, 2500, -120], axis: [0, 0, 1]}", "origin: [0, 2500, -120], axis: [0, 0, 0]}"))
    return p


def _broken_yaml(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("bodies: {stick: [1, 2}\n")
    return p


BAD = {
    "malformed-model": (lambda d: ["simulate", str(_bad_model(d)), "--t-end", "1", "--dt", "0.1"],
                        "bodies.bellcrank_r.joint.axis"),
    "yaml-syntax": (lambda d: ["simulate", str(_broken_yaml(d)), "--t-end", "1", "--dt", "0.1"], "broken.yaml:1"),
    "missing-file": (lambda d: ["simulate", str(d / "none.yaml"), "--t-end", "1", "--dt", "0.1"], "none.yaml"),
    "dt-zero": (lambda d: ["simulate", str(SEED), "--t-end", "1", "--dt", "0"], "--dt"),
    "dt-negative": (lambda d: ["simulate", str(SEED), "--t-end", "1", "--dt", "-0.1"], "--dt"),
    "dt-nan": (lambda d: ["simulate", str(SEED), "--t-end", "1", "--dt", "nan"], "--dt"),
    "t-end-negative": (lambda d: ["simulate", str(SEED), "--t-end", "-1", "--dt", "0.1"], "--t-end"),
    "t-end-inf": (lambda d: ["simulate", str(SEED), "--t-end", "inf", "--dt", "0.1"], "--t-end"),
    "unknown-driver": (lambda d: ["sweep", str(SEED), "--driver", "pitch", "--from", "0", "--to", "10",
                                  "--steps", "3"], "pitch"),
    "steps-zero": (lambda d: ["sweep", str(SEED), "--driver", "roll_input", "--from", "0", "--to", "10",
                              "--steps", "0"], "--steps"),
    "steps-negative": (lambda d: ["sweep", str(SEED), "--driver", "roll_input", "--from", "0", "--to", "10",
                                  "--steps", "-3"], "--steps"),
    "from-nan": (lambda d: ["sweep", str(SEED), "--driver", "roll_input", "--from", "nan", "--to", "10",
                            "--steps", "3"], "--from"),
    "check-malformed": (lambda d: ["check", str(_bad_model(d))], "bodies.bellcrank_r.joint.axis"),
    "check-missing": (lambda d: ["check", str(d / "none.yaml"), "--json"], "none.yaml"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, name):
    make, needle = BAD[name]
    argv = make(tmp_path)
    before = files(tmp_path)
    if argv[0] != "check":
        argv = argv + ["-o", str(tmp_path / "out.csv"), "--plot", str(tmp_path / "out.png")]
    assert main(argv) == 2
    cap = capsys.readouterr()
    line = one_error_line(cap.err)
    assert needle in line
    assert cap.out == ""
    assert files(tmp_path) == before                       # nothing written


@pytest.mark.parametrize("option", ["-o", "--plot"])
def test_output_into_a_missing_directory(tmp_path, capsys, option):
    target = tmp_path / "nodir" / ("out.csv" if option == "-o" else "out.png")
    assert main(["simulate", str(SEED), "--t-end", "0.2", "--dt", "0.1", option, str(target)]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "nodir" in line
    assert files(tmp_path) == set()


def test_zero_axis_message_on_stderr(tmp_path, capsys):
    p = _bad_model(tmp_path)
    assert main(["check", str(p)]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert line.endswith("bodies.bellcrank_r.joint.axis: must be a non-zero 3-vector")
    assert f"{p}:" in line


def test_output_onto_a_directory(tmp_path, capsys):
    (tmp_path / "sub").mkdir()
    code = main(["simulate", str(SEED), "--t-end", "0.2", "--dt", "0.1", "-o", str(tmp_path / "sub")])
    assert code == 2
    one_error_line(capsys.readouterr().err)


def test_unsupported_plot_format(tmp_path, capsys):
    out, png = tmp_path / "out.csv", tmp_path / "out.xyz"
    try:
        code = main(["simulate", str(SEED), "--t-end", "0.2", "--dt", "0.1", "-o", str(out), "--plot", str(png)])
    except ValueError:
        code = None
    assert code == 2
    one_error_line(capsys.readouterr().err)
    assert files(tmp_path) == set()


def test_argparse_errors_exit_2(capsys):
    """Malformed arguments: argparse's usage and message, and main() returns 2."""
    assert main(["simulate", str(SEED), "--t-end", "abc", "--dt", "0.1"]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert main(["frobnicate"]) == 2
    assert main(["--version"]) == 0


# ---- toggle: exit 3, message names CD, nothing written -------------------------------------

def _rot(u, t):
    u = np.asarray(u, float) / np.linalg.norm(u)
    K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def _rssr(O, u, p, Q, L):
    """docs/references.md, RSSR loop: a cos t + b sin t = d."""
    O, u, p, Q = (np.asarray(x, float) for x in (O, u, p, Q))
    u = u / np.linalg.norm(u)
    r = p - O
    r_par = u * (u @ r)
    r_perp = r - r_par
    w = np.cross(u, r)
    c = O + r_par - Q
    return 2 * c @ r_perp, 2 * c @ w, L**2 - c @ c - r_perp @ r_perp


def cd_toggle_angle() -> float:
    """Stick angle (deg) where loop CD reaches dead centre, from the closed forms alone:
    AB loop (stick 2 -> bellcrank_r 4) on the design branch, then |d| / sqrt(a^2 + b^2) = 1
    for the CD loop (bellcrank_r 4 -> aileron_r 5).  Coordinates from examples/aileron.yaml."""
    A, B = np.array([-80, 0, -120.0]), np.array([-80, 2500, -120.0])
    C, D = np.array([-51.423, 2561.284, -120.0]), np.array([600, 2580, -80.0])
    O4, O5 = np.array([0, 2500, -120.0]), np.array([600, 2580, 0.0])
    LAB, LCD = np.linalg.norm(A - B), np.linalg.norm(C - D)

    def ratio(t2):
        a, b, d = _rssr(O4, [0, 0, 1], B, _rot([1, 0, 0], t2) @ A, LAB)
        roots = [math.remainder(math.atan2(b, a) + s * math.acos(d / math.hypot(a, b)), 2 * math.pi)
                 for s in (1, -1)]
        t4 = min(roots, key=abs) if t2 == 0 else roots[branch]
        a, b, d = _rssr(O5, [0, 1, 0], D, O4 + _rot([0, 0, 1], t4) @ (C - O4), LCD)
        return abs(d) / math.hypot(a, b)

    a, b, d = _rssr(O4, [0, 0, 1], B, A, LAB)
    r0 = [math.remainder(math.atan2(b, a) + s * math.acos(d / math.hypot(a, b)), 2 * math.pi) for s in (1, -1)]
    branch = int(np.argmin(np.abs(r0)))               # the design position's branch: t4 = 0 at t2 = 0
    lo, hi = math.radians(30), math.radians(45)
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ratio(mid) < 1 else (lo, mid)
    return math.degrees(lo)


def test_closed_form_toggle_is_near_39_2_deg():
    assert cd_toggle_angle() == pytest.approx(39.2, abs=0.05)


def test_sweep_through_the_toggle_exits_3(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    code = main(["sweep", str(SEED), "--driver", "roll_input", "--from", "0", "--to", "45", "--steps", "46",
                 "-o", str(out), "--plot", str(tmp_path / "sweep.png")])
    assert code == 3
    cap = capsys.readouterr()
    line = one_error_line(cap.err)
    assert re.search(r"\bCD\b", line), line
    angle = float(re.search(r"roll_input\s*=\s*(-?[\d.]+)", line).group(1))
    assert angle == pytest.approx(cd_toggle_angle(), abs=0.1)
    assert files(tmp_path) == set()                        # neither the CSV nor the plot


def test_simulate_through_the_toggle_exits_3(tmp_path, capsys):
    model = tmp_path / "big.yaml"
    model.write_text(SEED.read_text().replace("amplitude: 14.5", "amplitude: 45"))
    out = tmp_path / "run.csv"
    assert main(["simulate", str(model), "--t-end", "0.5", "--dt", "0.05", "-o", str(out)]) == 3
    line = one_error_line(capsys.readouterr().err)
    assert re.search(r"\bCD\b", line), line
    # 45 sin(pi t) = 39.19 deg at t = asin(39.19 / 45) / pi
    t = float(re.search(r"t\s*=\s*([\d.]+)", line).group(1))
    assert t == pytest.approx(math.asin(cd_toggle_angle() / 45) / math.pi, abs=0.01)
    assert files(tmp_path) == {"big.yaml"}


# ---- the module as a script ------------------------------------------------------------------

def test_python_m_aerolink_cli(tmp_path):
    r = subprocess.run([sys.executable, "-m", "aerolink.cli", "check", str(SEED), "--json"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert (d["constraint_count"], d["gruebler"], d["mobility"]) == (35, 1, 1)
    r = subprocess.run([sys.executable, "-m", "aerolink.cli", "check", str(tmp_path / "none.yaml")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    one_error_line(r.stderr)


def test_modes_text_prints_the_normalised_shapes(tmp_path, capsys):
    """A slider (mm) and a disc (deg) coupled by springs: the printed shapes are the
    eigenvectors of K and M written by hand in SI, taken to mm and deg and scaled to a
    largest component of +1 (4 decimals as printed)."""
    from scipy.linalg import eigh

    from aerolink import dumps
    from test_modes import slider_and_disc

    kx, kt, kc, r, m, inertia = 30e3, 40.0, 10e3, 0.05, 2.0, 3000e-6
    K = np.array([[kx + kc, kc * r], [kc * r, kt + kc * r * r]])
    w2, v = eigh(K, np.diag([m, inertia]))
    expected = v * np.array([[1e3], [np.degrees(1.0)]])
    expected /= expected[np.argmax(np.abs(expected), axis=0), [0, 1]]
    p = tmp_path / "sd.yaml"
    p.write_text(dumps(slider_and_disc()))
    assert main(["modes", str(p)]) == 0
    out = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.startswith(("push", "turn"))}
    assert rows["push"][1] == "mm" and rows["turn"][1] == "deg"
    printed = np.array([[float(x) for x in rows[c][2:]] for c in ("push", "turn")])
    np.testing.assert_allclose(printed, expected, atol=6e-5)
    freqs = [float(f) for f in out.splitlines()[0].split(":")[1].split(",")]
    np.testing.assert_allclose(freqs, np.sqrt(w2) / (2 * np.pi), rtol=1e-5)
