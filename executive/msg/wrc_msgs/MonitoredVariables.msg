# The monitored variables and the guards at one tick. Plot one in Foxglove with the message path
#   /variables.variables[:]{name=="worker_robot_distance"}.value
std_msgs/Header header
Variable[] variables
Guard[] guards
