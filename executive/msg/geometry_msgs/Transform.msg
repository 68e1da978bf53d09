# The transform between two coordinate frames (geometry_msgs/msg/Transform).
Vector3 translation
Quaternion rotation
