"""Sub-commands of ``wrc``, one module each, each exposing ``add_parser(subparsers)``."""
