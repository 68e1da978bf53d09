# One observed relation between two entities, e.g. contact(floor, wall).
string type
string a
string b
