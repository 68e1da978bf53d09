# A span of time, as ROS 2 defines it (builtin_interfaces/msg/Duration).
int32 sec
uint32 nanosec
