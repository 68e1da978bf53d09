# What the pixel values of a mono8 label image (sensor_msgs/msg/Image on the same stamp and frame) mean:
# a pixel of value i shows the entity labels[i]; labels[0] is "" (nothing).
std_msgs/Header header
string[] labels
