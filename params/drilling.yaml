# Drilling on bottom: the top hangs on the hook (72 kN of the string's
# 122 kN weight), the rest is weight on bit; the Detournay bit-rock law
# turns WOB and rotation into torque on bit and rate of penetration.
# Mud drag (4 N m s/rad per m) and the bit torque balance the surface torque.
drillstring_sim:
  ros__parameters:
    top:
      axial: hook_load
      lateral: pinned
      torsional: driven
      surface_torque: 5000.0
      hook_load: 72000.0
    bit:
      axial: rock
      lateral: pinned
    mud:
      lateral_drag: 200.0
      torsional_drag: 4.0
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    initial:
      static_equilibrium: true
