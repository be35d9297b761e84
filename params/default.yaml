# The thesis's 3-span collar (60 m, 30 segments, Table 2 values) in mud,
# hung from the top and rotated by a constant surface torque.
# Stabilizers at 20 m, 30 m (mid-collar) and 59 m (near bit): spans
# 0-20, 20-30, 30-59 m and the 1 m bit overhang. The bit's centre of gravity
# is 5 mm off axis (thesis 4.2.3/4.2.7). Mud drag (an effective viscous drag
# lumping mud and wall contact) limits the speed to 3000 / 240 = 12.5 rad/s
# (119 rpm) and keeps whirl stable.
drillstring_sim:
  ros__parameters:
    string:
      length: 60.0
      segments: 30
      outer_diameter: 0.2
      inner_diameter: 0.08
      density: 7860.0
      youngs_modulus: 210.0e9
      poisson_ratio: 0.3
    hinge_damping:
      mode: ratio
      axial_ratio: 0.10
      torsional_ratio: 0.10
      lateral_ratio: 0.01
      lateral_reference_frequency: 10.0
    gravity:
      enabled: true
      acceleration: 9.81
    mud:
      hydraulic_forces: true
      density: 1500.0
      pipe_length: 700.0
      pipe_area: 0.004712
      lateral_drag: 200.0
      axial_drag: 0.0
      torsional_drag: 4.0
    top:
      axial: held
      lateral: pinned
      torsional: driven
      surface_torque: 3000.0
    bit:
      axial: free
      lateral: free
      torsional: free
      cg_offset: 0.005
    stabilizers:
      depths: [20.0, 30.0, 59.0]
      stiffness: 1.0e9
      damping: 2.0e5
      clearance: 0.0
    vard:
      enabled: false
      amplitude: 10000.0
      frequency: 100.0
      depth: 59.0
    initial:
      static_equilibrium: true
    simulation:
      time_step: 0.001
    node:
      publish_rate: 100.0
      real_time_factor: 1.0
