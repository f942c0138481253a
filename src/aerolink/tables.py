"""Output files, written whole or not at all: tables (CSV, Parquet), text, and
the set of files one command writes.

Every file is written to a temporary file beside its target and renamed into
place only when complete, so a failed run never leaves a partial file.
`TableWriter` streams a long run chunk by chunk, so memory holds one chunk.
`Outputs` stages all of a command's files and renames them into place
together, only once the command has succeeded.

Temporaries are named ``.aerolink-<pid>-<random>.<target name>``: the target's
extension is kept (so format detection works on them), and a run removes the
temporaries that a killed run (a process no longer alive) left in the folders
it writes to.
"""
from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from .errors import ModelError

FORMATS = ("csv", "parquet")

_PREFIX = ".aerolink-"
_STARTED = time.time()


def _mktemp(path: Path) -> str:
    fd, tmp = tempfile.mkstemp(prefix=f"{_PREFIX}{os.getpid()}-", suffix=f".{path.name}", dir=path.parent)
    os.close(fd)
    return tmp


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:            # someone else's live process
        return True
    return True


def remove_stale(folder: Path) -> list[Path]:
    """Remove aerolink temporaries in `folder` left by runs that were killed:
    their process is gone and they are older than this run.  Returns what was removed."""
    removed = []
    for f in folder.glob(f"{_PREFIX}*-*"):
        pid = f.name[len(_PREFIX):].split("-", 1)[0]
        try:
            if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)) \
                    and f.stat().st_mtime < _STARTED:
                f.unlink()
                removed.append(f)
        except OSError:                # gone already, or not ours to remove
            continue
    return removed


def _commit(tmp: str, path: Path) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)     # mkstemp makes 0600; a plain new file is what users expect
    os.replace(tmp, path)


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def atomic_write(path, write) -> None:
    """Call ``write(tmp_path)`` on a temporary file beside `path`, then rename it into place."""
    path = Path(path)
    tmp = _mktemp(path)
    try:
        write(tmp)
    except BaseException:
        _discard(tmp)
        raise
    _commit(tmp, path)


def write_text(path, text: str) -> None:
    """A text file (UTF-8), whole or not at all."""
    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)

    atomic_write(path, write)


def write_csv(df, path) -> None:
    """A DataFrame to CSV, full precision, no index."""
    atomic_write(path, lambda tmp: df.to_csv(tmp, index=False, float_format="%.10g"))


def table_format(path) -> str:
    """'csv' or 'parquet' from a file name; ValueError otherwise."""
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise ValueError(f"cannot write '{Path(path).suffix or path}' files; use .csv or .parquet")
    return ext


class ColumnTable:
    """Mixin for result objects that define ``columns() -> {name: (N,) array}``:
    a DataFrame, a whole-or-nothing CSV file, and HTML for Jupyter."""

    def to_pandas(self):
        """All samples as a DataFrame with the file's column names."""
        import pandas as pd

        return pd.DataFrame(self.columns())

    def to_csv(self, path) -> None:
        """Write the CSV file whole or not at all."""
        write_csv(self.to_pandas(), path)

    def _repr_html_(self) -> str:
        from .plotting import repr_html

        return repr_html(self)


class TableWriter:
    """Append column chunks to a CSV or Parquet file; the file appears when the
    ``with`` block ends without an error, and not at all otherwise.

    Examples
    --------
    >>> with TableWriter("out.parquet") as w:       # doctest: +SKIP
    ...     for chunk in chunks:
    ...         w.write({"time": t, "q:stick": q})
    """

    def __init__(self, path):
        self.path = Path(path)
        self.format = table_format(path)
        self.tmp = _mktemp(self.path)
        self._parquet = None
        self._rows = 0

    def write(self, columns: dict) -> None:
        """Append rows given as {name: (N,) array}; the same names every time."""
        if self.format == "csv":
            import pandas as pd

            pd.DataFrame(columns).to_csv(self.tmp, mode="a" if self._rows else "w", header=not self._rows,
                                         index=False, float_format="%.10g")
        else:
            import pyarrow as pa
            import pyarrow.parquet as pq

            table = pa.table(columns)
            if self._parquet is None:
                self._parquet = pq.ParquetWriter(self.tmp, table.schema)
            self._parquet.write_table(table)
        self._rows += len(next(iter(columns.values())))

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if self._parquet is not None:
            self._parquet.close()
        if kind is None:
            _commit(self.tmp, self.path)
        else:
            _discard(self.tmp)
        return False


def _same(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


class Outputs:
    """The files one command writes: checked and staged before the work, renamed
    into place together by `commit` after it, removed by `discard` (or when the
    ``with`` block ends with an error).

    Parameters
    ----------
    inputs : paths of the files the command reads; no output may be one of them.

    Examples
    --------
    >>> with Outputs(["model.yaml"]) as out:          # doctest: +SKIP
    ...     tmp = out.add("run.csv", "--output", {"csv", "parquet"})
    ...     write_csv(df, tmp)
    ...     out.commit()
    """

    def __init__(self, inputs=()):
        self.inputs = [Path(p) for p in inputs if p is not None]
        self.staged: dict[Path, str] = {}

    def add(self, path, option: str, formats=None) -> str | None:
        """Check `path` as the value of `option` and stage it; returns the temporary
        file to write instead of `path` (None when `path` is None).

        Raises ModelError for an empty name, a directory, a missing or read-only
        folder, a format not in `formats`, a path that is one of the inputs or
        already an output.
        """
        if path is None:
            return None
        if not str(path):
            raise ModelError(option, "needs a file name")
        p = Path(path)
        if formats is not None and p.suffix.lower().lstrip(".") not in formats:
            raise ModelError(option, f"cannot write '{p.suffix or path}' files; use one of {', '.join(sorted(formats))}")
        if p.is_dir():
            raise ModelError(option, f"'{path}' is a directory")
        if not p.resolve().parent.is_dir():
            raise ModelError(option, f"folder of '{path}' does not exist")
        for other in self.inputs:
            if _same(p, other):
                raise ModelError(option, f"'{path}' is an input of this command; it is never overwritten")
        for other in self.staged:
            if _same(p, other):
                raise ModelError(option, f"'{path}' is already another output of this command")
        if p.exists() and not p.is_file():
            raise ModelError(option, f"'{path}' is not a regular file")
        remove_stale(p.resolve().parent)
        try:
            tmp = _mktemp(p.resolve())
        except OSError as e:
            raise ModelError(option, f"cannot write in the folder of '{path}' ({e.strerror or e})") from None
        self.staged[p] = tmp
        return tmp

    def commit(self) -> None:
        """Rename every staged file into place."""
        for p, tmp in list(self.staged.items()):
            _commit(tmp, p)
            del self.staged[p]

    def discard(self) -> None:
        """Remove every staged file; the targets stay as they were."""
        for tmp in self.staged.values():
            _discard(tmp)
        self.staged.clear()

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        self.discard()
        return False
