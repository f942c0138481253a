# Planar four-bar of four revolute joints, built in 3-D (all axes along z).
# Geometry: docs/references.md, "Planar four-bar (Freudenstein)", published case
# (skorbiz/matlab-workspace Kinem.m): crank l1 = 1, coupler l2 = 3, rocker
# l3 = 2.2, ground pivots (0, 0) and (2, 0.5), drawn at theta1 = pi/2,
# theta2 = 0.578180, theta3 = 1.335740 (B rounded to 1e-6 m).
# Grubler 6*3 - 4*5 = -2; true mobility 1; three redundant equations.
name: planar four-bar in 3-D
units: {length: m, angle: rad}
bodies:
  crank:   {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 0, 1]}}
  coupler: {joint: {type: revolute, parent: crank, origin: [0, 1, 0], axis: [0, 0, 1]}}
  rocker:  {joint: {type: revolute, parent: ground, origin: [2, 0.5, 0], axis: [0, 0, 1]}}
points:
  B_coupler: {body: coupler, at: [2.512376, 2.639502, 0]}
  B_rocker:  {body: rocker, at: [2.512376, 2.639502, 0]}
constraints:
  B: {type: revolute, between: [B_coupler, B_rocker], axis: [0, 0, 1]}
drivers:
  crank_input: {coordinate: crank, motion: {type: sine, amplitude: 0.2, frequency: 1}}
