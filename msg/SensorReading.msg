# One reading of a rig surface sensor (sensors/torque: N m, sensors/speed:
# rad/s, sensors/hook_load: N, sensors/block_position: m), stamped with the
# sim time it was taken; frame_id is the hole frame. See docs/rig.md.
std_msgs/Header header
# What the sensor reports: the true value through the sensor's first-order
# lag, plus its seeded Gaussian noise, quantised to its resolution.
float64 value
# Variance of that noise (its standard deviation squared), as sensor_msgs
# types give it; 0 for a noiseless sensor.
float64 variance
# The true value at the same instant (no lag, no noise): for scoring
# estimators and filters; a real rig does not have it.
float64 true_value
