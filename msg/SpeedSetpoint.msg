# Top-drive quill speed setpoint about +Z (rad/s) and the built-in
# controller that closes the speed loop; applied from the next step (needs
# top_drive.enabled). The drive ramps to a new setpoint at
# top_drive.max_acceleration.
std_msgs/Header header
float64 speed
# stiff_pi, soft_speed or z_torque (see docs/rig.md), or torque (the
# surface_torque topic sets the motor torque); empty keeps the current one.
string controller
