# Torsional stick-slip of a whole string on bottom, the scenario the top
# drive's speed controllers are compared on (issue 13). The 3000 m string
# of vertical_string.yaml drills with 100 kN on the bit, its wear flats
# carrying 65 kN with velocity-weakening friction (0.8 at rest, 0.4 at
# speed: the torque drop that drives stick-slip), under a top drive of
# 2500 kg m^2 asked for 60 rpm (ramped at 2 rad/s^2). With the stiff speed loop of a
# conventional drive the bit sticks and slips (stick-slip index above 1);
# soft_speed or z_torque (switch top_drive.controller, or at run time on
# the speed_setpoint topic) damp the torsional wave at the top and the bit
# turns steadily (docs/rig.md has the figures). The hook holds the hung
# weight less the 100 kN. The mud's torsional drag is a hundredth of
# vertical_string.yaml's (1 % of critical on the stick-slip mode): wall
# friction is not in the model yet (issue 12), and viscous drag of that
# size would damp the stick-slip that friction at the wall and bit drive.
drillstring_sim:
  ros__parameters:
    string:
      sections:
        names: [pipe, hwdp, collars]
        pipe: {kind: drill_pipe, length: 2700.0, segment_length: 30.0,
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
    top:
      axial: hook_load
      hook_load: 942963.0   # 1042963 N hung weight - 100 kN WOB
      lateral: pinned
      torsional: driven
      max_surface_torque: 60000.0
    top_drive:
      enabled: true
      controller: stiff_pi
      speed_setpoint: 6.283185307179586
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
    stabilizers:
      depths: [2960.0, 2990.0, 2999.0]
      stiffness: 1.0e8
      damping: 1.0e4
      clearance: 0.002
    vard:
      depth: 2999.0
    initial:
      static_equilibrium: true
    simulation:
      time_step: 0.001
    node:
      publish_rate: 50.0
