# Hoisting force at the top (N, upward, >= 0: a cable cannot push).
std_msgs/Header header
float64 load
