# State of the bit (the bottom of the modelled string), in the hole frame
# (Z up along the hole axis), SI units, stamped with sim time.
std_msgs/Header header
# Height of the bit face (m) and its axial velocity (m/s, up positive).
float64 axial_position
float64 axial_velocity
# Depth of the bit face below its starting height, and of the hole bottom (m).
float64 depth
float64 hole_depth
# Rotation about the string axis, unwrapped (rad), and its rate.
float64 rotation_angle
float64 angular_velocity
float64 rpm
# Lateral position of the bit body's centre relative to the hole axis (m),
# and its distance from the axis.
float64 lateral_x
float64 lateral_y
float64 radial_displacement
# Weight on bit (N), torque on bit (N m), rate of penetration (m/s and m/h).
float64 wob
float64 tob
float64 rop
float64 rop_m_per_h
