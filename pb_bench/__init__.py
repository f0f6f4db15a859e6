"""The ``pb-bench`` command: run, evaluate and compare learners on the paper's domains.

``pb_bench`` composes ``pb_envs`` and ``agents``; neither imports it.
"""
