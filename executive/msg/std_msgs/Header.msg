# Standard metadata for higher-level stamped data types (std_msgs/msg/Header).
builtin_interfaces/Time stamp
string frame_id
