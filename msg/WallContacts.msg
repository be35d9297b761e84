# Wall contact of every body from the top down, stamped with sim time, and
# the totals the surface carries for it: the wall's friction torque on the
# whole string (N m) and its axial friction force (N, up positive).
std_msgs/Header header
WallContact[] contacts
float64 total_friction_torque
float64 total_axial_friction
