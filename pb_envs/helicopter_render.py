"""Drawing one state of Helicopter Hover (:mod:`pb_envs.helicopter`) with pygame.

One 900 x 570 frame (the dynamics' ``screen_size``): the position from above (north up,
east right) and from the side (north right, altitude up), each ±20 m with gridlines
every 5 m and the crash limits in red; an attitude indicator (roll and pitch, its
pitch ladder every 10° and the 30° limit in red) over a heading tape; the four
controls as last applied (clipped) as bars from -1 to 1; the step, the hovering steps,
and the crash cause once crashed. The frame is a function of the state alone.

:mod:`pb_envs.helicopter` imports this module when it first draws, since this one
reads its state layout; pygame is imported then too, so an env that never renders
loads neither.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pb_envs.helicopter import (
    ACTION,
    CRASH,
    CRASH_CAUSES,
    HORIZON,
    HOVERED,
    MAX_POSITION,
    POSITION,
    QUATERNION,
    STEP,
    VELOCITY,
    rotation,
)
from pb_envs.rendering import import_pygame

BACKGROUND = (255, 255, 255)
INK = (30, 30, 30)
GRID = (215, 215, 215)
LIMIT = (200, 30, 30)
HELICOPTER = (30, 60, 200)
SKY, GROUND = (110, 170, 230), (150, 105, 60)
CONTROL_NAMES = ("a0 aileron (roll)", "a1 elevator (pitch)", "a2 rudder (yaw)", "a3 collective")
CONTROL_COLOURS = ((200, 90, 40), (40, 150, 90), (150, 60, 170), (40, 110, 200))
PANEL = 280  # the side of the two position views, in pixels
PIXELS_PER_DEGREE = 3.0  # of the attitude indicator's pitch scale


def attitude_angles(state: np.ndarray) -> tuple[float, float, float, float]:
    """(roll, pitch, heading, rotation from level) in degrees, of the state's quaternion;
    the last is what the crash limit |qw| < cos 15° bounds at 30°."""
    qx, qy, qz, qw = state[QUATERNION : QUATERNION + 4] / np.linalg.norm(
        state[QUATERNION : QUATERNION + 4]
    )
    roll = math.atan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = math.asin(min(max(2 * (qw * qy - qz * qx), -1.0), 1.0))
    heading = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    tilt = 2 * math.acos(min(abs(qw), 1.0))
    return tuple(math.degrees(angle) for angle in (roll, pitch, heading, tilt))


def draw_helicopter(surface: Any, state: np.ndarray) -> None:
    """One frame of ``state`` on a surface of the dynamics' ``screen_size``: the position
    from above and from the side, the attitude indicator, the four controls and the step
    count (the module docstring)."""
    pygame = import_pygame()
    pygame.font.init()
    fonts = {points: pygame.font.Font(None, points) for points in (20, 24, 34)}

    def text(words: str, at: tuple[float, float], points: int = 20, colour=INK, centre=False):
        image = fonts[points].render(words, True, colour)
        x, y = at
        surface.blit(image, (x - image.get_width() / 2, y) if centre else (x, y))

    surface.fill(BACKGROUND)
    r = rotation(*state[QUATERNION : QUATERNION + 4])
    nose = (r[0], r[3], r[6])  # R(Q)·(1, 0, 0): the body x axis in north-east-down
    mast = (-r[2], -r[5], -r[8])  # R(Q)·(0, 0, -1): the body's up
    p_n, p_e, p_d = state[POSITION : POSITION + 3]

    # From above: north up, east right, the ±20 m crash square.
    left, top = 20, 50
    _position_view(
        pygame, surface, (left, top), horizontal=p_e, vertical=p_n,
        heading=(nose[1], -nose[0]), mast=None, vertical_limit=True,
    )
    text("from above: north up, east right", (left, top - 26), 24)
    text(f"north {p_n:+.2f} m   east {p_e:+.2f} m", (left, top + PANEL + 8))
    text("grid 5 m; red: the crash limits, ±20 m", (left, top + PANEL + 54), colour=LIMIT)
    # From the side (looking west): north right, altitude up; altitude has no limit.
    left = 330
    _position_view(
        pygame, surface, (left, top), horizontal=p_n, vertical=-p_d,
        heading=(nose[0], nose[2]), mast=(mast[0], mast[2]), vertical_limit=False,
    )
    text("from the side: north right, altitude up", (left, top - 26), 24)
    v_n, v_e, v_d = state[VELOCITY : VELOCITY + 3]
    text(f"altitude {-p_d:+.2f} m", (left, top + PANEL + 8))
    text("altitude: no limit", (left, top + PANEL + 54))
    text(f"velocity N {v_n:+.2f}  E {v_e:+.2f}  D {v_d:+.2f} m/s (limit 5)", (20, top + PANEL + 31))

    roll, pitch, heading, tilt = attitude_angles(state)
    _attitude_indicator(pygame, surface, (755, top + 120), 110, roll, pitch)
    text("attitude", (755, top - 26), 24, centre=True)
    text(f"roll {roll:+.1f}°  pitch {pitch:+.1f}°", (755, top + 236), centre=True)
    _heading_strip(pygame, surface, text, (640, top + 272), 230, heading)
    text(f"heading {heading:+.1f}°", (755, top + 302), centre=True)
    text(f"rotation from level {tilt:.1f}° (limit 30°)", (755, top + 322), centre=True,
         colour=LIMIT if tilt > 25.0 else INK)

    # The four controls, as last applied (clipped), from -1 to 1.
    bar_left, bar_width, row = 190, 360, 425
    for i, (name, colour) in enumerate(zip(CONTROL_NAMES, CONTROL_COLOURS, strict=True)):
        y = row + 34 * i
        value = float(state[ACTION + i])
        text(name, (20, y + 3))
        pygame.draw.rect(surface, GRID, (bar_left, y, bar_width, 22))
        middle = bar_left + bar_width / 2
        end = middle + value * bar_width / 2
        pygame.draw.rect(surface, colour, (min(middle, end), y, abs(end - middle), 22))
        pygame.draw.line(surface, INK, (middle, y - 3), (middle, y + 25), 2)
        text(f"{value:+.3f}", (bar_left + bar_width + 12, y + 3))

    step, crash = int(state[STEP]), int(state[CRASH])
    text(f"step {step} / {HORIZON}", (660, row), 34)
    text(f"hovering steps {int(state[HOVERED])}", (660, row + 36), 24)
    if crash:
        text("CRASHED", (660, row + 66), 34, LIMIT)
        text(f"first limit crossed: {CRASH_CAUSES[crash - 1]}", (660, row + 98), 24, LIMIT)
    else:
        text("in flight", (660, row + 66), 34, (30, 140, 60))


def _position_view(pygame, surface, corner, horizontal, vertical, heading, mast, vertical_limit):
    """A ±20 m square view of the position: gridlines every 5 m, the crash limits in red,
    the target (the origin) as a cross, the helicopter with its nose (and rotor mast)."""
    left, top = corner
    half = PANEL / 2
    scale = half / MAX_POSITION
    centre = (left + half, top + half)
    for metres in range(-15, 20, 5):
        x, y = centre[0] + metres * scale, centre[1] + metres * scale
        pygame.draw.line(surface, GRID, (x, top), (x, top + PANEL))
        pygame.draw.line(surface, GRID, (left, y), (left + PANEL, y))
    pygame.draw.rect(surface, INK, (left, top, PANEL, PANEL), 1)
    # The crash limits: |pN|, |pE| <= 20 m, on the view's edges (altitude has none).
    pygame.draw.line(surface, LIMIT, (left, top), (left, top + PANEL), 3)
    pygame.draw.line(surface, LIMIT, (left + PANEL, top), (left + PANEL, top + PANEL), 3)
    if vertical_limit:
        pygame.draw.line(surface, LIMIT, (left, top), (left + PANEL, top), 3)
        pygame.draw.line(surface, LIMIT, (left, top + PANEL), (left + PANEL, top + PANEL), 3)
    pygame.draw.line(surface, INK, (centre[0] - 8, centre[1]), (centre[0] + 8, centre[1]), 1)
    pygame.draw.line(surface, INK, (centre[0], centre[1] - 8), (centre[0], centre[1] + 8), 1)
    # Off the scale, the helicopter is pinned to the edge.
    x = centre[0] + min(max(horizontal, -MAX_POSITION), MAX_POSITION) * scale
    y = centre[1] - min(max(vertical, -MAX_POSITION), MAX_POSITION) * scale
    nose_x, nose_y = _unit(heading)
    # The fuselage from tail to nose, the nose end a dot.
    tail, nose = (x - 16 * nose_x, y - 16 * nose_y), (x + 12 * nose_x, y + 12 * nose_y)
    pygame.draw.line(surface, HELICOPTER, tail, nose, 4)
    pygame.draw.circle(surface, HELICOPTER, nose, 4)
    if mast is None:
        pygame.draw.circle(surface, HELICOPTER, (x, y), 15, 2)  # the rotor disc
    else:
        up_x, up_y = _unit((mast[0], mast[1]))
        # Screen y grows downwards; the mast's world "down" component is mast[1].
        top_x, top_y = x + 10 * up_x, y + 10 * up_y
        pygame.draw.line(surface, HELICOPTER, (x, y), (top_x, top_y), 3)
        pygame.draw.line(
            surface, HELICOPTER, (top_x - 18 * up_y, top_y + 18 * up_x),
            (top_x + 18 * up_y, top_y - 18 * up_x), 3,
        )


def _unit(vector: tuple[float, float]) -> tuple[float, float]:
    length = math.hypot(vector[0], vector[1])
    return (0.0, 0.0) if length < 1e-9 else (vector[0] / length, vector[1] / length)


def _attitude_indicator(pygame, surface, centre, radius, roll, pitch):
    """An artificial horizon: sky and ground turned by the roll and shifted by the pitch,
    a pitch ladder every 10° (30° in red, the attitude limit), fixed wings at the centre."""
    cx, cy = centre
    # The horizon's direction and its downward normal on the screen (y grows downwards):
    # a right roll raises the horizon's right end, a nose-up pitch lowers the horizon.
    d_x, d_y = math.cos(math.radians(roll)), -math.sin(math.radians(roll))
    n_x, n_y = -d_y, d_x

    def ladder_point(degrees: float, along: float) -> tuple[float, float]:
        offset = (pitch - degrees) * PIXELS_PER_DEGREE
        return cx + offset * n_x + along * d_x, cy + offset * n_y + along * d_y

    clip = pygame.Rect(cx - radius, cy - radius, 2 * radius, 2 * radius)
    surface.set_clip(clip)
    surface.fill(SKY, clip)
    far = 4 * radius
    ground = [
        ladder_point(0.0, -far), ladder_point(0.0, far),
        (ladder_point(0.0, far)[0] + far * n_x, ladder_point(0.0, far)[1] + far * n_y),
        (ladder_point(0.0, -far)[0] + far * n_x, ladder_point(0.0, -far)[1] + far * n_y),
    ]
    pygame.draw.polygon(surface, GROUND, ground)
    pygame.draw.line(surface, (255, 255, 255), ladder_point(0.0, -far), ladder_point(0.0, far), 2)
    for degrees in (-30, -20, -10, 10, 20, 30):
        colour = LIMIT if abs(degrees) == 30 else (255, 255, 255)
        half = 30 if abs(degrees) != 30 else 45
        ends = ladder_point(degrees, -half), ladder_point(degrees, half)
        pygame.draw.line(surface, colour, *ends, 2)
    # Mask the square's corners into a round dial.
    pygame.draw.circle(surface, BACKGROUND, centre, int(radius * 1.5), int(radius * 0.5) + 1)
    surface.set_clip(None)
    pygame.draw.circle(surface, INK, centre, radius, 2)
    wings = (255, 200, 0)
    pygame.draw.line(surface, wings, (cx - 60, cy), (cx - 18, cy), 5)
    pygame.draw.line(surface, wings, (cx + 18, cy), (cx + 60, cy), 5)
    pygame.draw.circle(surface, wings, centre, 5)


def _heading_strip(pygame, surface, text, corner, width, heading):
    """A heading tape from -45° to 45°: ticks every 10°, the 30° rotation limit in red,
    a pointer at the heading (pinned to the end beyond 45°)."""
    left, top = corner
    scale = width / 90.0
    middle = left + width / 2
    pygame.draw.line(surface, INK, (left, top + 12), (left + width, top + 12), 1)
    for degrees in range(-40, 50, 10):
        x = middle + degrees * scale
        pygame.draw.line(surface, INK, (x, top + 6), (x, top + 12), 1)
    for degrees in (-30, 30):
        x = middle + degrees * scale
        pygame.draw.line(surface, LIMIT, (x, top + 2), (x, top + 14), 3)
    for degrees in (-30, 0, 30):
        text(f"{degrees:+d}°" if degrees else "0°", (middle + degrees * scale, top - 14),
             colour=LIMIT if degrees else INK, centre=True)
    x = middle + min(max(heading, -45.0), 45.0) * scale
    pygame.draw.polygon(surface, HELICOPTER, [(x, top + 12), (x - 6, top + 24), (x + 6, top + 24)])


