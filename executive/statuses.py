"""The statuses of a tree's nodes, keyed by node identity; and the key each node has in a run log's ``statuses``.

Inside the executive a node is its identity (``node.id``), never its name: a behaviour called ``decide`` is a
branch named ``decide`` beside the ``decide`` node, and both have a status. A run log's tick record needs string
keys (:mod:`executive.runlog`); :func:`node_keys` gives each node its name when no other node of the tree has that
name, else its path from the root (``wrc executive/act/decide``), with the child's index where siblings share the
name (``wrc executive/act/wait[5]``), so no two nodes share a key and a tree of unique names logs its names::

    keys = node_keys(root)                 # {node.id: "decide", ...}, once per tree
    logged_statuses(root, keys)            # {"decide": "SUCCESS", ...}: the tick record's statuses
"""

from __future__ import annotations

import uuid
from collections import Counter
from collections.abc import Mapping

import py_trees

__all__ = ["logged_nodes", "logged_statuses", "node_keys"]


def node_keys(root: py_trees.behaviour.Behaviour) -> dict[uuid.UUID, str]:
    """Node identity -> its key in a run log: its name where unique in the tree, else its path (module doc)."""
    counts = Counter(node.name for node in root.iterate())
    keys: dict[uuid.UUID, str] = {}

    def visit(node: py_trees.behaviour.Behaviour, path: str) -> None:
        keys[node.id] = node.name if counts[node.name] == 1 else path
        siblings = Counter(child.name for child in node.children)
        for i, child in enumerate(node.children):
            step = child.name if siblings[child.name] == 1 else f"{child.name}[{i}]"
            visit(child, f"{path}/{step}")

    visit(root, root.name)
    return keys


def logged_nodes(root: py_trees.behaviour.Behaviour,
                 keys: Mapping[uuid.UUID, str]) -> list[tuple[str, py_trees.behaviour.Behaviour]]:
    """(run-log key, node) of every node of ``root``, in the tree's order: listed once for a tree that keeps its
    shape while it runs, as a runtime's does (walking the tree is a good part of a tick's cost)."""
    return [(keys[node.id], node) for node in root.iterate()]


def logged_statuses(root: py_trees.behaviour.Behaviour, keys: Mapping[uuid.UUID, str],
                    nodes: list[tuple[str, py_trees.behaviour.Behaviour]] | None = None) -> dict[str, str]:
    """Run-log key -> status value, for every node of the tree (``keys``: :func:`node_keys` of ``root``; ``nodes``:
    its :func:`logged_nodes`, when listed already)."""
    return {key: node.status.value for key, node in (logged_nodes(root, keys) if nodes is None else nodes)}
