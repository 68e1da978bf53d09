# An event of the executive: skill_started, skill_succeeded, skill_failed, skill_halted, guard_false, ...
std_msgs/Header header
string event
# The behaviour it concerns, "" when none
string behaviour
string detail
# The record's other fields, each value as JSON text
diagnostic_msgs/KeyValue[] fields
