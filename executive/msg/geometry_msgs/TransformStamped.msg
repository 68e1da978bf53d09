# The pose of child_frame_id in header.frame_id (geometry_msgs/msg/TransformStamped).
std_msgs/Header header
string child_frame_id
Transform transform
