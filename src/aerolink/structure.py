"""Structural analysis: the paper's Table 1, mobility, redundant equations, block order.

- Grubler-Kutzbach: ``M = 6 (nb - 1) - sum(r)`` over every tree joint and loop
  closure (eq. 1 of the seed paper; nb counts the ground).
- True mobility: ``n - rank(Phi_q)`` at the design position, with Phi_q the
  closure Jacobian in the n joint coordinates.  The equations that do not raise
  the rank, taken in file order, are the redundant ones; they are set aside by
  the solvers, as ADAMS does.
- Block order: the square system (independent closures, actuators and
  drivers) permuted to block-triangular form from its sparsity (maximum
  matching, then strongly connected components), so that blocks can be solved
  one after another.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from graphlib import TopologicalSorter

import numpy as np

from .compiled import CompiledModel, compile_model
from .errors import ToggleError
from .constraints import KINDS as CONSTRAINT_KINDS, bodies as closure_bodies
from .joints import KINDS as JOINT_KINDS
from .model import Model

RANK_RTOL = 1e-8
"""A row is dependent when its part outside the span of the rows before it is
below RANK_RTOL times its own norm, or when its norm is below 1e-12 of the
model size (a row that no coordinate moves)."""



def independent_rows(J: np.ndarray, rows, scale: float, basis=None):
    """Greedy rank test in the given row order.

    Parameters
    ----------
    J : (m, n) array; rows : indices into J, in the order to test;
    scale : length used for an all-zero row; basis : (k, n) orthonormal rows
    already accepted (rows independent of these are kept).

    Returns
    -------
    kept, dropped : lists of row indices; basis : (k', n) orthonormal array
    """
    basis = np.zeros((0, J.shape[1])) if basis is None else basis
    kept, dropped = [], []
    for r in rows:
        v = J[r] - basis.T @ (basis @ J[r])
        v = v - basis.T @ (basis @ v)          # second pass: Gram-Schmidt is unstable once
        norm = np.linalg.norm(J[r])
        if norm > 1e-12 * scale and np.linalg.norm(v) > RANK_RTOL * norm:
            kept.append(r)
            basis = np.vstack([basis, v / np.linalg.norm(v)])
        else:
            dropped.append(r)
    return kept, dropped, basis


_INF = 1 << 62          # a level no row reaches (levels are below the row count)


def _matching(adj: list, ncols: int) -> list:
    """Maximum bipartite matching of rows to columns (Hopcroft-Karp).

    Parameters
    ----------
    adj : list of k lists, the columns of each row in ascending order; ncols : column count

    Returns
    -------
    list of k ints, the column matched to each row, -1 for an unmatched row

    Notes
    -----
    The matching is scipy's ``maximum_bipartite_matching(..., perm_type="column")``
    (``_hopcroft_karp`` in scipy 1.17's ``sparse/csgraph/_matching.pyx``), not
    only one of the same size: where several maximum matchings exist the block order
    follows from the one chosen, so the choices are scipy's.  Each phase levels the
    rows by a breadth-first search from the free rows; then, for each free row in
    index order, a depth-first search in the level graph that takes the first free
    column of the current row (in column order) and otherwise descends into its
    next-level rows last-listed first (scipy's stack).  One departure that cannot
    change the result: a row whose search failed is marked and not searched again in
    the phase (scipy searches it again).  Nothing changes while a search fails, and an
    augmentation only removes edges from the level graph (its rows go to level
    ``_INF``, its columns to those rows), so the repeated search fails again with no
    effect; skipping it keeps the search linear where scipy's can revisit a row once
    per path to it.
    """
    k = len(adj)
    x = [-1] * k                     # row -> column
    y = [k] * ncols                  # column -> row; k (an extra vertex) while free
    dist = [0] * (k + 1)
    while True:
        queue = []
        for v in range(k):
            if x[v] < 0:
                dist[v] = 0
                queue.append(v)
            else:
                dist[v] = _INF
        dist[k] = _INF
        head = 0
        while head < len(queue):
            v = queue[head]
            head += 1
            if dist[v] < dist[k]:
                for u in adj[v]:
                    if dist[y[u]] == _INF:
                        dist[y[u]] = dist[v] + 1
                        queue.append(y[u])
        if dist[k] == _INF:
            break
        dead = [False] * k

        def expand(v):
            """(a free column at the next level, None), or (-1, the next-level rows of row v, in column order)."""
            d = dist[v] + 1
            below = []
            for u in adj[v]:
                if dist[y[u]] == d:
                    if y[u] == k:
                        return u, None
                    below.append(y[u])
            return -1, below

        for w in range(k):
            if x[w] >= 0:
                continue
            path, todo = [w], []          # the rows searched, and the rows left below each
            u, below = expand(w)
            while u < 0:
                todo.append(below)
                while path:
                    below = todo[-1]
                    while below and dead[below[-1]]:
                        below.pop()
                    if below:
                        break
                    dead[path.pop()] = True
                    todo.pop()
                if not path:
                    break
                r = todo[-1].pop()
                path.append(r)
                u, below = expand(r)
            if u < 0:
                continue
            for v in reversed(path):         # flip the path: each row takes the next column
                dist[v] = _INF
                x[v], u = u, x[v]
                y[x[v]] = v
    return x


def _strong_components(adj: list) -> list:
    """Strongly connected components of a directed graph (Tarjan, iterative).

    Parameters
    ----------
    adj : list of k lists, the successors of each node in ascending order

    Returns
    -------
    list of k ints, the component of each node

    Notes
    -----
    Components are numbered as scipy's ``connected_components(..., connection="strong")``
    numbers them (Pearce's algorithm in scipy 1.17's ``_traversal.pyx``; scipy 1.18
    searches in another order): in the order the depth-first search completes them, the
    search started at each unvisited node in index order and taking the successors of a
    node last-listed first (scipy pushes them all in order and pops the last).  The
    numbering depends on the search order only: a component completes when its
    first-visited node does, whatever algorithm finds it.
    """
    k = len(adj)
    index = [-1] * k
    low = [0] * k
    label = [-1] * k
    on_stack = [False] * k
    stack, ncomp, count = [], 0, 0
    for root in range(k):
        if index[root] >= 0:
            continue
        index[root] = low[root] = count
        count += 1
        stack.append(root)
        on_stack[root] = True
        frames = [(root, iter(reversed(adj[root])))]
        while frames:
            v, succ = frames[-1]
            for w in succ:
                if index[w] < 0:
                    index[w] = low[w] = count
                    count += 1
                    stack.append(w)
                    on_stack[w] = True
                    frames.append((w, iter(reversed(adj[w]))))
                    break
                if on_stack[w]:
                    low[v] = min(low[v], index[w])
            else:
                frames.pop()
                if frames:
                    p = frames[-1][0]
                    low[p] = min(low[p], low[v])
                if low[v] == index[v]:
                    while True:
                        w = stack.pop()
                        on_stack[w] = False
                        label[w] = ncomp
                        if w == v:
                            break
                    ncomp += 1
    return label


def block_order(sparsity: np.ndarray):
    """Block-triangular order of a square structurally non-singular system.

    Parameters
    ----------
    sparsity : (k, k) bool, row i depends on unknown j

    Returns
    -------
    list of (rows, columns) index lists, in solving order, or None when the
    system is structurally singular.

    Notes
    -----
    A maximum matching gives each row the unknown it solves (:func:`_matching`); row r
    then depends on the row that solves each unknown it uses, and the strongly connected
    components of that graph (:func:`_strong_components`) are the blocks, solved in the
    topological order of graphlib's sorter over the component numbers.  The order, the
    rows within a block (ascending) and the unknown paired with each row are those of
    scipy.sparse.csgraph's route (``maximum_bipartite_matching``, ``connected_components``)
    with scipy 1.17, which this replaces to keep scipy out of ``aerolink check``
    (tests/test_structure.py compares the two).
    """
    k = sparsity.shape[0]
    if k == 0:
        return []
    adj = [np.flatnonzero(row).tolist() for row in np.asarray(sparsity, dtype=bool)]
    match = _matching(adj, k)
    if min(match) < 0:
        return None
    col_row = [0] * k
    for r, c in enumerate(match):
        col_row[c] = r                                 # unknown -> the row that solves it
    # row r depends on the row that solves each unknown it uses
    dep = [sorted({col_row[c] for c in cols}) for cols in adj]
    label = _strong_components(dep)
    ts = TopologicalSorter({i: set() for i in range(max(label) + 1)})
    for r in range(k):
        for s in dep[r]:
            if label[s] != label[r]:
                ts.add(label[r], label[s])
    members = [[] for _ in range(max(label) + 1)]
    for r in range(k):
        members[label[r]].append(r)
    return [(members[comp], [match[r] for r in members[comp]]) for comp in ts.static_order()]


@dataclass(frozen=True)
class Structure:
    """Result of :func:`check`.  ``to_dict()`` is the JSON of ``aerolink check --json``."""

    model_name: str
    table: list
    constraint_count: int
    bodies: int
    coordinates: int
    gruebler: int
    rank: int
    mobility: int
    redundant: list
    drivers: list
    dof_with_drivers: int
    conflicting_drivers: list
    blocks: list | None
    kept_rows: list = field(repr=False)
    block_index: list | None = field(default=None, repr=False)
    """Blocks as (row indices into the compiled rows, coordinate indices), solving order."""
    dead_centres: list = field(default_factory=list)
    """Loops singular at the design position (see :func:`dead_centres`)."""

    def to_dict(self) -> dict:
        return {"model": self.model_name, "table": self.table, "constraint_count": self.constraint_count,
                "bodies": self.bodies, "coordinates": self.coordinates, "gruebler": self.gruebler,
                "rank": self.rank, "mobility": self.mobility, "redundant": self.redundant,
                "drivers": self.drivers, "dof_with_drivers": self.dof_with_drivers,
                "conflicting_drivers": self.conflicting_drivers, "blocks": self.blocks,
                "dead_centres": self.dead_centres}

    def to_pandas(self):
        """The Table 1 rows as a DataFrame."""
        import pandas as pd

        return pd.DataFrame(self.table)

    def _repr_html_(self) -> str:
        from .plotting import repr_html

        return repr_html(self) + (f"<p>Grubler {self.gruebler}, mobility {self.mobility}, redundant "
                                  f"{len(self.redundant)}, dof with drivers {self.dof_with_drivers}</p>")

    def __str__(self) -> str:
        lines = [f"Structure of {self.model_name or 'model'}", "",
                 f"{'bodies i-j':<28} {'type':<5} {'location':<30} {'equations':>9}"]
        for r in self.table:
            pair = f"{r['i']}-{r['j']} ({r['body_i']}-{r['body_j']})"
            lines.append(f"{pair:<28} {r['type']:<5} {r['location']:<30} {r['equations']:>9}")
        lines += [f"{'':<28} {'':<5} {'sum':<30} {self.constraint_count:>9}", "",
                  f"Grubler-Kutzbach  M = 6 (nb - 1) - sum = 6 ({self.bodies} - 1) - {self.constraint_count} = {self.gruebler}",
                  f"true mobility     n - rank(Phi_q) = {self.coordinates} - {self.rank} = {self.mobility}"
                  + ("" if self.mobility == self.gruebler else f"  (Grubler is off by the {len(self.redundant)} redundant equations)")]
        if self.redundant:
            lines.append("redundant equations (set aside by the solvers): "
                         + ", ".join(f"{r['equation']}" for r in self.redundant))
        else:
            lines.append("redundant equations: none")
        lines.append(f"drivers           {', '.join(self.drivers) or 'none'}")
        lines.append(f"dof with drivers  {self.dof_with_drivers}")
        if self.conflicting_drivers:
            lines.append("drivers that conflict with the constraints: " + ", ".join(self.conflicting_drivers)
                         + (" (from the dead centre below)" if self.dead_centres else ""))
        lines += [dead_centre_message(d) for d in self.dead_centres]
        if self.blocks:
            lines.append("solution order (block-triangular): " + "; ".join(
                f"[{', '.join(b['equations'])}] -> [{', '.join(b['unknowns'])}]" for b in self.blocks))
        return "\n".join(lines)


def dead_centres(cm: CompiledModel, J: np.ndarray) -> list:
    """The loops that are singular at the design position, with Jacobian J (m, n) there.

    Where the closures and the drivers make a square system whose sparsity allows
    a solution (a complete matching) but whose Jacobian loses rank, the rank is
    lost by the geometry: each diagonal block of the block-triangular order whose
    own matrix is singular is a dead centre.  A block of one rod and one coordinate
    is singular when the rod stands normal to the path of the point it moves (its
    transmission angle is 0 and its closed-form toggle ratio 1).  A structurally
    over- or under-determined system (a driver on a coordinate the linkage already
    fixes, redundant closures) is not a dead centre and gives an empty list.

    Returns
    -------
    list of dicts: ``constraints`` and ``unknowns`` of the block; for a one-rod block
    also ``rod``, ``point`` (the rod end the coordinate moves), ``body`` and
    ``transmission_angle`` (deg, asin of the rod's direction against the point's path).
    """
    if cm.m != cm.n:
        return []
    order = block_order(cm.structure())
    if order is None:
        return []
    X = cm.positions(np.zeros((1, cm.n)))
    JX = cm.point_jacobian(X, cm.frames(np.zeros((1, cm.n)))[2])[0]      # (np, 3, n)
    out = []
    for r, cols in order:
        scale = np.linalg.norm(J[r], axis=1).max(initial=0.0)
        if scale == 0.0 or np.linalg.svd(J[np.ix_(r, cols)], compute_uv=False).min() > RANK_RTOL * scale:
            continue
        entry = {"constraints": list(dict.fromkeys(cm.rows[i].owner for i in r)),
                 "unknowns": [cm.coordinates[c] for c in cols]}
        if len(r) == 1 and r[0] in set(cm.rod_row.tolist()):
            k = int(np.flatnonzero(cm.rod_row == r[0])[0])
            j = cols[0]
            p, q = (int(x) for x in cm.rod_points[k])
            if not cm.ancestors[cm.point_body[p], j]:
                p, q = q, p
            d, w = X[0, p] - X[0, q], JX[p, :, j]
            c = abs(d @ w) / max(np.linalg.norm(d) * np.linalg.norm(w), 1e-300)
            b = cm.point_body[p]
            entry |= {"rod": cm.rod_names[k], "point": cm.point_names[p], "body": cm.body_names[b],
                      "transmission_angle": float(np.degrees(np.arcsin(min(c, 1.0))))}
        out.append(entry)
    return out


def dead_centre_message(entry: dict) -> str:
    """One line for an entry of :func:`dead_centres`."""
    if "rod" in entry:
        return (f"rod {entry['rod']} is at a dead centre at the design position (it stands normal to the path of "
                f"point {entry['point']} on {entry['body']}: transmission angle {entry['transmission_angle']:.3g} "
                f"deg, toggle ratio 1), so {entry['unknowns'][0]} is not determined there; draw the linkage away "
                "from the dead centre")
    return (f"the loop of {', '.join(entry['constraints'])} is singular at the design position (a dead centre): "
            f"{', '.join(entry['unknowns'])} not determined there")


def raise_dead_centre(st: Structure) -> None:
    """Raise ToggleError naming the first loop at a dead centre at the design
    position (see :func:`dead_centres`), if there is one."""
    if st.dead_centres:
        first = st.dead_centres[0]
        raise ToggleError(dead_centre_message(first), constraint=first.get("rod", first["constraints"][0]), at=0.0)


def _table(model: Model, cm: CompiledModel) -> list:
    number = {model.ground: 1} | {b: i + 2 for i, b in enumerate(model.bodies)}
    rows = []
    for b, body in model.bodies.items():
        jt = body.joint
        origin = getattr(jt, "origin", None)
        loc = f"O{number[b]}" + (f" ({', '.join(f'{x:g}' for x in origin)})" if origin is not None else "")
        rows.append({"i": number[jt.parent], "j": number[b], "body_i": jt.parent, "body_j": b,
                     "name": b, "type": JOINT_KINDS[jt.type].symbol, "location": loc,
                     "equations": JOINT_KINDS[jt.type].equations})
    actuators = {d.constraint for d in model.drivers.values() if d.constraint is not None}
    for name, c in model.constraints.items():
        bi, bj = closure_bodies(model, c)
        if number[bi] > number[bj]:
            bi, bj = bj, bi
        actuator = name in actuators
        rows.append({"i": number[bi], "j": number[bj], "body_i": bi, "body_j": bj, "name": name,
                     "type": "SPS" if actuator else CONSTRAINT_KINDS[c.type].symbol,
                     "location": "-".join(c.between) + (" (driven rod)" if actuator else ""),
                     "equations": 0 if actuator else CONSTRAINT_KINDS[c.type].equations})
    rows.sort(key=lambda r: (r["i"], r["j"]))
    return rows


def analyse(cm: CompiledModel, model: Model | None = None, at=None) -> Structure:
    """Structural analysis of a compiled model (see :func:`check`), at the design
    position or at the coordinates `at` (kernel units)."""
    J = cm.jacobian(np.zeros((1, cm.n)) if at is None else np.asarray(at, dtype=float)[None])[0]
    closure = [i for i, r in enumerate(cm.rows) if r.kind == "closure"]
    driving = [i for i, r in enumerate(cm.rows) if r.kind != "closure"]
    kept, dropped, basis = independent_rows(J, closure, cm.size)
    kept_d, dropped_d, _ = independent_rows(J, driving, cm.size, basis)
    rank = len(kept)
    all_rows = kept + kept_d
    blocks = index = None
    if len(all_rows) == cm.n:
        order = block_order(cm.structure()[all_rows])
        if order is not None:
            index = [([all_rows[r] for r in rows], cols) for rows, cols in order]
            blocks = [{"equations": [cm.rows[r].label for r in rows],
                       "unknowns": [cm.coordinates[c] for c in cols]} for rows, cols in index]
    table = _table(model, cm) if model is not None else []
    count = sum(r["equations"] for r in table)
    nb = len(cm.body_names) - int(np.count_nonzero(cm.virtual)) + 1
    return Structure(
        model_name=model.name if model is not None else "", table=table, constraint_count=count,
        bodies=nb, coordinates=cm.n, gruebler=6 * (nb - 1) - count, rank=rank, mobility=cm.n - rank,
        redundant=[{"equation": cm.rows[r].label, "constraint": cm.rows[r].owner} for r in dropped],
        drivers=list(cm.driver_names), dof_with_drivers=cm.n - rank - len(kept_d),
        conflicting_drivers=[cm.driver_names[list(cm.driver_row).index(r)] for r in dropped_d], blocks=blocks,
        kept_rows=sorted(all_rows), block_index=index,
        dead_centres=dead_centres(cm, J) if dropped or dropped_d or len(all_rows) < cm.n else [])


def check(model: Model) -> Structure:
    """Structural analysis of a model at its design position.

    Returns
    -------
    Structure
        Table 1 rows (body pair, joint type, location, equations removed), their
        sum, the Grubler-Kutzbach mobility, the true mobility from the rank of
        the closure Jacobian, the redundant equations with their constraints,
        the degrees of freedom left once the drivers act, and the block order.
    """
    return analyse(compile_model(model), model)


def free_coordinates(model, at=None):
    """The model with a coordinate driver on each coordinate that neither the
    constraints nor the drivers fix (e.g. a loop opened by a bushing or a spring in
    place of a rod, or a free body held by a rod), so that forward dynamics takes
    it as an independent coordinate; and the names of those coordinates.  Picked
    greedily in body order by the rank of the Jacobian at the design position;
    with `at` (coordinates, kernel units), the ones that leave the best
    conditioned dependent set there (QR with column pivoting of the closure rows
    over the undriven coordinates, lengths scaled by the model size): forward
    dynamics picks again so where its dependent coordinates near a singular set."""
    from .model import model_from_dict

    cm = compile_model(model)
    st = analyse(cm, model, at)
    raise_dead_centre(st)        # a rank lost at a dead centre is not a freedom
    if st.dof_with_drivers <= 0:
        return model, ()
    if at is None:
        J = cm.jacobian(np.zeros((1, cm.n)))[0]
        _, _, basis = independent_rows(J, st.kept_rows, cm.size)
        E = np.eye(cm.n)
        kept, _, _ = independent_rows(E, range(cm.n), 1.0, basis)
    else:
        from scipy.linalg import qr

        closure = [r for r in st.kept_rows if cm.rows[r].kind != "driver"]
        open_ = [j for j in range(cm.n) if j not in set(cm.driver_coord.tolist())]
        J = cm.jacobian(np.asarray(at, dtype=float)[None])[0][np.ix_(closure, open_)]
        _, _, pivots = qr(J * np.where(cm.is_angle[open_], 1.0, cm.size), pivoting=True, mode="economic")
        kept = sorted(open_[p] for p in pivots[len(closure):])
    d = model.to_dict()
    used = set(d["bodies"]) | {model.ground} | {n for sec in ("points", "constraints", "drivers", "surfaces",
                                                              "loads", "elements") for n in d.get(sec, {})}
    free = []
    for j in kept:
        body = cm.coordinates[j]
        name = f"free_{body.replace('.', '_')}"
        while name in used:
            name += "_"
        used.add(name)
        d.setdefault("drivers", {})[name] = {"coordinate": body, "motion": {"type": "constant", "value": 0.0}}
        free.append(body)
    return model_from_dict(d), tuple(free)
