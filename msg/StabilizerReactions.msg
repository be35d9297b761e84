# Reactions of every stabilizer, stamped with sim time.
std_msgs/Header header
StabilizerReaction[] stabilizers
