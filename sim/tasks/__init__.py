"""Task YAML files (package data)."""
