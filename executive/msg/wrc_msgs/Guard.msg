# One guard's value at a tick.
string name
bool value
