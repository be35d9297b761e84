# Thesis 4.2.4: VARD tool near the bit, 10 kN at 100 Hz on a 50 kN WOB.
# The WOB is a constant upward force on the bit; the string starts from its
# static equilibrium under gravity and WOB, so only the VARD response moves it.
drillstring_sim:
  ros__parameters:
    top:
      axial: held
      lateral: pinned
      torsional: held
    bit:
      axial: load
      axial_load: 50000.0
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    vard:
      enabled: true
      amplitude: 10000.0
      frequency: 100.0
      depth: 59.0
    initial:
      static_equilibrium: true
