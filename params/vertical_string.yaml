# A whole string in a vertical hole: 2700 m of 5 in drill pipe (19.5 lb/ft
# with tool joints: 29 kg/m adjusted), 100 m of 5 in heavy-weight pipe and
# 200 m of 8 in collars, 3000 m in all, hung from the top drive in
# 1.4 SG mud and rotated off bottom by a constant surface torque. Three
# stabilizers in the collars (near bit, 10 m and 40 m above it). Wall
# contact, a curved well and friction are not in the model yet (issue 12):
# the string hangs in the hole's axis, and the mud's drag per metre
# stands in for what the wall would take. The pipe's bodies are 30 m long
# (one stand), the collars' 4 m: 150 bodies.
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
      torsional_drag: 0.5
    top:
      axial: held
      lateral: pinned
      torsional: driven
      surface_torque: 12000.0
      max_surface_torque: 60000.0
    bit:
      axial: free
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
