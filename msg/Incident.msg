# An incident taking effect at header.stamp (sim time), from the
# inject_incident service or scripted in the incidents.* parameters
# (scripted = true). Bags record these; `drillstring_sim simulate --inputs`
# replays the injected ones (the scripted ones come from the parameters).
std_msgs/Header header
# formation_change, stuck_bit, free_bit, lateral_impulse, friction_change,
# sensor_failure or sensor_repair (docs/rig.md).
string kind
# formation_change: rock strength factor (x the rock.* values);
# stuck_bit: holding torque (N m, 0: held until free_bit);
# lateral_impulse: impulse (N s); friction_change: bit friction factor;
# sensor_failure drift: drift rate (the sensor's unit per second).
float64 value
# lateral_impulse: depth along the string (m) and horizontal direction
# (rad from +X towards +Y, frame header.frame_id).
float64 depth
float64 direction
# sensor_failure, sensor_repair: torque, speed, hook_load or block_position.
string sensor
# sensor_failure: frozen, drift or dropout.
string failure
bool scripted
