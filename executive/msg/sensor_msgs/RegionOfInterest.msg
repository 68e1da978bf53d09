# A region of an image (sensor_msgs/msg/RegionOfInterest); all zeros: the whole image.
uint32 x_offset
uint32 y_offset
uint32 height
uint32 width
bool do_rectify
