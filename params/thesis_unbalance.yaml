# Thesis 4.2.3: the bit's centre of gravity 0.5 cm off axis, constant torque,
# no lateral force: the bit moves laterally in X and Y with the same shape,
# a quarter period apart. The torque is balanced by mud torsional drag at
# 2400 / (4 * 60) = 10 rad/s, the speed the string starts at.
drillstring_sim:
  ros__parameters:
    top:
      axial: held
      lateral: pinned
      torsional: driven
      surface_torque: 2400.0
    bit:
      cg_offset: 0.005
    mud:
      lateral_drag: 200.0
      torsional_drag: 4.0
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    initial:
      angular_velocity: 10.0
      static_equilibrium: true
