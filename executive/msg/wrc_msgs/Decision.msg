# What the executive decided at one tick, and why.
std_msgs/Header header
# The learned states that match what the robot observes (the static match)
string[] static_candidates
# The static candidates that also fit how the scene is changing (the dynamic match)
string[] dynamic_candidates
# The behaviour chosen, or "wait"
string decision
# The reason, as wrc decide says it
string note
# The behaviour running, "" when none
string active
# Who drives the robot during a takeover ("" while the executive does)
string operator
