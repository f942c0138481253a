"""Model files in YAML: reading (with line numbers in errors) and writing.

Reading rejects duplicate keys (PyYAML would silently keep the last one),
refuses documents whose aliases expand beyond `MAX_NODES` ("billion laughs")
before anything walks the expanded tree, and reports every problem as
``file:line: location: message``.  Writing either dumps a model afresh
(:func:`dumps`) or writes a changed model back into the text it was read from,
keeping the file's comments (:func:`update_text`).
"""
from __future__ import annotations

import io
import os
from collections import Counter
from pathlib import Path
from typing import Any

import yaml
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.representer import RoundTripRepresenter
from ruamel.yaml.scalarfloat import ScalarFloat

from ._schema import show
from .errors import ModelError
from .model import Model, error_from_validation, model_from_dict

MAX_NODES = 1_000_000
"""Largest document the reader accepts, counted in YAML nodes with every alias
expanded (a real model has a few thousand)."""

_MERGE_TAG = "tag:yaml.org,2002:merge"
_VALUE_TAG = "tag:yaml.org,2002:value"


class _Loader(yaml.SafeLoader):
    """Safe loader that refuses duplicate keys and reports bad tagged values with their line."""

    def __init__(self, stream):
        super().__init__(stream)
        self._flattened: set[int] = set()

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)
        except (ValueError, TypeError, KeyError, AttributeError) as e:
            # PyYAML's constructors raise these for explicit tags whose text does
            # not parse, e.g. '!!int fifteen' or '!!timestamp tomorrow'
            raise yaml.constructor.ConstructorError(
                None, None, f"{node.value!r} is not a valid {node.tag.rsplit(':', 1)[-1]} ({type(e).__name__})",
                node.start_mark) from None

    def flatten_mapping(self, node):
        """Resolve the '<<' merge keys of a mapping node in place, as YAML's merge key
        says: a key written in the mapping wins over a merged one, and among merged
        mappings the first that holds a key wins.

        PyYAML's own flattening (6.0.4) keeps the first of two equal keys by the
        identity of their text, so which one wins depends on string interning; and
        its duplicate check would have to run after it, when merged keys look like
        duplicates of written ones.  Here the written keys are checked first, and
        each mapping is flattened once (a merged mapping is flattened by its first user).
        """
        if id(node) in self._flattened:
            return
        self._flattened.add(id(node))
        for key_node, _ in node.value:
            if key_node.tag == _VALUE_TAG:     # '=' is a plain key to a safe loader
                key_node.tag = "tag:yaml.org,2002:str"
        _check_keys(self, node)
        merged, written = [], []
        for key_node, value_node in node.value:
            if key_node.tag != _MERGE_TAG:
                written.append((key_node, value_node))
                continue
            sources = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
            for source in sources:
                if not isinstance(source, yaml.MappingNode):
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        f"expected a mapping or a list of mappings to merge, but found {source.id}",
                        source.start_mark)
                self.flatten_mapping(source)
                merged.extend(source.value)
        if not merged:
            return
        pairs: dict[Any, tuple] = {}
        for key_node, value_node in merged:
            pairs.setdefault(self.construct_object(key_node, deep=True), (key_node, value_node))
        for key_node, value_node in written:
            pairs[self.construct_object(key_node, deep=True)] = (key_node, value_node)
        node.value = list(pairs.values())


def _check_keys(loader: _Loader, node: yaml.MappingNode) -> None:
    """Refuse a key written twice in a mapping, or one that is not a plain scalar."""
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == _MERGE_TAG:
            continue
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)) and key is not None:
            raise yaml.MarkedYAMLError(problem=f"a key must be a plain name, not a {type(key).__name__}",
                                       problem_mark=key_node.start_mark)
        if key in seen:
            raise yaml.MarkedYAMLError(problem=f"duplicate key {show(key)} (first defined on line {seen[key] + 1})",
                                       problem_mark=key_node.start_mark)
        seen[key] = key_node.start_mark.line


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return node.value
    return []


