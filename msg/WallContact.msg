# One body's contact with the hole wall (inertial frame, Z up).
# Depth of the body's centre below the top of the string (m).
float64 depth
# Normal force of the wall on the string (N, >= 0, towards the hole axis).
float64 normal_force
# Friction force along the string axis (N, up positive: the drag on a
# string run in is positive) and round it (N, along Z x n for the outward
# contact normal n).
float64 axial_friction
float64 tangential_friction
# Friction torque about the body's axis (N m).
float64 friction_torque
bool in_contact
