name: IFToMM A02 N-four-bar (N = 2), rigid couplers
# docs/references.md: links 1 m and 1 kg; the mechanism passes through singular (horizontal)
# positions.  Three cranks on ground pivots 1 m apart, two couplers of 1 m between the crank
# tips: two parallelograms in series.  Cranks are uniform bars (1 kg, 1/12 kg m^2 about the
# centre); each coupler (a rod, massless as a distance equation in MBS min) carries its 1 kg
# lumped half at each end, which is exact here: the couplers only translate.  Released at
# rest with the cranks at 45 deg (our choice: the reference gives no initial state).
units: {length: m, angle: deg, force: N, mass: kg}
gravity: [0, -9.81, 0]
bodies:
  crank1: {joint: {type: revolute, parent: ground, origin: [0, 0, 0], axis: [0, 0, 1]},
           mass: 1.0, com: [0.35355339059327373, 0.35355339059327373, 0], inertia: [0.041666666666666664, 0.041666666666666664, 0.08333333333333333, -0.041666666666666664, 0, 0]}
  crank2: {joint: {type: revolute, parent: ground, origin: [1, 0, 0], axis: [0, 0, 1]},
           mass: 1.0, com: [1.3535533905932737, 0.35355339059327373, 0], inertia: [0.041666666666666664, 0.041666666666666664, 0.08333333333333333, -0.041666666666666664, 0, 0]}
  crank3: {joint: {type: revolute, parent: ground, origin: [2, 0, 0], axis: [0, 0, 1]},
           mass: 1.0, com: [2.3535533905932737, 0.35355339059327373, 0], inertia: [0.041666666666666664, 0.041666666666666664, 0.08333333333333333, -0.041666666666666664, 0, 0]}
points:
  T1: {body: crank1, at: [0.7071067811865476, 0.7071067811865476, 0]}
  T2: {body: crank2, at: [1.7071067811865475, 0.7071067811865476, 0]}
  T3: {body: crank3, at: [2.7071067811865475, 0.7071067811865476, 0]}
constraints:
  coupler1: {type: rod, between: [T1, T2], mass: 1.0}
  coupler2: {type: rod, between: [T2, T3], mass: 1.0}
drivers:                  # kinematics input; forward dynamics releases it
  swing: {coordinate: crank1, motion: {type: constant, value: 0}}