def _check_expansion(root, source: str) -> None:
    """Refuse a node graph whose aliases expand to more than `MAX_NODES` nodes, or
    that contains itself.

    The expanded size of a node is 1 + the sizes of its children, memoised per
    node, so this takes time linear in the composed graph, never expanding it.
    """
    size: dict[int, int] = {}
    open_: set[int] = set()           # nodes whose children are being counted
    aliased = False
    stack = [(root, False)]
    while stack:
        node, closing = stack.pop()
        if closing:
            open_.discard(id(node))
            n = size[id(node)] = 1 + sum(size[id(c)] for c in _children(node))
            if n > MAX_NODES:
                what = "YAML aliases expand to" if aliased else "the file holds"
                raise ModelError("", f"{what} more than {MAX_NODES:,} nodes", f"{source}:{node.start_mark.line + 1}")
        elif id(node) in open_:       # reached again from inside itself
            raise ModelError("", "YAML error: an alias refers to a node that contains it (a recursive alias)",
                             f"{source}:{node.start_mark.line + 1}")
        elif id(node) in size:        # reached again: an alias
            aliased = True
        else:
            open_.add(id(node))
            stack.append((node, True))
            stack.extend((c, False) for c in _children(node))


def _parse(text: str, source: str):
    """The document's node graph and its data (both None for an empty document)."""
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        if node is None:
            return None, None
        _check_expansion(node, source)
        return node, loader.construct_document(node)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = f":{mark.line + 1}" if mark is not None else ""
        what = " ".join(str(x) for x in (e.context, e.problem) if x)
        raise ModelError("", f"YAML syntax error: {what}", f"{source}{line}") from None
    except yaml.reader.ReaderError as e:
        raise ModelError("", f"YAML error: {e.reason} (character {e.character!r} at position {e.position})",
                         source) from None
    except yaml.YAMLError as e:
        raise ModelError("", "YAML error: " + " ".join(str(e).split()), source) from None
    except RecursionError:
        raise ModelError("", "YAML error: the nesting is too deep", source) from None
    finally:
        if loader is not None:
            loader.dispose()


def _line_of(node, location: str) -> int:
    """1-based line of a dotted location in the document: the line of its last key
    found (a missing key is reported at the mapping that lacks it)."""
    line = node.start_mark.line + 1
    rest = location
    while rest:
        if isinstance(node, yaml.MappingNode):
            # a key may itself hold dots (a study's 'points.C.at'): the longest key that fits
            hit = None
            for k, v in node.value:
                if isinstance(k, yaml.ScalarNode) and (rest == k.value or rest.startswith(k.value + ".")):
                    if hit is None or len(k.value) > len(hit[0].value):
                        hit = (k, v)
            if hit is None:
                break
            line = hit[0].start_mark.line + 1
            rest = rest[len(hit[0].value) + 1:]
            node = hit[1]
        elif isinstance(node, yaml.SequenceNode):
            # an item by its index, or a scalar item by its text (a study's 'responses.q:aileron_r@15')
            hit = None
            for i, v in enumerate(node.value):
                for key in {str(i), v.value if isinstance(v, yaml.ScalarNode) else str(i)}:
                    if (rest == key or rest.startswith(key + ".")) and (hit is None or len(key) > len(hit[0])):
                        hit = (key, v)
            if hit is None:
                break
            rest, node = rest[len(hit[0]) + 1:], hit[1]
            line = node.start_mark.line + 1
        else:
            break
    return line


def _located(e: ModelError, node, source: str) -> ModelError:
    return e.with_source(f"{source}:{_line_of(node, e.location)}")


