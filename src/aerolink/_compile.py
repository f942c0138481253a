"""One line on the terminal when numba is about to compile one of aerolink's kernels.

The first run of a command after an install (or after a change to a kernel's
source) compiles the numba kernels that command needs, which takes seconds;
later processes load them from numba's on-disk cache.  numba announces a real
compile (not a load from the cache) with its ``numba:compile`` event.

The command line wraps each command in :func:`notices` (which does not import
numba); the functions that fetch the kernels (``closedform.kernel``,
``reduced._compiled``) call :func:`watch`, so that starting the command line or
running a command without kernels never imports numba.  Only the outermost
compile is announced (a kernel compiled inside another is part of it), each
family once per command.
"""
import contextlib
import contextvars
import functools
import hashlib
import sys
from pathlib import Path

FAMILIES = {
    ("aerolink._kernels", "run_with"): ("the closed-form kinematics kernel", 7),
    ("aerolink._kernels", "equations"): ("the reduced equations of motion", 25),
    ("aerolink._kernels", "derivative"): ("the reduced equations of motion", 25),
    ("aerolink._kernels", "rotvec_jinv"): ("the reduced equations of motion", 25),
    ("aerolink.realtime", "_advance"): ("the fixed-step simulator", 8),
    ("aerolink.dop853", "integrate"): ("the adaptive integrator", 45),
}
"""(module, kernel) -> (what it belongs to, its first-use compile time in s, measured
on two cores of a shared machine; a family's kernels that compile together count once)."""

_SAID: contextvars.ContextVar = contextvars.ContextVar("aerolink_compile_notices", default=None)
"""Within :func:`notices` on a terminal: the families already announced; otherwise None."""


@contextlib.contextmanager
def notices():
    """Announce the kernels compiled inside this block on standard error, if it is a terminal."""
    if not sys.stderr.isatty():
        yield
        return
    token = _SAID.set(set())
    try:
        yield
    finally:
        _SAID.reset(token)


@functools.cache
def watch() -> None:
    """Listen to numba's compile events (once per process; numba must be importable)."""
    from numba.core import event

    class Listener(event.Listener):
        depth = 0

        def on_start(self, ev):
            self.depth += 1
            said = _SAID.get()
            if said is None or self.depth > 1:      # a kernel compiled inside another is part of it
                return
            f = getattr(ev.data.get("dispatcher"), "py_func", None)
            key = (getattr(f, "__module__", None), getattr(f, "__name__", None))
            if key[0] is None or not key[0].startswith("aerolink"):
                return
            what, seconds = FAMILIES.get(key, (f"the kernel {key[1]}", 10))
            if what not in said:
                said.add(what)
                sys.stderr.write(f"aerolink: compiling {what} (first use, about {seconds} s)...\n")
                sys.stderr.flush()

        def on_end(self, ev):
            self.depth -= 1

    event.register("numba:compile", Listener())


def fresh(dispatchers, *modules) -> None:
    """Flush numba's on-disk cache of each of `dispatchers` (numba.njit(cache=True)) compiled
    against other sources of `modules` (the modules whose kernels they call) than the ones
    here now.  numba checks the source file of the kernel itself only: a kernel of another
    file compiled into it (_kernels.derivative into dop853.integrate) could otherwise come
    back from the cache as it was, with another workspace layout, after an upgrade.  A stamp
    beside each cache index holds a hash of those modules' sources at its compile."""
    digest = hashlib.sha256(b"".join(Path(m.__file__).read_bytes() for m in modules)).hexdigest()
    for d in dispatchers:
        cache = getattr(d, "_cache", None)
        folder = getattr(cache, "cache_path", None)
        if folder is None:                       # no disk cache for it (numba found no folder)
            continue
        stamp = Path(folder) / f"{d.py_func.__module__}.{d.py_func.__qualname__}.depends"
        try:
            if stamp.read_text(encoding="ascii") == digest:
                continue
        except OSError:
            pass
        cache.flush()
        try:
            stamp.write_text(digest, encoding="ascii")
        except OSError:                          # a read-only cache: numba will not write it either
            pass
