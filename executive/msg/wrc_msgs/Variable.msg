# One monitored variable, in SI units (m, m/s, s) or a count.
string name
float64 value