def locate(e: ModelError, path) -> ModelError:
    """`e`, raised while checking the YAML file `path` against something outside it
    (a study or optimisation file against its model), with ``path:line`` of the entry
    at ``e.location``; `e` unchanged without a path."""
    if path is None:
        return e
    try:
        node, _ = _parse(_read(path), str(path))
    except ModelError:                  # the file changed under us: name it without a line
        return e.with_source(str(path))
    return e.with_source(str(path)) if node is None else _located(e, node, str(path))


def loads_text(text: str, source: str = "<string>", base=None) -> Model:
    """Read a model from YAML text (geometry files relative to base, default the working
    folder).  Raises ModelError with ``source:line``."""
    node, data = _parse(text, source)
    if data is None:
        raise ModelError("", "the file is empty", source)
    try:
        return model_from_dict(data, base)
    except ModelError as e:
        raise _located(e, node, source) from None


def _read(path: str | os.PathLike) -> str:
    """The text of a UTF-8 file; ModelError naming the file when it cannot be read."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise ModelError("", "no such file", str(p)) from None
    except IsADirectoryError:
        raise ModelError("", "is a directory, not a file", str(p)) from None
    except OSError as e:
        raise ModelError("", f"cannot read the file ({e.strerror or type(e).__name__})", str(p)) from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw.count(b"\n", 0, e.start) + 1
        raise ModelError("", f"cannot read the file: it is not UTF-8 text (byte 0x{raw[e.start]:02x})",
                         f"{p}:{line}") from None


def load(path: str | os.PathLike) -> Model:
    """Read a model file (YAML).

    Raises
    ------
    ModelError
        For a missing or unreadable file or any problem in it, with file and line.
    """
    return loads_text(_read(path), str(path), Path(path).parent)


def load_validated(path: str | os.PathLike, schema):
    """Read a YAML file into a pydantic `schema` (a study or optimisation file).

    Raises
    ------
    ModelError
        For a missing or unreadable file or any problem in it, with file and line,
        as :func:`load` does for a model.
    """
    from pydantic import ValidationError

    source = str(path)
    node, data = _parse(_read(path), source)
    if data is None:
        raise ModelError("", "the file is empty", source)
    try:
        return schema.model_validate(data)
    except ValidationError as e:
        raise _located(error_from_validation(e), node, source) from None


def written(model: Model, folder=None) -> dict:
    """The plain data of a model as a file in `folder` holds it (:meth:`Model.to_dict`), its
    geometry files relative to folder (a model read from a file holds them absolute; folder
    None: as they are)."""
    data = model.to_dict()
    if folder is not None:
        for g in [b.get("geometry") for b in data["bodies"].values()] + [data.get("ground_geometry")]:
            if g is not None and Path(g["file"]).is_absolute():
                g["file"] = Path(os.path.relpath(g["file"], Path(folder).resolve())).as_posix()
    return data


def dumps(model: Model, folder=None) -> str:
    """YAML text of a model (:func:`written` for the folder it goes to); ``loads_text(dumps(m))
    == m``."""
    return yaml.safe_dump(written(model, folder), sort_keys=False, default_flow_style=None)


# ---- writing a changed model back into its file ----------------------------------------------

def update_text(text: str, model: Model, base=None, folder=None) -> str:
    """The model file `text` rewritten to hold `model`, keeping its comments; base: the folder
    the text's geometry files are relative to (its file's; default the working folder), folder:
    the one the result goes to (default base), the geometry files then relative to it.

    Only the values that differ between the model `text` describes and `model`
    are written (changed leaves and lists, new keys, keys that are gone); the rest
    keeps its text, and defaults the file leaves out stay out.  ``loads_text(result)
    == model``.

    When every change is a value replaced in place or a key added to a flow
    mapping (``{...}``), and the file has no aliases or merge keys, only those
    values' text changes and every other byte stays.  Otherwise the file goes
    through ruamel.yaml's round trip, which keeps comments but not the spacing
    inside flow collections: a flow mapping written over several lines comes
    out on one.

    Raises
    ------
    ModelError
        When `text` is not a valid model.
    """
    old = written(loads_text(text, base=base), base)
    new = written(model, base if folder is None else folder)
    edited = _edit_in_place(text, old, new)
    return edited if edited is not None else _round_trip(text, old, new)


class _NotInPlace(Exception):
    """A change that needs the file's structure rewritten (a block-style key added, a key removed, an alias)."""


