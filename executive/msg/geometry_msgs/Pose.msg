# A position and an orientation (geometry_msgs/msg/Pose).
Point position
Quaternion orientation
