# The soft-string validation well (issue 12, docs/validation.md): 1500 m
# of 5 in drill pipe (29 kg/m with its 6 5/8 in tool joints) in an
# 8 1/2 in hole, vertical to 200 m, built at 2 deg / 30 m to 40 deg at
# 800 m, held to 1500 m; 1.2 SG mud; wall contact on every 10 m body
# (the chord of a 10 m body in the build sits 14.5 mm inside the arc,
# under the 24 mm clearance of the tool joints).
#
# As written: tripping out. The hook is the drill line of a drawworks
# hoisting at 0.2 m/s from the hung string; `drillstring_sim drag` gives
# the soft-string hook loads beside it. The validation runs it also
# tripping in (drawworks.block_velocity:=-0.2, top.hook_load:=280000.0)
# and rotating off bottom at 6 rad/s (top.axial:=held, a stiff_pi top
# drive; see tests/suite/curved_hole.rs).
drillstring_sim:
  ros__parameters:
    string:
      sections:
        names: [pipe]
        pipe: {kind: drill_pipe, length: 1500.0, segment_length: 10.0,
               outer_diameter: 0.127, inner_diameter: 0.1086,
               tool_joint_diameter: 0.168, mass_per_length: 29.0}
    well:
      survey:
        md:          [0.0, 200.0, 800.0, 1500.0]
        inclination: [0.0,   0.0,  40.0,   40.0]
        azimuth:     [0.0,   0.0,   0.0,    0.0]
      hole:
        diameters: [0.2159]
      wall_contact: true
      friction: 0.25
      # Regularised friction reaches 99.97 % of mu N at the trip's 0.2 m/s.
      friction_velocity: 0.005
    gravity:
      enabled: true
    mud:
      hydraulic_forces: true
      density: 1200.0
      pipe_length: 0.0
      pipe_area: 0.0
    top:
      axial: hook_load
      # About the soft string's trip-out hook load, where the line starts.
      hook_load: 400000.0
      lateral: pinned
      torsional: held
    bit:
      axial: free
      lateral: free
      torsional: free
      cg_offset: 0.0
    stabilizers:
      depths: []
    drawworks:
      enabled: true
      mode: velocity
      block_velocity: 0.2
      max_block_acceleration: 0.5
