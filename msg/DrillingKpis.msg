# Drilling KPIs over a sliding window of sim time (node.kpi_window) of the
# bit's published samples, stamped with sim time (definitions: docs/rig.md).
std_msgs/Header header
# Sim time the window spans (s).
float64 window
# Stick-slip index (max - min) / (2 mean) of the bit's rpm: 0 steady, 1 and
# above the bit stops in each cycle; 0 while the mean is not positive.
float64 stick_slip_index
float64 bit_rpm_mean
float64 bit_rpm_min
float64 bit_rpm_max
# Mechanical specific energy (Teale 1965) from the window means (Pa):
# WOB / A + 2 pi N TOB / (A ROP), A the bit's area, N in rev/s; 0 while
# the mean ROP is 0.
float64 mse
# Times the bit left the hole bottom within the window.
uint32 bit_bounces
# Whirl indicator: the bit centre's mean orbital speed about the hole axis
# over its mean spin speed (+1 forward synchronous whirl, negative backward
# whirl, 0 on the axis or not turning), and the RMS of its distance from
# the axis (m).
float64 whirl_ratio
float64 lateral_rms
# The top drive's controller (top_drive.controller or the last
# speed_setpoint) and its ramped speed setpoint (rad/s); "none" and 0
# without a top drive.
string controller
float64 speed_setpoint
