name: IFToMM A02 N-four-bar (N = 2), couplers as stiff springs
# The rigid model (a02_four_bar.yaml) stops at the first singular position, where every link
# is horizontal and the parallelogram and anti-parallelogram branches cross.  Here each coupler
# is a spring of 1e6 N/m at its 1 m length instead of a distance equation: the loops open, the
# cranks 2 and 3 become independent coordinates, and the motion passes through the singular
# positions.  The couplers' 1 kg is lumped half at each crank tip, as in the rigid model.
units: {length: m, angle: deg, force: N, mass: kg}
gravity: [0, -9.81, 0]
bodies:
  crank1: {joint: {type: revolute, parent: ground, origin: [0.0, 0.0, 0.0], axis: [0, 0, 1]},
           mass: 1.5, com: [0.471404520791032, 0.471404520791032, 0.0],
           inertia: [0.083333333333333, 0.083333333333333, 0.166666666666667, -0.083333333333333, 0.0, 0.0]}
  crank2: {joint: {type: revolute, parent: ground, origin: [1.0, 0.0, 0.0], axis: [0, 0, 1]},
           mass: 2.0, com: [1.53033008588991, 0.530330085889911, 0.0],
           inertia: [0.104166666666667, 0.104166666666667, 0.208333333333333, -0.104166666666667, 0.0, 0.0]}
  crank3: {joint: {type: revolute, parent: ground, origin: [2.0, 0.0, 0.0], axis: [0, 0, 1]},
           mass: 1.5, com: [2.471404520791031, 0.471404520791032, 0.0],
           inertia: [0.083333333333333, 0.083333333333333, 0.166666666666667, -0.083333333333333, 0.0, 0.0]}
points:
  T1: {body: crank1, at: [0.7071067811865476, 0.7071067811865476, 0.0]}
  T2: {body: crank2, at: [1.7071067811865475, 0.7071067811865476, 0.0]}
  T3: {body: crank3, at: [2.7071067811865475, 0.7071067811865476, 0.0]}
elements:
  coupler1: {type: spring, between: [T1, T2], stiffness: 1.0e+6, free_length: 1.0}
  coupler2: {type: spring, between: [T2, T3], stiffness: 1.0e+6, free_length: 1.0}
drivers:                  # kinematics input; forward dynamics releases it
  swing: {coordinate: crank1, motion: {type: constant, value: 0}}
