# Top-drive quill speed setpoint about +Z (rad/s), the built-in controller
# that closes the speed loop and the ramp to the setpoint; applied from the
# next step (needs top_drive.enabled).
std_msgs/Header header
float64 speed
# stiff_pi, soft_speed or z_torque (see docs/rig.md), or torque (the
# surface_torque topic sets the motor torque); empty keeps the current one.
string controller
# Ramp rate to the setpoint (rad/s^2): 0 ramps at the rated
# top_drive.max_acceleration; a slower rate is allowed, a faster or a
# negative one is refused.
float64 acceleration
