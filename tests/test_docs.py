"""The README runs as written, and documents every key of the file formats.

- Every ```python block of README.md is executed, each in a fresh namespace, in a
  temporary directory that holds a link to the repository's ``examples/`` (so the
  blocks' ``examples/...`` paths work and the files they write stay out of the
  repository).  A ```yaml block whose first line is ``# file: NAME`` is the file NAME
  of the README's examples (the study and optimisation files) and is written there
  first.
- The optimisation example of the README reaches the Cessna 172 travel it aims at:
  20 deg up and 15 deg down at full stick (JSBSim c172x, citing FAA TCDS 3A12;
  docs/references.md, "Cessna 172 travel"), to 1e-3 deg.
- Every key and every ``type``/unit keyword of the model, study and optimisation
  files (the fields of their pydantic schemas) appears in the README, in backticks.
"""
from __future__ import annotations

import re
import typing
from pathlib import Path

import pytest
from pydantic import BaseModel

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.M | re.S)


def _blocks(lang: str) -> list[tuple[int, str]]:
    """(line number, text) of every fenced block of the given language."""
    return [(README[:m.start()].count("\n") + 1, m.group(2)) for m in FENCE.finditer(README) if m.group(1) == lang]


def _files() -> dict[str, str]:
    """The README's example files: yaml blocks opening with ``# file: NAME``."""
    out = {}
    for _, text in _blocks("yaml"):
        m = re.match(r"# file: (\S+)", text)
        if m:
            out[m.group(1)] = text
    return out


PYTHON = _blocks("python")


def test_the_readme_has_its_examples():
    assert len(PYTHON) >= 2
    assert {"study.yaml", "opt.yaml"} <= set(_files())


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    for name, text in _files().items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("line,text", PYTHON, ids=[f"README.md:{n}" for n, _ in PYTHON])
def test_python_block_runs(workdir, line, text):
    code = compile(text, f"README.md:{line}", "exec")
    exec(code, {"__name__": "__readme__"})          # noqa: S102 - the README's own examples, a fresh namespace


def test_the_optimisation_example_reaches_the_cessna_travel(workdir):
    """The README's opt.yaml aims at 20 deg up / 15 deg down at +-15 deg of stick."""
    import aerolink
    from aerolink.optimize import load_opt, optimize

    res = optimize(aerolink.load("examples/aileron.yaml"), load_opt("opt.yaml"))
    assert res.success
    sweep = aerolink.sweep(res.model, "roll_input", [-15.0, 15.0])
    right = sweep.q[:, sweep.coordinates.index("aileron_r")]
    assert right == pytest.approx([15.0, -20.0], abs=1e-3)       # deg, trailing edge down positive


def _schemas() -> list[type[BaseModel]]:
    from aerolink import elements, model, motion, optimize, study

    out = []
    for mod in (model, elements, motion, study, optimize):
        for obj in vars(mod).values():
            if isinstance(obj, type) and issubclass(obj, BaseModel) and obj.__module__ == mod.__name__:
                out.append(obj)
    return out


def _literals(annotation) -> set[str]:
    """Every string of a Literal inside an annotation (kinds, unit names)."""
    if typing.get_origin(annotation) is typing.Literal:
        return {a for a in typing.get_args(annotation) if isinstance(a, str)}
    return set().union(*(_literals(a) for a in typing.get_args(annotation)))


def test_every_key_of_the_file_formats_is_documented():
    spans = re.findall(r"`([^`\n]+)`", README) + [t for _, t in _blocks("yaml")]
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", " ".join(spans)))
    schemas = _schemas()
    assert {"Model", "Bushing", "StudyFile", "OptFile", "Sine"} <= {s.__name__ for s in schemas}
    missing = []
    for schema in schemas:
        for name, field in schema.model_fields.items():
            for word in {field.alias or name} | _literals(field.annotation):
                if word not in words:
                    missing.append(f"{schema.__name__}.{name}: {word}")
    assert not missing, "not in the README: " + ", ".join(missing)
