# How the run ended.
std_msgs/Header header
bool success
string reason
# The record's other fields (panels, referee, stages, ...), each value as JSON text
diagnostic_msgs/KeyValue[] fields
