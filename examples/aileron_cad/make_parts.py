"""Build parts.step, the seed linkage's parts as a STEP assembly (run with gmsh installed:
``pip install gmsh``; the file is in the repository, so this is only needed to change it).

Each moving part is a plate of hubs joined by bars, with a bore through each hub at a hard
point of examples/aileron.yaml: along the joint axis at a pivot, normal to the plate at a rod
end.  Two of the hard points are drawn 0.3 to 0.5 mm off in aileron_cad.yaml, for ``cad fit``
to recover.  The structure: a bracket at each pivot and a rib beside the right bellcrank.
Lengths in mm; products named after the bodies (the structure's ``bracket_*`` and ``rib_r``).
"""
from pathlib import Path

import gmsh
import numpy as np

HUB, BORE, T = 14.0, 4.0, 10.0           # hub radius, bore radius, plate thickness (mm)


def frame(x, z):
    """A rotation whose columns are x, (z x x), z (x, z unit and normal)."""
    x, z = np.asarray(x, float) / np.linalg.norm(x), np.asarray(z, float) / np.linalg.norm(z)
    return np.column_stack([x, np.cross(z, x), z])


def placed(occ, tag, R, p):
    """Move a volume by X = R x + p: a rotation about an axis through the origin, then a
    translation (an affine transform would turn its faces into B-splines)."""
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    if angle > 1e-12:
        if abs(angle - np.pi) < 1e-9:
            axis = np.sqrt(np.maximum((np.diag(R) + 1) / 2, 0))
            k = int(np.argmax(axis))
            axis = R[:, k] + np.eye(3)[k]
        else:
            axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        occ.rotate([(3, tag)], 0, 0, 0, *(axis / np.linalg.norm(axis)), angle)
    occ.translate([(3, tag)], *p)


def part(occ, pivot, axis, ends, normal):
    """A plate (normal `normal`) of a hub at the pivot (bored along axis; a boss 4 T long where
    the axis is not the normal) and one at each end (bored along the normal), joined by bars;
    returns the volume's tag."""
    tags = []
    for p, u in [(pivot, axis)] + [(e, normal) for e in ends]:
        length = T if np.allclose(u, normal) else 4 * T     # a pivot across the plate: a longer boss
        c = occ.addCylinder(0, 0, -length / 2, 0, 0, length, HUB)
        placed(occ, c, frame(np.cross(u, [1, 0, 0]) if abs(u[0]) < 0.9 else [0, 1, 0], u), np.asarray(p, float))
        tags.append(c)
    for e in ends:
        d = np.asarray(e, float) - pivot
        b = occ.addBox(0, -HUB * 0.6, -T / 2, np.linalg.norm(d), 1.2 * HUB, T)
        placed(occ, b, frame(d, normal), np.asarray(pivot, float))
        tags.append(b)
    (solid, *_), _ = occ.fuse([(3, tags[0])], [(3, t) for t in tags[1:]])
    bores = []
    for p, u in [(pivot, axis)] + [(e, normal) for e in ends]:
        c = occ.addCylinder(0, 0, -5 * T / 2, 0, 0, 5 * T, BORE)
        placed(occ, c, frame(np.cross(u, [1, 0, 0]) if abs(u[0]) < 0.9 else [0, 1, 0], u), np.asarray(p, float))
        bores.append(c)
    (solid, *_), _ = occ.cut([solid], [(3, b) for b in bores])
    return solid[1]


def block(occ, lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return occ.addBox(*lo, *(hi - lo))


def main(path=Path(__file__).with_name("parts.step")) -> None:
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    occ = gmsh.model.occ
    X, Y, Z = np.eye(3)
    names = {}
    names[part(occ, (0, 0, 0), X, [(-80, 0, -120), (80, 0, 100)], Y)] = "stick"
    names[part(occ, (0, -600, 0), X, [(80, -600, 100), (-80, -600, -120)], Y)] = "idler"
    names[part(occ, (0, 2500, -120), Z, [(-80, 2500, -120), (-51.423, 2561.284, -120)], Z)] = "bellcrank_r"
    names[part(occ, (0, -2500, -120), Z, [(-80, -2500, -120), (-51.423, -2561.284, -120)], Z)] = "bellcrank_l"
    names[part(occ, (600, 2580, 0), Y, [(600, 2580, -80)], Y)] = "horn_r"
    names[part(occ, (600, -2580, 0), Y, [(600, -2580, -80)], Y)] = "horn_l"
    names[block(occ, (22, -20, -8), (40, 20, 8))] = "bracket_stick"
    names[block(occ, (22, -620, -8), (40, -580, 8))] = "bracket_idler"
    names[block(occ, (-20, 2480, -150), (20, 2520, -135))] = "bracket_r"
    names[block(occ, (-20, -2520, -150), (20, -2480, -135))] = "bracket_l"
    names[block(occ, (-115, 2470, -160), (-100, 2530, -80))] = "rib_r"
    occ.synchronize()
    order = [t for _, t in gmsh.model.getEntities(3)]
    gmsh.write(str(path))
    gmsh.finalize()
    text = path.read_text()
    import re

    products = [p for p in dict.fromkeys(re.findall(r"'Open CASCADE STEP translator [\d.]+ \d+\.\d+'", text))]
    for old, tag in zip(products, order):
        text = text.replace(old, f"'{names[tag]}'")
    path.write_text(text)


if __name__ == "__main__":
    main()
