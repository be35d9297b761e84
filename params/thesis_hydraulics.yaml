# Thesis 4.2.2: mud hydraulic end forces (rho_mud = 1500 kg/m^3, 700 m of
# pipe above): F_top = 223284 N down at the top, F_bottom = 295224 N up at
# the bit. With the top held, the collar is in compression, growing with depth.
drillstring_sim:
  ros__parameters:
    mud:
      hydraulic_forces: true
      density: 1500.0
      pipe_length: 700.0
    top:
      axial: held
      lateral: pinned
      torsional: held
    stabilizers:
      depths: [20.0, 30.0, 59.0]
    initial:
      static_equilibrium: false
