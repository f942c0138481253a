"""aerolink._compile: the first-use compile notices name kernels that exist; a kernel compiled
against a module that changed since comes from numba's cache no more (the control shows that
numba alone would give the old one)."""
import importlib

import pytest

from aerolink._compile import FAMILIES


@pytest.mark.parametrize("module, name", sorted(FAMILIES))
def test_every_announced_kernel_is_a_numba_kernel_of_its_module(module, name):
    # a kernel renamed without its entry here would be announced as "the kernel <name>"
    kernel = getattr(importlib.import_module(module), name)
    assert kernel.py_func.__name__ == name and kernel.py_func.__module__ == module


def test_a_kernel_compiled_against_a_changed_module_is_compiled_again(tmp_path):
    # numba's cache checks the kernel's own source file only: f reads dep.K when it compiles,
    # and after dep changes a new process gets f from the cache as it was (the control g),
    # unless fresh() flushed it (f)
    import subprocess
    import sys

    (tmp_path / "dep.py").write_text("K = 2.0\n")
    (tmp_path / "user.py").write_text(
        "import numba\nimport dep\nfrom aerolink._compile import fresh\n\n"
        "@numba.njit(cache=True)\ndef f(x):\n    return x * dep.K\n\n"
        "@numba.njit(cache=True)\ndef g(x):\n    return x * dep.K\n\n"
        "fresh([f], dep)\n")
    code = "import user; print(user.f(1.0), user.g(1.0), sum(user.f.stats.cache_hits.values()))"
    run = lambda: subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                                 check=True).stdout.split()
    assert run() == ["2.0", "2.0", "0"]
    assert run() == ["2.0", "2.0", "1"]         # from the cache
    (tmp_path / "dep.py").write_text("K = 3.0\n")
    assert run() == ["3.0", "2.0", "0"]         # compiled again; g stale
    assert run() == ["3.0", "2.0", "1"]         # and cached again
