# What the downhole sensor sub measures (docs/rig.md), stamped with the sim
# time the sample was taken. On downhole/high_rate at downhole.rate; on
# downhole/telemetry one every downhole.telemetry_interval, published
# downhole.telemetry_latency later (the stamp stays the sample's time).
std_msgs/Header header
# Depth of the sub below the top of the string (m).
float64 depth
# Accelerometer: specific force (acceleration less gravity, m/s^2) in the
# sub's own frame, which turns with the string: x and y across the string,
# z along it, up. At rest in a vertical hole it reads +9.81 along z.
float64 acceleration_x
float64 acceleration_y
float64 acceleration_z
# Rotation speed of the sub (rpm).
float64 rpm
# Bending moment (N m, magnitude), axial compression ("downhole WOB", N,
# compression positive) and torque ("downhole TOB", N m) of the string at
# the sub.
float64 bending_moment
float64 wob
float64 tob
