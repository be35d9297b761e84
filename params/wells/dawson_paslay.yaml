# The sinusoidal-buckling validation (Dawson and Paslay 1984; docs/validation.md):
# 120 m of 5 in drill pipe tube (no tool joints, 29 kg/m, EI = 1.248e6 N m^2)
# lying on the low side of a horizontal 8 1/2 in hole (radial clearance
# r_c = 44.45 mm), no mud, no friction; the top held, the bit pushed along
# the hole by a dead load bit.axial_load (the compression), and a steady
# 200 N sideways push at 60 m. On the wall, gravity holds the pipe like an
# elastic foundation of stiffness w sin(I) / r_c per metre across it, so
# the push's deflection dies away along the pipe as exp(-alpha s) with
# alpha^2 = (F_c - F) / (4 EI): it reaches zero at the Dawson-Paslay load
# F_c = 2 sqrt(E I w sin(I) / r_c) = 178.7 kN, where the straight string
# buckles. tests/suite/curved_hole.rs fits alpha at four loads below F_c.
drillstring_sim:
  ros__parameters:
    string:
      sections:
        names: [pipe]
        pipe: {kind: drill_pipe, length: 120.0, segment_length: 1.0,
               outer_diameter: 0.127, inner_diameter: 0.1086,
               mass_per_length: 29.0}
    well:
      survey: {md: [0.0, 200.0], inclination: [90.0, 90.0], azimuth: [0.0, 0.0]}
      hole: {diameters: [0.2159]}
      wall_contact: true
      friction: 0.0
    gravity: {enabled: true}
    mud: {hydraulic_forces: false, lateral_drag: 400.0}
    top: {axial: held, lateral: pinned, torsional: held}
    bit: {axial: load, axial_load: 89400.0, lateral: free, torsional: free, cg_offset: 0.0}
    stabilizers: {depths: []}
    loads:
      names: [push]
      push: {profile: step, depth: 60.0, direction: y, magnitude: 200.0, start_time: 0.0}
    initial: {static_equilibrium: true}
