"""pygame frames of Ms. Pac-Man: what a person sees must show the game's state."""

import gymnasium as gym
import numpy as np

import pb_envs  # noqa: F401  (registers PacMan-PB-v0)
from pb_envs.pacman.env import PacManEnv, PacManVectorEnv
from pb_envs.pacman.maze import DOWN, maze
from pb_envs.pacman.render import (
    EDIBLE_BLUE,
    EDIBLE_FLASH,
    GHOST_COLOURS,
    PILL_PEACH,
    SCREEN_SIZE,
    WALL_BLUE,
    YELLOW,
    node_pixel,
)


def count(frame, colour):
    return int((frame == np.array(colour, dtype=np.uint8)).all(axis=2).sum())


def around(frame, centre, radius=9):
    x, y = centre
    return frame[y - radius : y + radius + 1, x - radius : x + radius + 1]


def node(x: int, y: int) -> int:
    return maze().node_at(x, y)


def test_frame_shows_maze_pills_pacman_and_ghosts():
    env = PacManEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    width, height = SCREEN_SIZE
    assert frame.shape == (height, width, 3) and frame.dtype == np.uint8
    assert count(frame, WALL_BLUE) > 5000
    assert count(frame, YELLOW) > 100
    x, y = node_pixel(env.game.pacman[0])
    assert tuple(frame[y, x + 4]) == YELLOW  # her body; the mouth faces LEFT
    assert tuple(frame[y, x - 6]) == (0, 0, 0)
    pills_before = count(frame, PILL_PEACH)
    # Ghosts wait in the house in their colours.
    for colour in GHOST_COLOURS:
        assert count(frame, colour) > 50
    for _ in range(30):
        env.step(3)
    assert count(env.render(), PILL_PEACH) < pills_before  # eaten pills disappear


def test_edible_ghosts_are_blue_then_flash():
    env = PacManEnv(render_mode="rgb_array")
    env.reset(seed=0)
    s = env.game
    s.pacman[0], s.pacman_dir[0] = node(4, 7), DOWN  # one node above a power pill
    s.lair[0, 0], s.ghosts[0, 0], s.ghost_dirs[0, 0] = 0, node(60, 16), 1
    env.step(DOWN)
    blinky = node_pixel(s.ghosts[0, 0])
    ghost = around(env.render(), blinky)
    assert count(ghost, EDIBLE_BLUE) > 50 and count(ghost, GHOST_COLOURS[0]) == 0
    s.edible[0, 0] = 20
    s.level_tick[0] = 0  # the flash shows on the first half of every 16 ticks
    assert count(around(env.render(), blinky), EDIBLE_FLASH) > 50
    s.level_tick[0] = 8
    assert count(around(env.render(), blinky), EDIBLE_FLASH) == 0


def test_human_mode_opens_a_window():
    env = gym.make("PacMan-PB-v0", render_mode="human")
    env.reset(seed=0)
    _, _, _, _, info = env.step(1)
    assert env.render() is None and info["level_tick"] == 1
    env.close()


def test_vector_env_renders_one_frame_per_row():
    vector = PacManVectorEnv(2, render_mode="rgb_array")
    vector.reset(seed=0)
    vector.game.pacman[1] = node(4, 4)
    frames = vector.render()
    assert len(frames) == 2 and frames[0].shape == frames[1].shape
    assert not np.array_equal(frames[0], frames[1])
