# The seed linkage (examples/aileron.yaml) with its parts in parts.step (made by make_parts.py):
# the stick, the idler and the bellcranks take their mass properties from their solids
# (aluminium, 2.7e-6 kg/mm^3); the ailerons keep their explicit ones (their horns are drawn,
# the surfaces are not).  Two hard points, F and C, are drawn here a few tenths of a mm off
# the bores: `aerolink cad fit` puts them back.
name: Aileron control linkage with CAD parts
units: {length: mm, angle: deg, force: N, mass: kg}   # optional; defaults; also m, in, rad, lbf, lb
ground: wing                             # body 1 of the paper: the fixed structure
ground_geometry: {file: parts.step, solid: [bracket_stick, bracket_idler, bracket_r, bracket_l, rib_r]}
gravity: [0, 0, -9810]                   # mm/s^2; masses in kg, centres of mass in mm, inertias in kg mm^2
bodies:                                  # each body hangs on its parent by one tree joint
  stick:       {joint: {type: revolute, parent: wing, origin: [0, 0, 0], axis: [1, 0, 0]},
               geometry: {file: parts.step, solid: stick, density: 2.7e-6}}
  idler:       {joint: {type: revolute, parent: wing, origin: [0, -600, 0], axis: [1, 0, 0]},
               geometry: {file: parts.step, solid: idler, density: 2.7e-6}}
  bellcrank_r: {joint: {type: revolute, parent: wing, origin: [0, 2500, -120], axis: [0, 0, 1]},
               geometry: {file: parts.step, solid: bellcrank_r, density: 2.7e-6}}
  aileron_r:   {joint: {type: revolute, parent: wing, origin: [600, 2580, 0], axis: [0, 1, 0], min: -20, max: 15},
               mass: 4.0, com: [660, 2580, 0], inertia: [750000, 20833, 770833, 0, 0, 0],
               geometry: {file: parts.step, solid: horn_r}}
  bellcrank_l: {joint: {type: revolute, parent: wing, origin: [0, -2500, -120], axis: [0, 0, 1]},
               geometry: {file: parts.step, solid: bellcrank_l, density: 2.7e-6}}
  aileron_l:   {joint: {type: revolute, parent: wing, origin: [600, -2580, 0], axis: [0, 1, 0], min: -20, max: 15},
               mass: 4.0, com: [660, -2580, 0], inertia: [750000, 20833, 770833, 0, 0, 0],
               geometry: {file: parts.step, solid: horn_l}}
points:                                  # hard points, global coordinates at the design position
  A:  {body: stick, at: [-80, 0, -120]}
  F:  {body: stick, at: [80.4, 0, 99.7]}      # 0.5 mm off its bore
  E:  {body: idler, at: [80, -600, 100]}
  A1: {body: idler, at: [-80, -600, -120]}
  B:  {body: bellcrank_r, at: [-80, 2500, -120]}
  C:  {body: bellcrank_r, at: [-51.1, 2561.4, -120]}   # 0.34 mm off its bore
  D:  {body: aileron_r, at: [600, 2580, -80]}
  B1: {body: bellcrank_l, at: [-80, -2500, -120]}
  C1: {body: bellcrank_l, at: [-51.423, -2561.284, -120]}
  D1: {body: aileron_l, at: [600, -2580, -80]}
  TE_r: {body: aileron_r, at: [850, 2580, 0]}   # trailing edges, 250 mm aft of the hinges
  TE_l: {body: aileron_l, at: [850, -2580, 0]}
  grip: {body: stick, at: [0, 0, 600]}          # the pilot's hand, 600 mm above the stick pivot
constraints:                             # loop closures
  EF:   {type: rod, between: [E, F]}     # SS link: one distance equation
  AB:   {type: rod, between: [A, B]}     # length: defaults to the design distance
  CD:   {type: rod, between: [C, D]}
  A1B1: {type: rod, between: [A1, B1]}
  C1D1: {type: rod, between: [C1, D1]}
drivers:
  roll_input: {coordinate: stick, motion: {type: sine, amplitude: 14.5, frequency: 0.5}}   # the ailerons stay inside their stops
# Aileron hinge moments, thin-aerofoil coefficients for a 25% chord aileron
# (docs/references.md: E = 0.25, b1 = -0.565, b2 = -0.944 per rad) at q = 1313 Pa
# (90 kt, sea level) = 0.001313 N/mm^2; aileron 1500 mm x 250 mm chord.
# Positive hinge moment pushes the trailing edge down; stops 20 up / 15 down.
surfaces:
  right: {body: aileron_r, trailing_edge: TE_r,
          hinge_moment: {ch0: 0, ch_alpha: -0.565, ch_delta: -0.944, q: 0.001313, S: 375000, c: 250, alpha: 2}}
  left:  {body: aileron_l, trailing_edge: TE_l,
          hinge_moment: {ch0: 0, ch_alpha: -0.565, ch_delta: -0.944, q: 0.001313, S: 375000, c: 250, alpha: 2}}
# Forward dynamics (aerolink dynamics) releases the stick from 5 deg, at rest; the
# hinge moments centre it (about 6.2 Hz, aerolink modes).  Kinematics ignores this.
initial: {stick: {q: 5, qd: 0}}
