"""Member stiffness, circuit stretch and free play: how much a surface gives with the input held.

A rod with an axial rigidity (``ea``, or E A of its ``section``) is rigid in
kinematics and statics (its force is the rigid linkage's, to first order in the
deflections) and a spring of stiffness k = EA / L in dynamics and modes
(:func:`compliant`, which :class:`aerolink.dynamics.Dynamics` applies).  So are a
coupler with a torsional ``stiffness`` (a torque tube: a spring on its twist) and
a cable circuit (a coupler with ``cables``: the cables carry it,
:mod:`aerolink.cables`).

With the input locked, a member's stretch e turns the surface by g e, where g
is the surface's rotation per unit extension of that member (its gearing,
found by driving the member's length in the kinematics; for a coupler, by
turning its second body with the first held).  Under a hinge moment M, virtual
work gives the member force F = M g, so its stretch is M g / k and the
surface's flexibility is the series sum

    1 / K = sum over members of g^2 / k,

each member's share of it g^2 / k K.  A circuit's two runs act in parallel:
its k is the sum of k_i (dL_i/dq)^2 over its taut runs.

Free play.  A rod's free play p (the axial lost motion of its end bearings)
lets the surface move |g| p with no load; a revolute joint's ``free_play`` is
its pin's diametral clearance, the body shifting p/2 toward the load each way.
:func:`measure_free_play` simulates the maintenance measurement: the surface
loaded both ways at small loads with the input held, the member lengths set to
their stretched and played-out values and each played pin's body moved against
its bore (along the reaction of the hinge moment, normal to the axis, with all
it carries), the surface angle solved by the kinematics (nonlinear geometry),
the two load-deflection lines extrapolated to zero load, and the gap between
them taken.

Units: angles in radians inside, the model's angle unit in results (``_deg``
fields in degrees); moments in force x model length; stiffness per radian.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .elements import with_point_mass
from .errors import ModelError
from .joints import kind as joint_kind


def compliant_rods(model) -> list[str]:
    """The rods with an axial rigidity that no driver drives (a driven rod, an actuator, keeps the
    length its driver gives), in file order."""
    driven = {dr.constraint for dr in model.drivers.values() if dr.constraint is not None}
    return [n for n, c in model.constraints.items()
            if c.type == "rod" and c.rigidity() is not None and n not in driven]


def compliant_couplers(model) -> list[str]:
    """The couplers that give in the compliant analyses: cable circuits and those with a
    torsional stiffness (torque tubes), in file order."""
    return [n for n, c in model.constraints.items() if c.type == "coupler" and (c.cables or c.stiffness)]


def compliant(model):
    """The model for dynamics: each rod with an axial rigidity (but a driven one) becomes a
    spring of stiffness EA / L at its length L (the loop opens: its coordinates become free),
    its mass lumped half at each end into the end bodies (as the rigid rod's is); each cable
    circuit's coupler goes, its cables carrying it (:mod:`aerolink.cables`), and a coupler
    with a torsional stiffness becomes a coupler spring on its twist.  The coordinates
    they free start where the rigid linkage is assembled at the model's `initial` state (its
    rates), moved to the static equilibrium of the springs and cables there (`_preloaded`).
    The model itself if nothing is compliant.  A rod's free play is refused here: the springs
    have no dead band."""
    for n, c in model.constraints.items():
        if c.type == "rod" and c.free_play:
            raise ModelError(f"constraints.{n}.free_play", "a rod's free play is taken by aerolink stiffness "
                             "only; dynamics and modes do not model it (remove it for them)")
    for b in played_joints(model):
        raise ModelError(f"bodies.{b}.joint.free_play", "a joint's free play is taken by aerolink stiffness only; "
                         "dynamics and modes do not model it (remove it for them)")
    names = compliant_rods(model)
    couplers = compliant_couplers(model)
    if not names and not couplers:
        return model
    from .dynamics import Dynamics
    from .model import model_from_dict
    from .structure import free_coordinates

    rigid = Dynamics(model, compliant=False)
    q, qd, _, _ = rigid.state(*rigid.initial(), np.zeros(rigid.cm.n))
    to_model = np.where(rigid.cm.is_angle, 1.0 / model.angle_scale(), 1.0)
    d = model.to_dict()
    for name in names:
        c = model.constraints[name]
        length = model.rod_length(name)
        if c.mass:
            for p in c.between:
                body = model.points[p].body
                if body == model.ground:
                    continue
                b = d["bodies"][body]
                I0 = b.get("inertia", [0.0] * 6)
                I0 = np.array([[I0[0], I0[3], I0[4]], [I0[3], I0[1], I0[5]], [I0[4], I0[5], I0[2]]])
                m, com, I = with_point_mass(b.get("mass", 0.0), b.get("com"), I0, 0.5 * c.mass,
                                            model.points[p].at)
                b.update(mass=m, com=list(com), inertia=[I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
        del d["constraints"][name]
        d.setdefault("elements", {})[name] = {"type": "spring", "between": list(c.between),
                                             "stiffness": c.rigidity() / length, "free_length": length}
    for name in couplers:
        c = d["constraints"].pop(name)
        if "stiffness" in c:                # a torque tube: a spring on its twist
            d.setdefault("elements", {})[name] = {"type": "coupler_spring", "between": c["between"],
                                                 "ratio": c["ratio"], "stiffness": c["stiffness"]}
    out = model_from_dict(d)
    _, free = free_coordinates(out)
    index = {c: j for j, c in enumerate(rigid.cm.coordinates)}
    d["initial"] = dict(d.get("initial", {}))
    freed = [c for c in free if c not in d["initial"]]
    for c in freed:
        j = index[c]
        d["initial"][c] = {"q": float(q[j] * to_model[j]), "qd": float(qd[j] * to_model[j])}
    return _preloaded(model_from_dict(d), freed)


EQUILIBRIUM_TOL = 1e-10
"""Relative tolerance of the freed coordinates' static equilibrium (scipy.optimize.root's xtol)."""


def _preloaded(model, freed):
    """The model with the `freed` coordinates' initial values moved to where, at rest and the
    other independent coordinates held, their applied forces balance: the springs that stand for
    the rods start loaded, as the rigid rods are at the initial state.  The reduced forces of
    those coordinates solved for zero by MINPACK's hybrid (damped Newton) method, relative step
    tolerance EQUILIBRIUM_TOL; the rates stay those of the rigid linkage."""
    from .dynamics import Dynamics
    from .model import model_from_dict

    if not freed:
        return model
    dyn = Dynamics(model)
    cm = dyn.cm
    z, zd = dyn.initial()
    idx = [k for k, d in enumerate(cm.driver_names) if dyn.model.drivers[d].coordinate in freed]
    scale = np.array([1.0 if cm.is_angle[cm.driver_coord[k]] else model.size() for k in idx])
    guess = dyn.state(z, np.zeros_like(z), np.zeros(cm.n))[0]

    def forces(zf):
        zz = z.copy()
        zz[idx] = zf
        return dyn.equations(0.0, zz, np.zeros_like(zz), guess).Fr[idx] * scale

    from scipy.optimize import root

    # a damped Newton (MINPACK's hybrid method): the springs may give no stiffness to first order
    # where a rod starts in line with its crank (a dead centre), with an equilibrium close by
    sol = root(forces, z[idx], method="hybr", options={"xtol": EQUILIBRIUM_TOL})
    if not sol.success or not np.all(np.isfinite(sol.x)):
        from .errors import SolveError

        raise SolveError("the springs that stand for the rods with an axial rigidity find no static equilibrium "
                         f"at the initial state ({sol.message})")
    z[idx] = sol.x
    d = model.to_dict()
    for k in idx:
        c = dyn.model.drivers[cm.driver_names[k]].coordinate
        d["initial"][c]["q"] = float(z[k] / cm.driver_scale[k])
    return model_from_dict(d)


@dataclass(frozen=True)
class Stiffness:
    """A surface's stiffness against its hinge moment with the input held.

    stiffness : hinge moment per radian of surface deflection (force x length / rad)
    per_unit : the same per model angle unit (per degree in a degree model)
    gearing : {member: g, surface rotation per unit extension, rad per length} (a cable
        circuit's: per rad of its stretch at its quadrant)
    member_stiffness : {member: k = EA / L, force per length} (a cable circuit's: sum of
        k_i (dL_i/dq)^2 over its taut runs, force x length per rad)
    couplers : the members that are couplers (cable circuits, torque tubes): their
        stiffness per rad of twist, their gearing rad per rad
    notes : what the stretch met (a circuit's run going slack under the moment)
    shares : {member: its fraction of the surface's flexibility}
    stretch : the surface's deflection under `moment` (model angle unit), 0 without one
    moment : the hinge moment used for `stretch`
    free_play : the surface's lost motion from the members' free play (model angle unit)
    free_play_te : the same at the trailing edge, model length (None without a surface entry)
    """

    surface: str
    lock: str
    at: float
    stiffness: float
    per_unit: float
    gearing: dict
    member_stiffness: dict
    shares: dict
    stretch: float
    moment: float
    free_play: float
    free_play_te: float | None
    units: dict
    couplers: tuple = ()
    notes: tuple = ()

    def to_dict(self) -> dict:
        """Plain data (JSON): an infinite stiffness (no member with a rigidity) is None."""
        finite = math.isfinite(self.stiffness)
        return {"surface": self.surface, "lock": self.lock, "at": self.at,
                "stiffness": self.per_unit if finite else None,
                "stiffness_per_rad": self.stiffness if finite else None, "shares": dict(self.shares), "stretch": self.stretch,
                "moment": self.moment, "free_play": self.free_play, "free_play_te": self.free_play_te,
                "gearing": dict(self.gearing), "member_stiffness": dict(self.member_stiffness),
                "couplers": list(self.couplers), "notes": list(self.notes), "units": self.units}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame({"member": list(self.shares), "gearing": [self.gearing[m] for m in self.shares],
                             "stiffness": [self.member_stiffness[m] for m in self.shares],
                             "share": list(self.shares.values())})

    def __str__(self) -> str:
        u = self.units
        lines = [f"surface {self.surface}, {self.lock} held at {self.at:g} {u['input']}",
                 f"stiffness {self.per_unit:.6g} {u['force']}*{u['length']}/{u['angle']} "
                 f"({self.stiffness:.6g} per rad)" if math.isfinite(self.stiffness) else
                 "stiffness: rigid (no rod has an axial rigidity)"]
        for m, share in self.shares.items():
            per = ("*" + u["length"] + "/rad", "rad/rad") if m in self.couplers else ("/" + u["length"], "rad/" + u["length"])
            lines.append(f"  {m:<20} k = {self.member_stiffness[m]:.6g} {u['force']}{per[0]}, "
                         f"g = {self.gearing[m]:.6g} {per[1]}, share {100 * share:.1f}%")
        if self.moment:
            lines.append(f"stretch {self.stretch:.6g} {u['angle']} under a hinge moment of {self.moment:g} "
                         f"{u['force']}*{u['length']}")
        te = "" if self.free_play_te is None else f", {self.free_play_te:.6g} {u['length']} at the trailing edge"
        lines.append(f"free play {self.free_play:.6g} {u['angle']}{te}")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def _surface(model, surface: str | None) -> tuple[str, str | None]:
    """(the surface's body, its name or None): the named surface, a body, or the model's only surface."""
    if surface is None:
        if len(model.surfaces) != 1:
            raise ModelError("surface", "name the surface (--surface): the model has "
                             f"{len(model.surfaces) or 'no'} surface entries")
        surface = next(iter(model.surfaces))
    if surface in model.surfaces:
        return model.surfaces[surface].body, surface
    if surface in model.bodies and joint_kind(model.bodies[surface].joint).hinge:
        return surface, None
    raise ModelError("surface", f"unknown surface '{surface}' (surfaces: {', '.join(model.surfaces) or 'none'}; "
                     "or a body on a revolute joint)")


def _held(model, lock: str, at: float, rods=()):
    """The model with only `lock` driven (held at `at`) and a driver on each rod of `rods`."""
    from .model import model_from_dict

    model.check_driver(lock, "lock")
    d = model.to_dict()
    d["drivers"] = {lock: {**d["drivers"][lock], "motion": {"type": "constant", "value": at}}}
    d["drivers"][lock].pop("force", None)
    for r in rods:
        d["drivers"][f"stretch_{r}"] = {"constraint": r, "motion": {"type": "constant", "value": 0.0}}
    return model_from_dict(d)


def gearings(model, lock: str, at: float, body: str, rods) -> dict:
    """{rod: d(surface angle)/d(rod extension)} with the input held, rad per model length."""
    from .kinematics import Kinematics

    out = {}
    k = model.angle_scale()
    kin = Kinematics(_held(model, lock, at, rods))      # every rod's length driven, each swept in turn
    for r in rods:
        res = kin.sweep(f"stretch_{r}", np.array([0.0]))
        out[r] = float(res.qd[0, res.coordinates.index(body)]) * k + 0.0
    return out


def _gearing_and_rigidity(model, lock, at, body):
    """({member: g}, {member: k}) of the rods with a rigidity or a free play (g rad per length,
    k force per length), and of the compliant couplers (g rad per rad of twist, k moment per
    rad: `_coupling`)."""
    couplers = compliant_couplers(model)
    in_circuit = {c for n in couplers for c in (model.constraints[n].cables or ())}
    for n, el in model.elements.items():
        if n in in_circuit:
            continue
        raise ModelError(f"elements.{n}", f"a {el.type} is not taken by the stiffness analysis yet (it takes the "
                         "rods with an axial rigidity, the compliant couplers and the cable circuits; an element "
                         "would add stiffness in parallel)")
    target = model.drivers[model.check_driver(lock, "lock")].constraint
    if target is not None and model.constraints[target].type == "rod" and (
            model.constraints[target].rigidity() is not None or model.constraints[target].free_play):
        raise ModelError("lock", f"'{lock}' drives rod {target}, a member of the circuit: hold another driver "
                         "(the stiffness is the surface's with the input held)")
    rods = compliant_rods(model)
    played = [n for n, c in model.constraints.items() if c.type == "rod" and c.free_play]
    if not rods and not played and not couplers and not played_joints(model):
        raise ModelError("constraints", "no rod has an axial rigidity (ea or section) or a free play, no coupler "
                         "a stiffness, no joint a free play, and there is no cable circuit: the linkage is rigid")
    from .kinematics import Kinematics

    members = sorted(set(rods) | set(played), key=list(model.constraints).index)
    Kinematics(_held(model, lock, at)).sweep(lock, np.array([at]))      # the held linkage assembles there
    g = gearings(model, lock, at, body, members) if members else {}
    kk = {r: model.constraints[r].rigidity() / model.rod_length(r) for r in rods}
    runs = {}
    for name in couplers:
        g[name], kk[name], run = _coupling(model, lock, at, body, name)
        if run:
            runs[name] = run
    if not any(g.values()) and not played_joints(model):
        raise ModelError("surface", f"no member moves {body} with {lock} held: nothing gives there")
    return g, kk, runs


def _coupling(model, lock, at, body, name):
    """(g, K, runs) of compliant coupler `name` with `lock` held at `at`: the surface's rotation
    per unit twist of the coupler, the twist turning the one of its two bodies that the held
    linkage leaves free once the coupler is gone (the second, where it can); its stiffness
    against that twist: a torque tube's own (times ratio^2 when the first body turns), a cable
    circuit's sum of k_i (dL_i/dq)^2 over its taut runs (k = ea / L_rig), the two runs acting in
    parallel; and the circuit's runs [(name, k_i, dL_i/dq, tension)].  Kernel units (per rad)."""
    from . import cables
    from .elements import configuration
    from .errors import SolveError
    from .kinematics import Kinematics
    from .model import model_from_dict

    held = _held(model, lock, at)
    kin = Kinematics(held)
    res = kin.sweep(lock, np.array([float(at)]))
    cm = kin.cm
    c = model.constraints[name]
    locked = held.drivers[lock].coordinate
    out = None
    for free in (c.between[1], c.between[0]):
        if free == locked:
            continue
        j = cm.coordinates.index(free)
        d = held.to_dict()
        del d["constraints"][name]
        d["drivers"][f"stretch_{name}"] = {"coordinate": free,
                                           "motion": {"type": "constant", "value": float(res.q[0, j])}}
        try:
            out = Kinematics(model_from_dict(d)).sweep(f"stretch_{name}", np.array([float(res.q[0, j])]))
            break
        except (ModelError, SolveError):
            continue
    if out is None:
        raise ModelError(f"constraints.{name}", f"turning either of {' and '.join(c.between)} with {lock} held "
                         "does not move the linkage alone: the coupler is in parallel with another path")
    conf = configuration(cm, res.q * np.where(cm.is_angle, model.angle_scale(), 1.0))
    K, runs = 0.0, []
    if c.stiffness is not None:
        ja, jb = (cm.coordinates.index(x) for x in c.between)
        sc = [model.angle_scale() if cm.is_angle[i] else 1.0 for i in (ja, jb)]
        K = c.stiffness * (1.0 if free == c.between[1] else (c.ratio * sc[1] / sc[0]) ** 2)
    for cab in c.cables or ():
        law = cables.tension_law(held, cab, cables.route_geometry(held, cm, cab, conf)[0].length)
        rate = float(cables._unit_rates(held, cm, cab, conf)[0, j])
        k = model.elements[cab].ea / cables.placed(held, cab).rig_length
        runs.append((cab, k, rate, float(law.tension[0])))
        K += (not law.slack[0]) * k * rate ** 2
    scale = model.angle_scale() if cm.is_angle[j] else 1.0       # per kernel unit of the twist
    return float(out.qd[0, out.coordinates.index(body)]) / scale * model.angle_scale(), float(K), runs


def _circuit_twist(name, runs, torque, notes):
    """The twist (rad) of a cable circuit under `torque` at its quadrant: the runs' tensions change
    by k_i r_i phi (r_i = dL_i/dq) until one reaches zero, after which the other carries on alone
    (bilinear); a note where a run goes slack, inf where both do."""
    taut = [(c, k, r, T) for c, k, r, T in runs if T > 0.0]
    phi = 0.0
    while taut and torque:
        K = sum(k * r * r for _, k, r, _ in taut)
        step = torque / K
        # the first run to go slack on the way: its tension T + k r (phi_rel) reaches zero
        ends = [(-T / (k * r), c) for c, k, r, T in taut if r * step < 0.0]
        ends = [(x, c) for x, c in ends if abs(x) < abs(step)]
        if not ends:
            return phi + step
        x, c = min(ends, key=lambda e: abs(e[0]))
        phi += x
        torque -= K * x
        taut = [(cc, k, r, T + k * r * x) for cc, k, r, T in taut if cc != c]
        notes.append(f"run {c} of {name} goes slack before the full moment: the circuit's stiffness drops "
                     "to the other run's")
    if torque and not taut:
        notes.append(f"both runs of {name} are slack: the surface is free there")
        return math.copysign(math.inf, torque)
    return phi


def stiffness(model, lock: str, at: float = 0.0, surface: str | None = None, moment: float = 0.0) -> Stiffness:
    """The surface's stiffness, each member's share, its stretch under `moment` and its free
    play (as :func:`measure_free_play` finds it), with the driver `lock` held at `at` (its
    model unit); see the module docstring.  The stiffness is the small-load one; the stretch
    follows a circuit's run going slack under the moment (a note says so)."""
    body, name = _surface(model, surface)
    g, kk, runs = _gearing_and_rigidity(model, lock, at, body)
    flex = {r: (g[r] ** 2 / k if k > 0 else math.inf) for r, k in kk.items()}
    total = sum(flex.values())
    K = math.inf if total == 0 else 1.0 / total
    scale = model.angle_scale()
    notes = []
    stretch = 0.0
    for m_, f in flex.items():
        if m_ in runs:                     # a circuit: its twist under the torque M g at its quadrant
            stretch += g[m_] * _circuit_twist(m_, runs[m_], moment * g[m_], notes) if g[m_] else 0.0
        else:
            stretch += moment * f
    rods, rk = _rods(model, g, kk)
    played = any(model.constraints[r].free_play for r in rods) or played_joints(model)
    play = _measure(model, lock, at, body, rods, rk) if played else 0.0
    te = None
    if name is not None:
        jt = model.bodies[body].joint
        x = np.asarray(model.points[model.surfaces[name].trailing_edge].at, dtype=float) - np.asarray(jt.origin)
        a = np.asarray(jt.axis, dtype=float) / np.linalg.norm(jt.axis)
        te = play * scale * float(np.linalg.norm(x - (x @ a) * a))
    units = {"force": model.units.force, "length": model.units.length, "angle": model.units.angle,
             "input": model.driver_unit(lock)}
    if not math.isfinite(total):
        raise ModelError("lock", "a cable circuit is slack on both runs there: the surface is free")
    return Stiffness(name or body, lock, float(at), K, K * scale, g, kk,
                     {r: f / total for r, f in flex.items()} if total else {},
                     stretch / scale, float(moment), play, te, units,
                     tuple(r for r in g if r not in rods), tuple(notes))


def measure_free_play(model, lock: str, at: float = 0.0, surface: str | None = None,
                      loads=(1.0, 2.0, 3.0, 4.0, 5.0)) -> float:
    """The free play (model angle unit) found as a rig finds it: see `_measure`."""
    body = _surface(model, surface)[0]
    return _measure(model, lock, at, body, *_rods(model, *_gearing_and_rigidity(model, lock, at, body)[:2]), loads)


def _rods(model, g, kk):
    """The rods' part of ({member: g}, {member: k}) (the members whose length the rig sets)."""
    rods = {r: v for r, v in g.items() if model.constraints[r].type == "rod"}
    return rods, {r: k for r, k in kk.items() if r in rods}


def _measure(model, lock, at, body, g, kk, loads=(1.0, 2.0, 3.0, 4.0, 5.0)) -> float:
    """The free play (model angle unit) found as a rig finds it: hinge moments of +-`loads` (in
    units that stretch the circuit by 1e-4 rad each) applied with `lock` held; each member's
    length set to L + F/k + sign(F) p/2 with F = M g; the surface angle solved by the
    kinematics; lines fitted through each side's load-deflection points and extrapolated to
    zero; the gap between them."""
    members = list(g)
    held = _held(model, lock, at, members)
    flex = sum(g[r] ** 2 / k for r, k in kk.items())
    unit = 1e-4 / flex if flex else 1.0
    pins = _pin_directions(held, lock, at, body)
    base = _solve_lengths(held, {r: 0.0 for r in members}, {}).coordinate(body)[0]
    sides = []
    for sign in (1.0, -1.0):
        m, defl = [], []
        for w in loads:
            M = sign * w * unit
            ext = {}
            for r in members:
                F = M * g[r]
                ext[r] = (F / kk[r] if r in kk else 0.0) + math.copysign(
                    0.5 * (held.constraints[r].free_play or 0.0), F if F else sign)
            m.append(M)
            shifts = {b: sign * 0.5 * p * u for b, (p, u) in pins.items()}
            defl.append(float(_solve_lengths(held, ext, shifts).coordinate(body)[0]) - base)
        sides.append(np.polyfit(m, defl, 1)[1])
    return float(sides[0] - sides[1])


def played_joints(model) -> list[str]:
    """The bodies whose tree joint has a free play (a revolute's pin clearance), in file order."""
    return [b for b, body in model.bodies.items() if getattr(body.joint, "free_play", None)]


def _pin_directions(held, lock, at, body) -> dict:
    """{body: (clearance, unit vector)} of the joints with a free play: the direction, normal to
    the hinge axis, of the force the parent applies to the body under a positive hinge moment on
    the surface `body` with `lock` held (the surface's moment alone: no gravity, loads or other
    surfaces; the elements' own forces taken away), the pin then sitting against the far side of
    its bore.  A joint the moment does not load is left out (its play shows nowhere)."""
    from .model import model_from_dict
    from .statics import loads

    bodies = played_joints(held)
    if not bodies:
        return {}
    d = held.to_dict()
    d.pop("gravity", None)
    d["surfaces"] = {}
    jt = held.bodies[body].joint
    axis = np.asarray(jt.axis, dtype=float) / np.linalg.norm(jt.axis)
    out = {}
    with_probe = dict(d, loads={"probe": {"body": body, "torque": [float(x) for x in axis]}})
    R1 = loads(model_from_dict(with_probe), lock, np.array([float(at)])).reaction
    R0 = loads(model_from_dict(dict(d, loads={})), lock, np.array([float(at)])).reaction
    for b in bodies:
        j = held.bodies[b].joint
        a = np.asarray(j.axis, dtype=float) / np.linalg.norm(j.axis)
        F = R1[b][0, :3] - R0[b][0, :3]
        F = F - (F @ a) * a
        n = np.linalg.norm(F)
        if n > 1e-9 * max(np.linalg.norm(R1[b][0, :3]), 1e-300):
            out[b] = (float(j.free_play), -F / n)        # the body moves against the parent's push
    return out


def _solve_lengths(held, extensions: dict, shifts: dict):
    """The configuration with each rod driver at its extension (the lock stays held) and each
    body of `shifts` moved by its vector at its joint, with everything it carries."""
    from .kinematics import Kinematics
    from .model import model_from_dict

    d = held.to_dict()
    for r, e in extensions.items():
        d["drivers"][f"stretch_{r}"]["motion"] = {"type": "constant", "value": float(e)}
    for b, delta in shifts.items():
        _shift(held, d, b, delta)
    try:
        m = model_from_dict(d)
    except ModelError as e:
        raise ModelError(f"bodies.{next(iter(shifts))}.joint.free_play", "the pin's play cannot be simulated: "
                         f"moving the body breaks the model ({e})") from None
    return Kinematics(m).simulate(np.array([0.0]))


def _shift(model, d, body, delta):
    """Move `body`, its points, pulleys and joint origin and those of every body it carries, by
    `delta` in the model data `d` (each rod keeps its length)."""
    sub = {body}
    grew = True
    while grew:
        grew = False
        for b, x in model.bodies.items():
            if b not in sub and x.joint.parent in sub:
                sub.add(b)
                grew = True
    for name, c in model.constraints.items():
        if c.type == "rod":
            d["constraints"][name]["length"] = model.rod_length(name)
    for b in sub:
        j = d["bodies"][b]["joint"]
        if j.get("origin") is not None:
            j["origin"] = [float(x) for x in np.add(j["origin"], delta)]
        if d["bodies"][b].get("com") is not None:
            d["bodies"][b]["com"] = [float(x) for x in np.add(d["bodies"][b]["com"], delta)]
    for pt in d["points"].values():
        if pt["body"] in sub:
            pt["at"] = [float(x) for x in np.add(pt["at"], delta)]
    for pul in d.get("pulleys", {}).values():
        if pul["body"] in sub:
            pul["center"] = [float(x) for x in np.add(pul["center"], delta)]
    d.pop("shapes", None)
