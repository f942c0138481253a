"""aerolink._compile: the first-use compile notices name kernels that exist."""
import importlib

import pytest

from aerolink._compile import FAMILIES


@pytest.mark.parametrize("module, name", sorted(FAMILIES))
def test_every_announced_kernel_is_a_numba_kernel_of_its_module(module, name):
    # a kernel renamed without its entry here would be announced as "the kernel <name>"
    kernel = getattr(importlib.import_module(module), name)
    assert kernel.py_func.__name__ == name and kernel.py_func.__module__ == module
