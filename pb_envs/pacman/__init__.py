"""Headless Ms. Pac-Man (``PacMan-PB-v0``): the first level of Ms. Pac-Man vs Ghosts.

Spec: ``shared/specs/pacman.md``. The game, bottom up (each module imports only those
above it):

- :mod:`~pb_envs.pacman.maze`: the movement graph and its distances;
  :mod:`~pb_envs.pacman.tables`: the movement rules as lookup tables.
- :mod:`~pb_envs.pacman.state`: the first level's constants and ``GameState``, a batch
  of games as arrays.
- :mod:`~pb_envs.pacman.ghosts`: the ghost controllers and the hook for your own.
- :mod:`~pb_envs.pacman.engine`: the tick of a batch.
- :mod:`~pb_envs.pacman.play`: a player's step (one tick, or to the next junction) and
  her legal moves.
- :mod:`~pb_envs.pacman.observations`: the ``features`` and ``grid`` encodings;
  :mod:`~pb_envs.pacman.render`: pygame frames.

On top of the game: :mod:`~pb_envs.pacman.env`, the Gymnasium env and its vector env;
:mod:`~pb_envs.pacman.parallel`, the PettingZoo env with the ghosts as agents
(``pb_envs.pacman_parallel_v0``); :mod:`~pb_envs.pacman.controllers`, the reference
Ms. Pac-Man players.
"""
