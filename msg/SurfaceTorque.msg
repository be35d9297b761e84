# Rotary table / top drive torque about +Z (N m); applied from the next step.
std_msgs/Header header
float64 torque
