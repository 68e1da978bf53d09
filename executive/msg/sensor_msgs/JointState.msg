# The state of a set of joints (sensor_msgs/msg/JointState).
std_msgs/Header header
string[] name
float64[] position
float64[] velocity
float64[] effort
