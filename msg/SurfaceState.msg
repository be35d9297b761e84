# What a rig's surface sensors see, stamped with sim time.
std_msgs/Header header
# Rotation speed of the top of the string (rad/s and rpm).
float64 rotation_speed
float64 rotation_speed_rpm
# Torque applied at the top (N m: the top drive's motor torque at the
# quill, if there is a drive) and the hook load holding the string (N).
float64 applied_torque
float64 hook_load
# Torque in the string just below its top body (N m), what a torque sub
# under the quill measures; it differs from applied_torque by what
# accelerates the top body (and the drive's inertia). 0 for a one-body
# string.
float64 string_torque
# Height of the top hinge (m) and its axial velocity (m/s).
float64 top_axial_position
float64 top_axial_velocity
