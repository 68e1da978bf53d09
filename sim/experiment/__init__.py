"""``wrc experiment``: the paper's protocol (and any other) in one command, locally or on a Ray cluster.

``config`` reads and checks a config, ``jobs`` runs one demonstration or episode, ``engine`` runs jobs in parallel
(local processes or Ray), ``runner`` orders the work and keeps every result, ``classify`` explains failures,
``results`` and ``plots`` report. See ``docs/experiments.md``.
"""
