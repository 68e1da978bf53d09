# Time, as ROS 2 defines it (builtin_interfaces/msg/Time).
int32 sec
uint32 nanosec
