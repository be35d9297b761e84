# Thesis 4.2.1: 5000 N m at the top, no resistance at the bit. The whole
# collar spins up at 5000 / 72.18 = 69.27 rad/s^2, top and bottom alike.
drillstring_sim:
  ros__parameters:
    top:
      axial: held
      lateral: pinned
      torsional: driven
      surface_torque: 5000.0
    bit:
      axial: free
      lateral: free
      torsional: free
    stabilizers:
      depths: []
