# Reaction of one stabilizer on the string (N), in the hole frame.
float64 depth
float64 fx
float64 fy
float64 magnitude
bool in_contact
