# Thesis 4.2.6: the 3-span collar, a 2000 N lateral impulse (10 ms) at
# mid-collar; the stabilizers keep the bit and mid-collar quiet, the middle
# of the third span (44.5 m) vibrates more.
drillstring_sim:
  ros__parameters:
    top:
      axial: held
      lateral: pinned
      torsional: held
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    loads:
      names: [kick]
      kick:
        kind: force
        profile: impulse
        depth: 30.0
        direction: x
        magnitude: 2000.0
        start_time: 0.1
        duration: 0.01
    initial:
      static_equilibrium: true