def _edit_in_place(text: str, old: dict, new: dict) -> str | None:
    """`text` with the changed values' text replaced, or None if a change is not a plain replacement."""
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    if _has_aliases_or_merges(root):
        return None
    edits: list[tuple[int, int, str]] = []
    try:
        _edits(text, root, old, new, edits)
    except _NotInPlace:
        return None
    for start, end, repl in sorted(edits, reverse=True):
        text = text[:start] + repl + text[end:]
    return text


def _has_aliases_or_merges(root) -> bool:
    seen: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            return True
        seen.add(id(node))
        if isinstance(node, yaml.MappingNode) and any(k.tag == _MERGE_TAG for k, _ in node.value):
            return True
        stack.extend(_children(node))
    return False


def _flow(v) -> str:
    """YAML text of plain data in flow style, as PyYAML reads it back."""
    return yaml.safe_dump([v], default_flow_style=True, sort_keys=False, width=float("inf"),
                          allow_unicode=True).strip()[1:-1]


def _edits(text: str, node, old, new, edits: list) -> None:
    """Collect (start, end, replacement) edits of `text` that make `node` (which
    reads as `old`) read as `new`."""
    if old == new:
        return
    if isinstance(node, yaml.MappingNode) and isinstance(old, dict) and isinstance(new, dict):
        keys = {k.value: (k, v) for k, v in node.value if isinstance(k, yaml.ScalarNode)}
        if old.keys() - new.keys():
            raise _NotInPlace
        added = []
        for k, v in new.items():
            if k in old and k in keys:
                _edits(text, keys[k][1], old[k], v, edits)
            elif k in keys:                        # written as null, which the model leaves out
                raise _NotInPlace
            elif k not in old or old[k] != v:      # a new key, or a default the file leaves out
                added.append(f"{_flow(k)}: {_flow(v)}")
        if added:
            end = node.end_mark.index - 1
            if not node.flow_style or text[end] != "}":
                raise _NotInPlace
            edits.append((end, end, (", " if node.value else "") + ", ".join(added)))
        return
    if (isinstance(node, yaml.SequenceNode) and isinstance(old, list) and isinstance(new, list)
            and len(node.value) == len(old) == len(new)):
        for n, a, b in zip(node.value, old, new):
            _edits(text, n, a, b, edits)
        return
    start, end = node.start_mark.index, node.end_mark.index
    if isinstance(node, yaml.ScalarNode) and node.style in ("|", ">"):
        raise _NotInPlace                          # a block scalar's text runs to the next line
    if not isinstance(node, yaml.ScalarNode) and not node.flow_style:
        raise _NotInPlace
    if "#" in text[start:end]:
        raise _NotInPlace                          # a comment inside the value would be lost
    edits.append((start, end, _flow(new)))


class _Representer(RoundTripRepresenter):
    """ruamel.yaml's round-trip writer, with new values written so that PyYAML (YAML
    1.1, the reader) reads them back as they are: ruamel writes 1e-20 for a float,
    a string to YAML 1.1, and leaves 'yes' or '1:30' unquoted."""


def _represent_float(rep, v: float):
    return rep.represent_scalar("tag:yaml.org,2002:float", yaml.representer.SafeRepresenter().represent_float(v).value)


def _represent_str(rep, s: str):
    if yaml.resolver.Resolver().resolve(yaml.ScalarNode, s, (True, False)) != "tag:yaml.org,2002:str":
        return rep.represent_scalar("tag:yaml.org,2002:str", s, style='"')
    return RoundTripRepresenter.represent_str(rep, s)


