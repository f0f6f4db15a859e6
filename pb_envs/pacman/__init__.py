"""Headless Ms. Pac-Man (``PacMan-PB-v0``): the first level of Ms. Pac-Man vs Ghosts.

Spec: ``shared/specs/pacman.md``. :mod:`~pb_envs.pacman.maze` builds the movement graph,
:mod:`~pb_envs.pacman.engine` runs a batch of games, :mod:`~pb_envs.pacman.ghosts` holds
the ghost controllers, :mod:`~pb_envs.pacman.controllers` the reference Ms. Pac-Man
players.
"""
