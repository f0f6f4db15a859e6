"""Drawing one game of a :class:`~pb_envs.pacman.state.GameState` with pygame, and the
``render()`` of the envs that show one.

The arcade's look: blue wall outlines on black, the ghost house with its pink door,
peach pills and blinking power pills, Ms. Pac-Man in yellow with her red bow and a
chomping mouth that faces her heading, Blinky red, Pinky pink, Inky cyan and Sue
orange with eyes that look where they go, edible ghosts blue (flashing white in their
last 50 ticks), the score and level clock above the maze, the lives and pills left
below. The maze is drawn once per renderer and blitted under every frame.

pygame is imported by the first renderer, not by this module, so an env that never
renders never loads it.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from pb_envs.pacman.maze import COLUMNS, LEFT, NEUTRAL, ROWS, STEPS, TILE_MAP, maze
from pb_envs.pacman.state import N_GHOSTS, GameState
from pb_envs.rendering import PygameCanvas, import_pygame

RENDER_FPS = 30
TILE = 16
PIXELS_PER_UNIT = TILE // 4
HUD_TOP, HUD_BOTTOM = 36, 36
SCREEN_SIZE = (COLUMNS * TILE, HUD_TOP + ROWS * TILE + HUD_BOTTOM)

BLACK = (0, 0, 0)
WALL_BLUE = (33, 33, 222)
DOOR_PINK = (255, 184, 222)
PILL_PEACH = (255, 184, 151)
YELLOW = (255, 255, 0)
BOW_RED = (255, 0, 0)
GHOST_COLOURS = ((255, 0, 0), (255, 184, 255), (0, 255, 255), (255, 184, 82))
EDIBLE_BLUE = (33, 33, 255)
EDIBLE_FLASH = (222, 222, 255)
FLASH_TICKS = 50
WHITE = (255, 255, 255)
PUPIL_BLUE = (33, 33, 255)
GHOST_HOUSE = (10, 12, 8, 5)
"""(column, row, width, height) of the ghost house in tiles."""


def _is_wall(c: int, r: int) -> bool:
    return not (0 <= c < COLUMNS and 0 <= r < ROWS) or TILE_MAP[r][c] == "#"


def node_pixel(node: int) -> tuple[int, int]:
    """The screen position of a node's centre."""
    x, y = maze().xy[node]
    return int(x) * PIXELS_PER_UNIT + TILE // 2, HUD_TOP + int(y) * PIXELS_PER_UNIT + TILE // 2


def _draw_walls(pygame: Any, surface: Any) -> None:
    """Outline every wall blob, an inset line along each side that faces a corridor."""
    inset, width = TILE // 2 - 1, 2
    for r in range(ROWS):
        for c in range(COLUMNS):
            if not _is_wall(c, r):
                continue
            left, top = c * TILE, HUD_TOP + r * TILE
            right, bottom = left + TILE - 1, top + TILE - 1
            open_up, open_down = not _is_wall(c, r - 1), not _is_wall(c, r + 1)
            open_left, open_right = not _is_wall(c - 1, r), not _is_wall(c + 1, r)
            x0 = left + inset if open_left else left
            x1 = right - inset if open_right else right
            y0 = top + inset if open_up else top
            y1 = bottom - inset if open_down else bottom
            if open_up:
                pygame.draw.line(surface, WALL_BLUE, (x0, y0), (x1, y0), width)
            if open_down:
                pygame.draw.line(surface, WALL_BLUE, (x0, y1), (x1, y1), width)
            if open_left:
                pygame.draw.line(surface, WALL_BLUE, (x0, y0), (x0, y1), width)
            if open_right:
                pygame.draw.line(surface, WALL_BLUE, (x1, y0), (x1, y1), width)
            # Inner corners: both sides are walls but the diagonal is a corridor.
            for dc, dr in ((-1, -1), (1, -1), (-1, 1), (1, 1)):
                if _is_wall(c + dc, r) and _is_wall(c, r + dr) and not _is_wall(c + dc, r + dr):
                    cx = left + (TILE - 1 - inset if dc > 0 else inset)
                    cy = top + (TILE - 1 - inset if dr > 0 else inset)
                    pygame.draw.line(
                        surface, WALL_BLUE, (cx, cy), (right if dc > 0 else left, cy), width
                    )
                    pygame.draw.line(
                        surface, WALL_BLUE, (cx, cy), (cx, bottom if dr > 0 else top), width
                    )


