"""Human demonstrations: a pygame recorder and the demonstration file format.

``demos`` depends on ``pb_envs`` only.
"""