def _represent_scalar_float(rep, v):
    # a float read from the file, written as it was, unless ruamel.yaml's rewriting
    # of its digits would change it (it does for some tiny values: 8.670011062908215e-253)
    node = RoundTripRepresenter.represent_scalar_float(rep, v)
    return node if yaml.safe_load(node.value) == v else _represent_float(rep, float(v))


_Representer.add_representer(float, _represent_float)
_Representer.add_representer(ScalarFloat, _represent_scalar_float)
_Representer.add_representer(str, _represent_str)


def _round_trip(text: str, old: dict, new: dict) -> str:
    """`text` through ruamel.yaml's round trip, with the changes of `old` to `new` written in."""
    rt = YAML(typ="rt")
    rt.Representer = _Representer
    rt.preserve_quotes = True
    rt.width = 4096                 # ruamel folds long flow mappings at 80 columns otherwise
    doc = rt.load(text)
    doc = _update(doc, old, new, _shared(doc), False)
    out = io.StringIO()
    rt.dump(doc, out)
    return out.getvalue()


def _shared(doc) -> set[int]:
    """Ids of the collections of a round-trip document reached by more than one path
    (aliases, and mappings merged into others with '<<')."""
    seen: Counter[int] = Counter()
    stack = [doc]
    while stack:
        x = stack.pop()
        if not isinstance(x, (CommentedMap, CommentedSeq)):
            continue
        seen[id(x)] += 1
        if seen[id(x)] > 1:
            continue
        if isinstance(x, CommentedMap):
            stack.extend(x.merge)           # the mappings merged in: each one more path to them
            stack.extend(x.values())        # these include the merged values
        else:
            stack.extend(x)
    return {i for i, n in seen.items() if n > 1}


def _update(doc, old, new, shared: set[int], copy: bool):
    """`doc` (the file's value at one place) made to hold `new`, where it held `old`
    (plain data, as `Model.to_dict`).  A collection reached by several paths, or
    inside one (`copy`), is copied before it changes, so that its other uses stay."""
    if old == new:
        return doc
    if isinstance(doc, CommentedMap) and isinstance(old, dict) and isinstance(new, dict):
        copy = copy or id(doc) in shared
        if copy:
            doc = _copy(doc, CommentedMap(doc.items()))
        for k in old.keys() - new.keys():
            if any(k in m for m in doc.merge):
                doc[k] = None               # a merged key cannot be deleted; null means absent
            elif k in doc:
                del doc[k]
        for k, v in new.items():
            if k in old and k in doc:
                if old[k] != v:
                    doc[k] = _update(doc[k], old[k], v, shared, copy)
            elif k not in old or old[k] != v:    # a new key, or a default the file leaves out
                doc[k] = _fresh(v)
        return doc
    if (isinstance(doc, CommentedSeq) and isinstance(old, list) and isinstance(new, list)
            and len(doc) == len(old) == len(new)):
        copy = copy or id(doc) in shared
        if copy:
            doc = _copy(doc, CommentedSeq(doc))
        for i, (a, b) in enumerate(zip(old, new)):
            if a != b:
                doc[i] = _update(doc[i], a, b, shared, copy)
        return doc
    return _fresh(new)


def _copy(doc, new):
    """`new` (a shallow copy of `doc`) in `doc`'s flow or block style; without its
    anchor, which stays with `doc`, and without its comments, which would be doubled."""
    if doc.fa.flow_style():
        new.fa.set_flow_style()
    return new


def _fresh(v):
    """Plain data as round-trip collections; lists of numbers or names in flow style."""
    if isinstance(v, dict):
        return CommentedMap((k, _fresh(x)) for k, x in v.items())
    if isinstance(v, list):
        seq = CommentedSeq(_fresh(x) for x in v)
        if not any(isinstance(x, (dict, list)) for x in v):
            seq.fa.set_flow_style()
        return seq
    return v