def _draw_ghost_house(pygame: Any, surface: Any) -> None:
    c, r, w, h = GHOST_HOUSE
    outer = pygame.Rect(
        c * TILE + TILE // 2, HUD_TOP + r * TILE + TILE // 2, (w - 1) * TILE, (h - 1) * TILE
    )
    pygame.draw.rect(surface, BLACK, outer.inflate(4, 4))
    pygame.draw.rect(surface, WALL_BLUE, outer, 2)
    pygame.draw.rect(surface, WALL_BLUE, outer.inflate(-8, -8), 2)
    door_x = node_pixel(maze().ghost_exit)[0]
    pygame.draw.rect(surface, DOOR_PINK, (door_x - TILE, outer.top, 2 * TILE, 5))


def draw_maze(pygame: Any) -> Any:
    """The static background: black, the walls and the ghost house."""
    surface = pygame.Surface(SCREEN_SIZE)
    surface.fill(BLACK)
    _draw_walls(pygame, surface)
    _draw_ghost_house(pygame, surface)
    return surface


def _draw_pacman(
    pygame: Any, surface: Any, centre: tuple[int, int], heading: int, tick: int
) -> None:
    radius = TILE // 2 + 1
    pygame.draw.circle(surface, YELLOW, centre, radius)
    facing = LEFT if heading == NEUTRAL else heading
    dx, dy = STEPS[facing]
    mouth = (
        (0.15 + 0.3 * abs(math.sin(tick * 0.6))) * math.pi if heading != NEUTRAL else 0.2 * math.pi
    )
    angle = math.atan2(dy, dx)
    far = radius + 2
    wedge = [centre] + [
        (centre[0] + far * math.cos(angle + a), centre[1] + far * math.sin(angle + a))
        for a in np.linspace(-mouth / 2, mouth / 2, 5)
    ]
    pygame.draw.polygon(surface, BLACK, wedge)
    # The bow sits on her head, on the side away from the mouth when facing sideways.
    bow_x = centre[0] - 3 * (dx if dx else -1)
    bow = (bow_x, centre[1] - radius + 2)
    pygame.draw.polygon(surface, BOW_RED, [bow, (bow[0] - 5, bow[1] - 4), (bow[0] - 5, bow[1] + 4)])
    pygame.draw.polygon(surface, BOW_RED, [bow, (bow[0] + 5, bow[1] - 4), (bow[0] + 5, bow[1] + 4)])
    pygame.draw.circle(surface, BOW_RED, bow, 2)


