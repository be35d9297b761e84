# The reference well (issue 12): 3000 m measured depth, vertical to 800 m,
# a build of 2.5 deg / 30 m to 50 deg at 1400 m, then held at 50 deg to
# TD (2355 m true vertical depth, 1471 m horizontal departure). 9 5/8 in
# casing (0.2244 m bore) to 1500 m, 8 1/2 in (0.2159 m) open hole below.
# The string: 2700 m of 5 in drill pipe (19.5 lb/ft, 29 kg/m with its
# 6 5/8 in tool joints), 100 m of 5 in heavy-weight pipe, 200 m of 8 in
# collars with three stabilizers; 1.4 SG mud; every body touches the wall
# (friction 0.25). 330 bodies.
#
# Stick-slip: on bottom at 60 rpm with 100 kN on the bit and a
# velocity-weakening bit (static 0.8, dynamic 0.4 over 2 rad/s) under a
# stiff speed loop: the bit sticks and slips with a period about that of
# the string's first torsional mode (6.58 s against 6.47 s). Switched to
# z_torque at run time (a speed_setpoint naming it) it stops: after a
# switch at 20 s the index was 0.002 over 40-50 s, at the setpoint.
# soft_speed at its published tuning does not stop it (0.69-0.81), as on
# the vertical string (docs/rig.md). Do not start on z_torque: its mean
# torque builds up from zero and the string sticks (about 45 s on
# reference_drilling).
drillstring_sim:
  ros__parameters:
    string:
      sections:
        names: [pipe, hwdp, collars]
        # 10 m pipe bodies: a body's chord in the 2.5 deg / 30 m build sits
        # 18 mm inside the arc, under the tool joints' 28 mm clearance.
        pipe: {kind: drill_pipe, length: 2700.0, segment_length: 10.0,
               outer_diameter: 0.127, inner_diameter: 0.1086,
               tool_joint_diameter: 0.168, mass_per_length: 29.0}
        hwdp: {kind: heavy_weight, length: 100.0, segment_length: 10.0,
               outer_diameter: 0.127, inner_diameter: 0.0762,
               tool_joint_diameter: 0.165}
        collars: {kind: collar, length: 200.0, segment_length: 4.0,
                  outer_diameter: 0.2032, inner_diameter: 0.0714}
    hinge_damping:
      mode: ratio
      axial_ratio: 0.05
      torsional_ratio: 0.05
      lateral_ratio: 0.01
      lateral_reference_frequency: 1.0
    well:
      survey:
        md:          [0.0, 800.0, 1400.0, 3000.0]
        inclination: [0.0,   0.0,   50.0,   50.0]
        azimuth:     [0.0,   0.0,   45.0,   45.0]
      hole:
        bottoms: [1500.0]
        diameters: [0.2244, 0.2159]
      wall_contact: true
      friction: 0.25
    gravity:
      enabled: true
      acceleration: 9.81
    mud:
      hydraulic_forces: true
      density: 1400.0
      pipe_length: 0.0
      pipe_area: 0.0
      lateral_drag: 200.0
      axial_drag: 0.0
      torsional_drag: 0.005
    stabilizers:
      depths: [2960.0, 2990.0, 2999.0]
      stiffness: 1.0e8
      damping: 1.0e4
      clearance: 0.002
    vard:
      depth: 2999.0
    simulation:
      # The long step keeps this scenario's stick-slip validation to three
      # digits and runs about four times faster (docs/performance.md):
      # --set simulation.time_step=0.006 --set simulation.tolerance=1e-7
      # (the VARD tool's defaults follow the step: 5 steps per period).
      time_step: 0.001
    node:
      publish_rate: 50.0
    top:
      axial: hook_load
      hook_load: 670200.0
      lateral: pinned
      torsional: driven
      max_surface_torque: 60000.0
    rock:
      velocity_weakening: true
      friction_coefficient: 0.8
      dynamic_friction_coefficient: 0.4
      weakening_speed: 2.0
      wearflat_length: 0.01
    bit:
      axial: rock
      lateral: free
      torsional: free
      cg_offset: 0.0
      radius: 0.108
    top_drive:
      enabled: true
      controller: stiff_pi
      speed_setpoint: 6.283185307179586
    initial:
      angular_velocity: 6.283185307179586
      static_equilibrium: true
