"""Worker strategy YAML files (package data)."""
