# One node of the behaviour tree at one tick. The fields and status constants are those of
# py_trees_ros_interfaces/msg/Behaviour that a run log carries (it logs no ids, classes or tree structure).
uint8 INVALID = 1
uint8 RUNNING = 2
uint8 SUCCESS = 3
uint8 FAILURE = 4

# The node's key in the run log: its name, or its path from the root where another node has the same name
string name
# INVALID, RUNNING, SUCCESS or FAILURE
uint8 status
# Whether the node took part in this tick (its status is not INVALID)
bool is_active
