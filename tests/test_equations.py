"""Symbolic equations (SymPy) against the paper and against the numeric kernel.

The paper's rotation matrices (eqs. 3, 8, 9) and their derivatives (eqs. 13-23,
with eq. 13's slip put right) are checked entry by entry; the symbolic point
positions, velocities and accelerations, evaluated with numbers, must equal
the kinematics solved numerically (an independent route), to 1e-9.
"""
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import aerolink
from aerolink.cli import main
from aerolink.equations import equations

SEED = Path(__file__).resolve().parents[1] / "examples" / "aileron.yaml"


@pytest.fixture(scope="module")
def seed():
    return aerolink.load(SEED)


@pytest.fixture(scope="module")
def eqs(seed):
    return equations(seed)


def _block(eqs, start):
    return next(rows for title, rows in eqs.blocks if title.startswith(start))


def test_rotation_matrices_are_the_papers(eqs):
    mats = {str(lhs): rhs for lhs, rhs in _block(eqs, "Rotation matrices")}
    g, a, b = sp.symbols("gamma_2 alpha_4 beta_5")
    M_gamma = sp.Matrix([[1, 0, 0], [0, sp.cos(g), -sp.sin(g)], [0, sp.sin(g), sp.cos(g)]])     # eq. 3
    M_alpha = sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])     # eq. 3
    M_beta = sp.Matrix([[sp.cos(b), 0, sp.sin(b)], [0, 1, 0], [-sp.sin(b), 0, sp.cos(b)]])      # eq. 9
    assert sp.simplify(mats["M_21"] - M_gamma) == sp.zeros(3)
    assert sp.simplify(mats["M_41"] - M_alpha) == sp.zeros(3)
    assert sp.simplify(mats["M_51"] - M_beta) == sp.zeros(3)
    # eq. 13 corrected: dM_alpha/dt = [[-s, -c, 0], [c, -s, 0], [0, 0, 0]] alpha_dot
    ad = sp.Symbol("alphadot_4")
    dM = sp.Matrix([[-sp.sin(a), -sp.cos(a), 0], [sp.cos(a), -sp.sin(a), 0], [0, 0, 0]]) * ad
    assert sp.simplify(sp.Matrix(mats["Mdot_41"].doit()) - dM) == sp.zeros(3)


def test_rod_equation_in_the_papers_form(eqs):
    lhs, rhs = _block(eqs, "Constraint AB")[0]
    XA, YA, ZA, XB, YB, ZB = sp.symbols("X_A Y_A Z_A X_B Y_B Z_B")
    assert sp.expand(lhs - ((XA - XB) ** 2 + (YA - YB) ** 2 + (ZA - ZB) ** 2)) == 0     # eq. 2
    assert rhs == sp.Symbol("AB") ** 2


def test_symbolic_kinematics_equal_the_numeric_solution(seed, eqs):
    """Positions, velocities and accelerations of every rod end at a simulated instant."""
    res = aerolink.simulate(seed, np.array([0.0, 0.3]))
    q, qd, qdd = (np.radians(a[1]) for a in (res.q, res.qd, res.qdd))
    number = {b: i + 2 for i, b in enumerate(seed.bodies)}
    subs = {sp.Symbol(k): v for k, v in eqs.values.items()}
    for j, body in enumerate(res.coordinates):
        n = number[body]
        base = {"stick": "gamma", "idler": "gamma", "bellcrank_r": "alpha", "bellcrank_l": "alpha"}.get(body, "beta")
        subs |= {sp.Symbol(f"{base}_{n}"): q[j], sp.Symbol(f"{base}dot_{n}"): qd[j], sp.Symbol(f"{base}ddot_{n}"): qdd[j]}
    checked = 0
    for title, rows in eqs.blocks:
        if not title.startswith("Constraint"):
            continue
        for lhs, rhs in rows[1:]:
            name = str(lhs[0])
            kind, point = name.split("_", 1)
            value = np.array(sp.Matrix(rhs).subs(subs).evalf(), dtype=float).ravel()
            p = res.point_names.index(point)
            ref = {"X": res.X, "Xdot": res.V, "Xddot": res.A}[kind][1, p]
            assert np.allclose(value, ref, rtol=0, atol=1e-9 * max(1.0, np.abs(ref).max()))
            checked += 1
    assert checked == 5 * 2 * 3


def test_cli_equations(capsys):
    assert main(["equations", str(SEED), "--latex"]) == 0
    out = capsys.readouterr().out
    assert r"\cos{\left(\gamma_{2} \right)}" in out and r"\dot{M}_{41}" in out
    assert main(["equations", str(SEED), "--text"]) == 0
    assert "Mdot_41" in capsys.readouterr().out


def _xml(fragment):
    """The MathML parsed by an XML parser (character references as the browser reads
    them; HTML's named operator entities such as &InvisibleTimes; dropped)."""
    import re
    import xml.etree.ElementTree as ET

    fragment = re.sub(r"&(?!amp;|lt;|gt;|quot;|apos;|#)\w+;", "", fragment).replace(' xmlns="', ' data-ns="')
    return ET.fromstring("<root>" + fragment + "</root>")


def test_mathml_escapes_names_that_sympy_writes_raw():
    """SymPy's MathML printer writes symbol names into <mi> unescaped; ours must not."""
    payload = "<img src=x onerror=alert(1)>"
    assert f"<mi>{payload}</mi>" in sp.mathml(sp.Symbol(payload), printer="presentation")   # sympy itself
    from aerolink.equations import Equations, mathml

    out = mathml(sp.Symbol(payload) + sp.Symbol(f"X_{payload}&"))
    assert "<img" not in out
    texts = [e.text for e in _xml(out).iter("mi")]
    assert payload in texts and f"{payload}&" in texts            # read back: the names as written
    eq = Equations("m", blocks=[(f"Constraint {payload}", [(sp.Symbol("a"), sp.Symbol("b"))])])
    html = eq.mathml()
    assert "<img" not in html and _xml(html).find("h4").text == f"Constraint {payload}"


def test_time_derivatives_are_dotted_in_mathml_and_latex_and_plain_in_text(eqs):
    html = eqs.mathml()
    assert "gammadot" not in html and "Mdot" not in html and "ddot" not in html
    root = _xml(html)
    dotted = {}
    for sub in root.iter("msub"):
        base, index = list(sub)
        if base.tag == "mover":
            letter, accent = list(base)
            assert base.get("accent") == "true"
            dotted.setdefault((letter.text, index.text), set()).add(accent.text)
    assert dotted[("\u03b3", "2")] == {"\u02d9", "\u00a8"}       # gamma dot 2 and gamma double dot 2
    assert dotted[("M", "21")] == {"\u02d9", "\u00a8"}
    assert dotted[("\u03b1", "4")] == {"\u02d9", "\u00a8"}
    latex = eqs.latex()
    assert r"\dot{\gamma}_{2}" in latex and r"\ddot{\gamma}_{2}" in latex and r"\dot{M}_{21}" in latex
    text = eqs.text()
    assert "gammadot_2" in text and "Mddot_21" in text and "\\" not in text
    assert "gammadot_2 = d(gamma_2)/dt" in text.splitlines()[0]          # the suffixes explained


def test_point_names_are_not_parsed_as_symbol_lists():
    """A name with a colon or a comma is one symbol, not a sympy.symbols range or list."""
    from aerolink.equations import _vector

    v = _vector("X_a:3", "Y_b,c", "Z_d e")
    assert v.shape == (3, 1) and [str(s) for s in v] == ["X_a:3", "Y_b,c", "Z_d e"]
