# Backward whirl on the wall: the thesis collar (60 m, 0.2 m OD) pinned at
# both ends in the 0.3 m hole (clearance 0.05 m), spinning freely at
# 10 rad/s with no gravity, kicked sideways at mid-span onto the wall with
# wall contact and friction on every body (mu = 0.4). Friction at the
# contact turns spin into whirl until the collar rolls on the wall without
# slip: its centre then orbits backwards at Omega r / (R - r) = 2 Omega
# (tests/suite/wall_contact.rs, docs/validation.md). Watch it in RViz or
# Foxglove on shape_markers (the bodies on the wall in red).
drillstring_sim:
  ros__parameters:
    gravity:
      enabled: false
    top:
      axial: held
      lateral: pinned
      torsional: free
    bit:
      axial: free
      lateral: pinned
      torsional: free
    stabilizers:
      depths: []
    initial:
      angular_velocity: 10.0
    loads:
      names: [kick]
      kick:
        depth: 30.0
        magnitude: 30000.0
        duration: 0.02
    well:
      wall_contact: true
      wall_damping: 100000.0
      friction: 0.4
