name: Trailing-edge flap driven by a linear actuator through a bellcrank
units: {length: mm, angle: deg, force: N}
ground: wing                          # X aft, Y spanwise, Z up; a 2000 mm flap of 600 mm chord
# Extending the actuator turns the bellcrank, whose lower arm pulls the push rod forward
# and the horn below the hinge with it: the flap goes down (trailing edge down positive).
bodies:
  bellcrank: {joint: {type: revolute, parent: wing, origin: [-250, 0, 10], axis: [0, 1, 0]}}
  flap:      {joint: {type: revolute, parent: wing, origin: [0, 0, 0], axis: [0, 1, 0], min: 0, max: 40}}
points:
  G:  {body: wing, at: [-550, 0, 110]}          # actuator anchor on the rear spar
  B1: {body: bellcrank, at: [-250, 0, 110]}     # actuator end on the bellcrank, 100 mm above its pivot
  B2: {body: bellcrank, at: [-250, 0, -120]}    # push-rod end, 130 mm below the pivot
  H:  {body: flap, at: [0, 0, -120]}            # flap horn, below the hinge
  TE: {body: flap, at: [600, 0, 0]}             # trailing edge
constraints:
  actuator: {type: rod, between: [G, B1]}        # a linear actuator: its extension is driven
  push_rod: {type: rod, between: [B2, H]}
drivers:
  stroke: {constraint: actuator, motion: {type: smooth_ramp, from: 0, to: 59, start: 0, duration: 10}}  # flap 0 to 39.4 deg
# Hinge moment: thin-aerofoil coefficients for a 25% chord flap (docs/references.md, E = 0.25,
# b2 = -0.944 per rad) at q = 794 Pa (70 kt, sea level) = 0.000794 N/mm^2; S = 2000 x 600 mm.
surfaces:
  main_flap: {body: flap, trailing_edge: TE,
         hinge_moment: {ch0: 0, ch_alpha: -0.565, ch_delta: -0.944, q: 0.000794, S: 1200000, c: 600, alpha: 4}}
