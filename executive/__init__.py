"""wrc-executive: learn Extended Semantic Event Chains from demonstrations and run them as behaviour trees.

Nothing in this package knows of PyBullet, panels or any one task: it works on typed semantic graphs.
"""

__version__ = "0.1.0"
