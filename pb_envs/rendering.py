"""A pygame canvas for the envs: an off-screen surface, a window in ``human`` mode.

pygame is imported on first use, so that importing an env costs nothing and a
headless machine never opens a display unless ``render_mode="human"`` asks for one
(set ``SDL_VIDEODRIVER=dummy`` to run human mode without a screen, as the tests do).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np

from pb_core.checks import check_choice


def check_render_mode(render_mode: object, modes: list[str]) -> None:
    """The one-line error for a render mode an env does not offer."""
    if render_mode is not None:
        check_choice("render_mode", render_mode, modes, more=" or None")


def import_pygame() -> Any:
    """pygame, without its start-up banner."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    return pygame


class PygameCanvas:
    """Draws frames with a callback; returns them as arrays or shows them in a window."""

    def __init__(self, size: tuple[int, int], render_mode: str, fps: int, caption: str):
        self.pygame = import_pygame()
        self.size = size
        self.render_mode = render_mode
        self.fps = fps
        self.surface = self.pygame.Surface(size)
        self.window = None
        self.clock = None
        if render_mode == "human":
            self.pygame.display.init()
            self.window = self.pygame.display.set_mode(size)
            self.pygame.display.set_caption(caption)
            self.clock = self.pygame.time.Clock()

    def show(self, paint: Callable[[Any], None]) -> np.ndarray | None:
        """Paint one frame; an ``(height, width, 3)`` uint8 array in ``rgb_array`` mode."""
        paint(self.surface)
        if self.render_mode == "rgb_array":
            return np.transpose(self.pygame.surfarray.array3d(self.surface), (1, 0, 2))
        self.window.blit(self.surface, (0, 0))
        self.pygame.event.pump()
        self.pygame.display.flip()
        self.clock.tick(self.fps)
        return None

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None
