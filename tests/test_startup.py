"""The command line starts without the heavy libraries, and says when numba compiles.

Structural tests (which modules a fresh interpreter holds after a command, read from
sys.modules in a subprocess), not timed ones; the times are in benchmarks/startup.py.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEED = str(ROOT / "examples" / "aileron.yaml")
HEAVY = ("scipy", "pandas", "plotly", "numba", "sympy", "pyarrow", "matplotlib", "rich")

TERMINAL = """
import sys
class Terminal:
    '''Standard error as on a terminal (the compile notices are armed there).'''
    def __init__(self, f):
        self.f = f
    def isatty(self):
        return True
    def write(self, s):
        return self.f.write(s)
    def flush(self):
        self.f.flush()
sys.stderr = Terminal(sys.stderr)
"""


def run(code: str, env: dict | None = None) -> subprocess.CompletedProcess:
    p = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=300,
                       env=None if env is None else dict(os.environ, **env))
    assert p.returncode == 0, p.stderr
    return p


def modules_after(code: str) -> set[str]:
    """The top-level packages loaded by `code` in a fresh interpreter (stdout is the command's)."""
    p = run(TERMINAL + code + "\nimport json\n"
            "sys.__stderr__.write('MODULES ' + json.dumps(sorted({m.split('.')[0] for m in sys.modules})) + '\\n')")
    line = [x for x in p.stderr.splitlines() if x.startswith("MODULES ")]
    return set(json.loads(line[0][8:]))


def test_import_cli_loads_no_numerical_library():
    loaded = modules_after("import aerolink.cli")
    assert loaded.isdisjoint(HEAVY + ("numpy",)), loaded & set(HEAVY + ("numpy",))


def test_help_loads_no_numerical_library():
    loaded = modules_after("from aerolink.cli import main\nassert main(['--help']) == 0")
    assert loaded.isdisjoint(HEAVY + ("numpy",)), loaded & set(HEAVY + ("numpy",))


@pytest.mark.parametrize("argv", [["check", SEED], ["check", "--json", SEED]])
def test_check_loads_no_kernel_plotting_or_table_library(argv):
    # on a terminal, where the CLI arms its compile notices: numba still stays out
    loaded = modules_after(f"from aerolink.cli import main\nassert main({argv!r}) == 0")
    assert loaded.isdisjoint(set(HEAVY) - {"scipy"}), loaded & set(HEAVY)


def test_check_json_is_the_seed_structure():
    # seed paper, Table 1: 7 bodies, 35 equations removed, M = 6 (7 - 1) - 35 = 1
    p = run(f"from aerolink.cli import main\nmain(['check', '--json', {SEED!r}])")
    st = json.loads(p.stdout)
    assert (st["bodies"], st["gruebler"], st["mobility"], st["dof_with_drivers"]) == (7, 1, 1, 0)


def test_check_loads_no_scipy():
    loaded = modules_after(f"from aerolink.cli import main\nassert main(['check', {SEED!r}]) == 0")
    assert "scipy" not in loaded


NOTICE = """
import numpy as np
from aerolink._compile import notices, watch
from aerolink._kernels import rotvec_jinv
watch()
with notices():
    th0, J0 = rotvec_jinv(np.eye(3))
    a = 0.3
    th, J = rotvec_jinv(np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]]))
import json
print(json.dumps([list(th0), J0.tolist(), list(th)]))
"""


def notice_lines(stderr: str) -> list[str]:
    return [x for x in stderr.splitlines() if "compiling" in x]


def check_rotation_vectors(stdout: str) -> None:
    # the identity: theta = 0 and J^-1 = I; a turn of 0.3 rad about z: theta = (0, 0, 0.3)
    th0, J0, th = json.loads(stdout)
    assert th0 == [0.0, 0.0, 0.0] and J0 == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    assert th == pytest.approx([0.0, 0.0, 0.3], abs=1e-15)


def test_first_use_says_it_compiles_once_and_cached_use_says_nothing(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path)}            # an empty cache: as after an install
    first = run(TERMINAL + NOTICE, env)
    check_rotation_vectors(first.stdout)
    assert notice_lines(first.stderr) == [x for x in notice_lines(first.stderr)
                                          if x.startswith("aerolink: compiling the reduced equations of motion "
                                                          "(first use, about ")]
    assert len(notice_lines(first.stderr)) == 1, first.stderr         # two calls, one compile, one line
    again = run(TERMINAL + NOTICE, env)                 # the cache just written: nothing to say
    check_rotation_vectors(again.stdout)
    assert notice_lines(again.stderr) == [], again.stderr


def test_no_notice_off_a_terminal(tmp_path):
    p = run(NOTICE, {"NUMBA_CACHE_DIR": str(tmp_path)})  # stderr is a pipe here
    check_rotation_vectors(p.stdout)
    assert notice_lines(p.stderr) == [], p.stderr


LATE = ("aerolink.dynamics", "aerolink.forward", "aerolink.modes", "aerolink.reduced", "aerolink._kernels")
"""The dynamics and its kernels: what `check` has no use for (numba and scipy are
checked above)."""


def test_check_imports_no_dynamics_module():
    p = run("import sys\nfrom aerolink.cli import main\n"
            f"assert main(['check', {SEED!r}]) == 0\n"
            "import json\nprint('AEROLINK ' + json.dumps(sorted(m for m in sys.modules if m.startswith('aerolink'))))")
    line = [x for x in p.stdout.splitlines() if x.startswith("AEROLINK ")]
    loaded = set(json.loads(line[0][9:]))
    assert "aerolink.cli" in loaded and "aerolink.structure" in loaded
    assert loaded.isdisjoint(LATE), loaded & set(LATE)
