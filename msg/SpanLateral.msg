# Lateral displacement along one span between supports (top, stabilizers,
# bit end).
# Depth range of the span below the top of the string (m).
float64 top_depth
float64 bottom_depth
# Depth of each body's centre in the span and its lateral position (m).
float64[] body_depth
float64[] x
float64[] y
# Largest distance from the hole axis in the span (m) and the depth of it.
float64 max_radial_displacement
float64 max_radial_depth