def _draw_ghost(
    pygame: Any,
    surface: Any,
    centre: tuple[int, int],
    colour: tuple[int, int, int],
    heading: int,
    edible: bool,
    tick: int,
) -> None:
    radius = TILE // 2 + 1
    x, y = centre
    pygame.draw.circle(surface, colour, (x, y - 1), radius)
    pygame.draw.rect(surface, colour, (x - radius, y - 1, 2 * radius + 1, radius))
    skirt_y = y + radius - 1
    shift = 2 if tick % 8 < 4 else 0
    feet = [(x - radius + shift + k * (2 * radius) // 3, skirt_y) for k in range(4)]
    for left, right in itertools.pairwise(feet):
        pygame.draw.polygon(surface, BLACK, [left, right, ((left[0] + right[0]) // 2, skirt_y - 3)])
    if edible:
        face = PILL_PEACH if colour == EDIBLE_BLUE else BOW_RED
        for ex in (x - 4, x + 4):
            pygame.draw.rect(surface, face, (ex - 1, y - 4, 3, 3))
        zigzag = [(x - 6 + 2 * k, y + 3 + (k % 2) * 2) for k in range(7)]
        pygame.draw.lines(surface, face, False, zigzag, 1)
        return
    dx, dy = STEPS[heading] if heading != NEUTRAL else (0, 0)
    for ex in (x - 4, x + 4):
        pygame.draw.ellipse(surface, WHITE, (ex - 3, y - 6, 7, 8))
        pygame.draw.circle(surface, PUPIL_BLUE, (ex + 2 * dx, y - 2 + 2 * dy), 2)


def _lair_spot(ghost: int) -> tuple[int, int]:
    c, r, w, h = GHOST_HOUSE
    x = (c + 1.5 + ghost * (w - 3) / (N_GHOSTS - 1)) * TILE
    y = HUD_TOP + (r + h / 2) * TILE
    return int(x), int(y)


class PacManRenderer:
    """Frames of one game of a batch on a :class:`~pb_envs.rendering.PygameCanvas`."""

    def __init__(self, render_mode: str, fps: int):
        self.pygame = import_pygame()
        self.canvas = PygameCanvas(
            SCREEN_SIZE, render_mode, fps, caption="Ms. Pac-Man (PacMan-PB-v0)"
        )
        self.pygame.font.init()
        self.font = self.pygame.font.Font(None, 26)
        self.background = draw_maze(self.pygame)

    def show(self, s: GameState, row: int) -> np.ndarray | None:
        """Paint game ``row`` of ``s``; an ``(h, w, 3)`` uint8 array in ``rgb_array`` mode."""
        return self.canvas.show(lambda surface: self.draw(surface, s, row))

    def _text(
        self,
        surface: Any,
        text: str,
        colour: tuple[int, int, int],
        at: tuple[int, int],
        anchor: str,
    ) -> None:
        image = self.font.render(text, True, colour)
        rect = image.get_rect(**{anchor: at})
        surface.blit(image, rect)

    def draw(self, surface: Any, s: GameState, row: int) -> None:
        pygame = self.pygame
        m = maze()
        tick = int(s.level_tick[row])
        surface.blit(self.background, (0, 0))
        pills = s.pills[row, :-1]
        blink = tick % 20 < 10
        for index in np.flatnonzero(pills):
            centre = node_pixel(m.pill_nodes[index])
            if not m.is_power[index]:
                pygame.draw.rect(surface, PILL_PEACH, (centre[0] - 2, centre[1] - 2, 4, 4))
            elif blink:
                pygame.draw.circle(surface, PILL_PEACH, centre, 7)
        for ghost in range(N_GHOSTS):
            in_lair = s.ghosts[row, ghost] == m.lair
            centre = _lair_spot(ghost) if in_lair else node_pixel(s.ghosts[row, ghost])
            edible_time = int(s.edible[row, ghost])
            colour = GHOST_COLOURS[ghost]
            if edible_time > 0:
                flashing = edible_time < FLASH_TICKS and tick % 16 < 8
                colour = EDIBLE_FLASH if flashing else EDIBLE_BLUE
            heading = NEUTRAL if in_lair else int(s.ghost_dirs[row, ghost])
            _draw_ghost(pygame, surface, centre, colour, heading, edible_time > 0, tick)
        if not s.game_over[row]:
            _draw_pacman(pygame, surface, node_pixel(s.pacman[row]), int(s.pacman_dir[row]), tick)
        self._draw_hud(surface, s, row, tick)

    def _draw_hud(self, surface: Any, s: GameState, row: int, tick: int) -> None:
        pygame = self.pygame
        width, height = SCREEN_SIZE
        self._text(surface, f"SCORE {int(s.score[row])}", WHITE, (8, HUD_TOP // 2), "midleft")
        self._text(surface, f"TICK {tick}/4000", WHITE, (width - 8, HUD_TOP // 2), "midright")
        for life in range(max(int(s.lives[row]) - 1, 0)):
            centre = (16 + life * 26, height - HUD_BOTTOM // 2)
            _draw_pacman(pygame, surface, centre, LEFT, 1)
        pills_left = int(s.pills_left[row])
        self._text(
            surface,
            f"PILLS {pills_left}",
            PILL_PEACH,
            (width - 8, height - HUD_BOTTOM // 2),
            "midright",
        )
        banner = "GAME OVER" if s.game_over[row] else "LEVEL CLEARED" if pills_left == 0 else None
        if banner is not None:
            colour = BOW_RED if s.game_over[row] else YELLOW
            self._text(
                surface, banner, colour, (width // 2, HUD_TOP + 17 * TILE + TILE // 2), "center"
            )

    def close(self) -> None:
        self.canvas.close()


class RendersGameZero:
    """``render()`` and ``close()`` for an env that shows game 0 of its ``self.game``.

    The renderer (a pygame canvas) is created on the first ``render()``.
    """

    render_mode: str | None
    metadata: ClassVar[dict[str, Any]]
    game: GameState | None
    _renderer: PacManRenderer | None = None

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode: pass render_mode='rgb_array' "
                "or 'human' when making the env"
            )
            return None
        if self.game is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            self._renderer = PacManRenderer(self.render_mode, self.metadata["render_fps"])
        return self._renderer.show(self.game, 0)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
