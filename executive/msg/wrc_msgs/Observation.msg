# What the robot's perception saw at one tick.
std_msgs/Header header
# The entities seen
string[] entities
Relation[] relations
# What the simulated worker was doing (ground truth, for reading the log; "" when unknown)
string worker
