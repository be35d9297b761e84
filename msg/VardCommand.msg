# Command to the VARD tool: axial force amplitude * sin(2 pi frequency t).
std_msgs/Header header
bool enabled
# Force amplitude (N) and frequency (Hz).
float64 amplitude
float64 frequency
