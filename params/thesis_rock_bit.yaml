# Thesis 4.2.7-4.2.8: the 3-span collar in mud (hydraulic forces), bit
# unbalance, constant surface torque; at t = 2 s the resistant torque at the
# bit switches on, (2500 + 1000 sin(3 phi_bit)) N m, three times the bit's
# rotation frequency (tri-cone). The speeds along the collar then differ and
# settle at the new balance (5000 - 2500) / 400 = 6.25 rad/s.
drillstring_sim:
  ros__parameters:
    mud:
      hydraulic_forces: true
      lateral_drag: 200.0
      torsional_drag: 6.6667
    top:
      axial: held
      lateral: pinned
      torsional: driven
      surface_torque: 5000.0
    bit:
      cg_offset: 0.005
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    rock:
      thesis_torque:
        enabled: true
        start_time: 2.0
        mean: 2500.0
        amplitude: 1000.0
        harmonic: 3
    initial:
      static_equilibrium: true
