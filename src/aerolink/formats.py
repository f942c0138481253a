"""Model files by format, chosen by the file's extension (as ``meshio`` does).

- ``.yaml``, ``.yml``: aerolink's own model file (:mod:`aerolink.yamlio`; a file of any
  other extension is read as YAML too);
- ``.adm``: an ADAMS/Solver dataset (:mod:`aerolink.adams`).

:func:`read` returns a :class:`~aerolink.model.Model` whatever the format;
:func:`write` writes one, whole or not at all.  Reading an ADAMS dataset gives
notes (statements skipped, what a MOTION becomes); :func:`read_notes` returns them.
"""
from __future__ import annotations

import os
from pathlib import Path

from .errors import ModelError

FORMATS = {".yaml": "yaml", ".yml": "yaml", ".adm": "adams"}
"""Extension -> format."""


def format_of(path: str | os.PathLike, location: str = "") -> str:
    """The format of `path` by its extension; ModelError for any other."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise ModelError(location, f"cannot tell the format of '{path}' from its extension "
                         f"'{ext or '(none)'}'; use {', '.join(FORMATS)}")
    return FORMATS[ext]


def read_notes(path: str | os.PathLike):
    """(Model, notes) of the model file at `path`: an ADAMS dataset for ``.adm``, else YAML
    (whatever the extension, as model files always were read); notes is empty for YAML."""
    if Path(path).suffix.lower() == ".adm":
        from .adams import read as read_adams

        return read_adams(path)
    from .yamlio import load

    return load(path), []


def read(path: str | os.PathLike):
    """The model in the file at `path` (YAML or ADAMS dataset, by the extension)."""
    return read_notes(path)[0]


def text(model, fmt: str, folder=None):
    """(the model as text in format `fmt`, notes); folder: where it will be written (YAML gives
    geometry files relative to it)."""
    if fmt == "adams":
        from .adams import write_text

        return write_text(model)
    from .yamlio import dumps

    return dumps(model, folder), []


def write(model, path: str | os.PathLike) -> list[str]:
    """Write `model` to `path` in the format of its extension, whole or not at all
    (a temporary file renamed into place); returns the notes (what ADAMS ignores)."""
    from .tables import write_text

    body, notes = text(model, format_of(path), Path(path).parent)
    write_text(path, body)
    return notes
