# Thesis 4.2.5 / Table 3: the collar simply supported (both ends pinned
# laterally), under 10 kN compression (a constant axial force at the bit, top held
# axially), no gravity, a lateral impulse at mid-collar; the lateral natural
# frequencies follow (pi^2/L^2) sqrt(EI/(rho A)) (n^4 + n^2 P L^2/(pi^2 EI))^(1/2).
# Lateral hinge damping is off so the free vibration rings.
drillstring_sim:
  ros__parameters:
    gravity:
      enabled: false
    hinge_damping:
      lateral_ratio: 0.0
    top:
      axial: held
      lateral: pinned
      torsional: held
    bit:
      axial: load
      axial_load: 10000.0
      lateral: pinned
    stabilizers:
      depths: []
    loads:
      names: [kick]
      kick:
        kind: force
        profile: impulse
        depth: 30.0
        direction: x
        magnitude: 2000.0
        start_time: 0.0
        duration: 0.01
    initial:
      static_equilibrium: true
