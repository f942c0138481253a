# IFToMM A04 Bricard linkage (Gonzalez et al., Multibody Syst. Dyn. 16:179-190, 2006; IFToMM /
# lim.ii.udc.es MBS benchmark library, problem A04; docs/references.md "Dynamics benchmarks").
# Five rods of L = 1 m and 1 kg, six revolute joints at (0,0,0), (L,0,0), (L,-L,0), (L,-L,L),
# (0,-L,L), (0,0,L) with axes y, z, x, y, z, x; the sixth "rod" is the ground.  Gravity 9.81 m/s^2
# along -y (as in the benchmark description reproduced by OpenSim's MBSbenchmarks and by
# simEngine3D's A04 driver).  Rods as slender bars: m L^2/12 about the two axes normal to the bar,
# nothing about the bar's own axis.  Assumed: the motion starts from rest at the drawn position.
# Grubler: 6*5 - 5*6 = 0; the true mobility is 1: one of the five equations of the closure at
# (0,0,L) is redundant and set aside.
name: IFToMM A04 Bricard linkage under gravity
units: {length: m, angle: deg, force: N, mass: kg}
gravity: [0, -9.81, 0]
bodies:
  rod1:                       # (0,0,0) -> (1,0,0), along x
    joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 1, 0]}
    mass: 1.0
    com: [0.5, 0, 0]
    inertia: [0, 0.08333333333333333, 0.08333333333333333, 0, 0, 0]
  rod2:                       # (1,0,0) -> (1,-1,0), along y
    joint: {type: revolute, parent: rod1, origin: [1, 0, 0], axis: [0, 0, 1]}
    mass: 1.0
    com: [1, -0.5, 0]
    inertia: [0.08333333333333333, 0, 0.08333333333333333, 0, 0, 0]
  rod3:                       # (1,-1,0) -> (1,-1,1), along z
    joint: {type: revolute, parent: rod2, origin: [1, -1, 0], axis: [1, 0, 0]}
    mass: 1.0
    com: [1, -1, 0.5]
    inertia: [0.08333333333333333, 0.08333333333333333, 0, 0, 0, 0]
  rod4:                       # (1,-1,1) -> (0,-1,1), along x
    joint: {type: revolute, parent: rod3, origin: [1, -1, 1], axis: [0, 1, 0]}
    mass: 1.0
    com: [0.5, -1, 1]
    inertia: [0, 0.08333333333333333, 0.08333333333333333, 0, 0, 0]
  rod5:                       # (0,-1,1) -> (0,0,1), along y
    joint: {type: revolute, parent: rod4, origin: [0, -1, 1], axis: [0, 0, 1]}
    mass: 1.0
    com: [0, -0.5, 1]
    inertia: [0.08333333333333333, 0, 0.08333333333333333, 0, 0, 0]
points:
  P1: {body: rod1, at: [1, 0, 0]}
  P2: {body: rod2, at: [1, -1, 0]}
  P3: {body: rod3, at: [1, -1, 1]}
  P4: {body: rod4, at: [0, -1, 1]}
  P5: {body: rod5, at: [0, 0, 1]}
  G6: {body: ground, at: [0, 0, 1]}
constraints:                  # the sixth joint closes the loop to the ground
  joint6: {type: revolute, between: [P5, G6], axis: [1, 0, 0]}
drivers:                      # kinematics input; released in forward dynamics (no force law)
  swing: {coordinate: rod1, motion: {type: constant, value: 0}}
