# What a rig's surface sensors see, stamped with sim time.
std_msgs/Header header
# Rotation speed of the top of the string (rad/s and rpm).
float64 rotation_speed
float64 rotation_speed_rpm
# Torque applied at the top (N m) and the hook load holding the string (N).
float64 applied_torque
float64 hook_load
# Height of the top hinge (m) and its axial velocity (m/s).
float64 top_axial_position
float64 top_axial_velocity
