# Command to the drawworks (needs drawworks.enabled); applied from the next
# step. The block's velocity ramps at drawworks.max_block_acceleration.
std_msgs/Header header
# velocity (the drum follows block_velocity) or auto_driller (lowers the
# block to hold wob, never faster than rop; see docs/rig.md); empty keeps
# the current mode.
string mode
# Block velocity setpoint (m/s, + up: hoisting), velocity mode.
float64 block_velocity
# Auto-driller WOB setpoint (N), measured at the surface as tare - hook load.
float64 wob
# Auto-driller ROP limit (m/s): the block is lowered no faster than this.
float64 rop
