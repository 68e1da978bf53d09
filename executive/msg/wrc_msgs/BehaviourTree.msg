# The executive's behaviour tree after one tick: every node's status (the shape of
# py_trees_ros_interfaces/msg/BehaviourTree, without the blackboard and the tick statistics).
std_msgs/Header header
Behaviour[] behaviours
# Whether any node's status differs from the previous tick's (true on the first tick)
bool changed
# The behaviour running now, "" when none
string active
# The tip of the tree and its feedback message ("NODE: MESSAGE"), "" when none
string feedback
