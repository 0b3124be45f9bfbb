"""The walker as a stick figure, drawn with pygame the way Gymnasium's classic-control
environments draw (an off-screen surface for "rgb_array", a window for "human").

Two legs in two colours (a leg keeps its colour when it changes from swing to support), knees,
the hip, the foot arcs, the ground (stepped where contact heights differ), the hip's trail and
the current speed. The camera follows the hip: the hip stays at a fixed column
(``hip_column`` of the width) and the ground below it at a fixed row (``ground_row``).
"""

from __future__ import annotations

import math
import os
from collections import deque
from typing import Optional, Sequence

import numpy as np

from .dynamics import (N_POINTS, PT_HIP, PT_SUP_ARC, PT_SUP_KNEE, PT_SUP_TIP, PT_SW_ARC,
                       PT_SW_KNEE, PT_SW_TIP, points)
from ._extras import require
from .params import P_R, P_SLOPE

BACKGROUND = (255, 255, 255)
GROUND = (85, 87, 83)
LEGS = ((52, 101, 164), (245, 121, 0))
"""Colours of the two legs (blue, orange)."""
JOINT = (46, 52, 54)
HIP = (204, 0, 0)
TRAIL = (115, 210, 22)
TEXT = (0, 0, 0)

LIMB_WIDTH = 8      # px
KNEE_RADIUS = 5     # px
HIP_RADIUS = 8      # px
TRAIL_LENGTH = 3000  # hip positions kept


class WalkerRenderer:
    """Draws frames of the walker; one per environment.

    render_mode: "rgb_array" (frames returned as (height, width, 3) uint8 arrays) or "human"
    (a pygame window, paced at fps). scale: pixels per metre (default: the leg spans 60% of the
    height).
    """

    def __init__(self, render_mode: str, leg_length: float, width: int = 600,
                 height: int = 400, fps: float = 50.0, scale: Optional[float] = None,
                 hip_column: float = 0.4, ground_row: float = 0.85):
        self.render_mode = render_mode
        self.width, self.height, self.fps = int(width), int(height), float(fps)
        self.scale = float(scale) if scale is not None else 0.6 * self.height / leg_length
        self.hip_col = hip_column * self.width
        self.ground_row = ground_row * self.height
        self.trail: deque = deque(maxlen=TRAIL_LENGTH)
        self._pts = np.zeros((N_POINTS, 2))
        self._cam = (0.0, 0.0)
        self.screen = None
        self.surf = None
        self.clock = None
        self.font = None

    # Geometry ---------------------------------------------------------------------------
    def world_points(self, p: np.ndarray, q: Sequence[float], bs: float, bt: float,
                     off_d: float, off_n: float) -> np.ndarray:
        """The landmark points (dynamics.PT_* rows) in world coordinates [m] (x forward,
        y up), for the step frame at off_d along the ground and off_n along its normal."""
        points(np.asarray(q, dtype=np.float64), p, bs, bt, self._pts)
        s = p[P_SLOPE]
        d = np.array([math.cos(s), -math.sin(s)])
        n = np.array([math.sin(s), math.cos(s)])
        return self._pts + off_d * d + off_n * n

    def set_camera(self, hip_xy: Sequence[float], ground_y: float) -> None:
        """Put the hip's x at hip_column and ground_y (world height of the ground under the
        hip) at ground_row."""
        self._cam = (float(hip_xy[0]), float(ground_y))

    def to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """(column, row) of the world point (x, y) [m] with the current camera."""
        return (int(round(self.hip_col + (x - self._cam[0]) * self.scale)),
                int(round(self.ground_row - (y - self._cam[1]) * self.scale)))

    # Drawing ----------------------------------------------------------------------------
    def reset(self) -> None:
        self.trail.clear()

    def frame(self, p: np.ndarray, q: Sequence[float], bs: float, bt: float, off_d: float,
              off_n: float, support_leg: int = 0, speed: Optional[float] = None,
              sim_time: Optional[float] = None,
              terrain: Optional[tuple[Sequence[float], Sequence[float]]] = None
              ) -> Optional[np.ndarray]:
        """Draw one frame. support_leg (0 or 1) picks the support leg's colour; terrain: edges
        (positions along the ground where a new height starts [m]) and heights ([m], one more
        than edges: the first holds before the first edge); None is the nominal ground."""
        pg, gfx = self._pygame()
        w = self.world_points(p, q, bs, bt, off_d, off_n)
        s = p[P_SLOPE]
        cs, sn = math.cos(s), math.sin(s)
        hip = w[PT_HIP]
        # Ground below the hip: on the support ground line, through off_n * n along d.
        u_hip = (hip[0] - off_n * sn) / cs
        self.set_camera(hip, off_n * cs - u_hip * sn)
        self.trail.append((float(hip[0]), float(hip[1])))

        surf = self.surf
        surf.fill(BACKGROUND)
        self._draw_ground(pg, surf, s, u_hip, terrain, off_n)
        if len(self.trail) > 1:
            pg.draw.lines(surf, TRAIL, False, [self.to_pixel(x, y) for x, y in self.trail], 2)
        sup, sw = LEGS[support_leg % 2], LEGS[(support_leg + 1) % 2]
        R = p[P_R]
        # Swing leg behind the support leg.
        for a, b in ((PT_HIP, PT_SW_KNEE), (PT_SW_KNEE, PT_SW_TIP)):
            self._limb(gfx, surf, w[a], w[b], sw)
        self._foot(pg, surf, w[PT_SW_ARC], w[PT_SW_TIP], R, sw)
        for a, b in ((PT_SUP_TIP, PT_SUP_KNEE), (PT_SUP_KNEE, PT_HIP)):
            self._limb(gfx, surf, w[a], w[b], sup)
        self._foot(pg, surf, w[PT_SUP_ARC], w[PT_SUP_TIP], R, sup)
        for pt in (PT_SW_KNEE, PT_SUP_KNEE):
            self._disc(gfx, surf, w[pt], KNEE_RADIUS, JOINT)
        self._disc(gfx, surf, hip, HIP_RADIUS, HIP)
        text = []
        if speed is not None:
            text.append(f"speed {speed:.3f} m/s")
        if sim_time is not None:
            text.append(f"t {sim_time:6.2f} s")
        if text:
            surf.blit(self.font.render("   ".join(text), True, TEXT), (10, 10))

        if self.render_mode == "human":
            self.screen.blit(surf, (0, 0))
            pg.event.pump()
            self.clock.tick(self.fps)
            pg.display.flip()
            return None
        return np.transpose(np.array(pg.surfarray.pixels3d(surf)), axes=(1, 0, 2))

    def _draw_ground(self, pg, surf, s, u_hip, terrain, off_n) -> None:
        cs, sn = math.cos(s), math.sin(s)
        half = 1.5 * self.width / self.scale  # visible span along the ground, with margin
        u0, u1 = u_hip - half, u_hip + half
        if terrain is None:
            edges, heights = [], [0.0]
        else:
            edges, heights = list(terrain[0]), list(terrain[1])

        def world(u, h):
            return self.to_pixel(u * cs + h * sn, -u * sn + h * cs)

        bounds = [u0] + [e for e in edges] + [u1]
        prev = None
        for i, h in enumerate(heights):
            a, b = max(bounds[i], u0), min(bounds[i + 1], u1)
            if a >= b:
                continue
            pa, pb = world(a, h), world(b, h)
            if prev is not None:
                pg.draw.line(surf, GROUND, prev, pa, 3)
            pg.draw.line(surf, GROUND, pa, pb, 3)
            prev = pb
            # Hatching every 0.1 m so that the ground visibly moves under the walker.
            for j in range(math.ceil(a / 0.1), math.floor(b / 0.1) + 1):
                x0, y0 = world(j * 0.1, h)
                pg.draw.line(surf, GROUND, (x0, y0), (x0 - 8, y0 + 10), 1)

    def _limb(self, gfx, surf, a, b, colour) -> None:
        (x0, y0), (x1, y1) = self.to_pixel(*a), self.to_pixel(*b)
        dx, dy = x1 - x0, y1 - y0
        L = math.hypot(dx, dy)
        if L < 1e-9:
            return
        nx, ny = -dy / L * LIMB_WIDTH / 2, dx / L * LIMB_WIDTH / 2
        poly = [(x0 + nx, y0 + ny), (x1 + nx, y1 + ny), (x1 - nx, y1 - ny), (x0 - nx, y0 - ny)]
        poly = [(int(round(x)), int(round(y))) for x, y in poly]
        gfx.filled_polygon(surf, poly, colour)
        gfx.aapolygon(surf, poly, colour)

    def _foot(self, pg, surf, centre, tip, R, colour) -> None:
        if R <= 0.0:
            self._disc(self._pygame()[1], surf, tip, 3, colour)
            return
        # The arc is rigid on the shank: draw +-40 deg of it around the shank's tip.
        phi = math.atan2(tip[0] - centre[0], tip[1] - centre[1])
        pts = [self.to_pixel(centre[0] + R * math.sin(phi + a), centre[1] + R * math.cos(phi + a))
               for a in np.linspace(-0.7, 0.7, 15)]
        pg.draw.lines(surf, colour, False, pts, 4)

    def _disc(self, gfx, surf, c, r, colour) -> None:
        x, y = self.to_pixel(*c)
        gfx.aacircle(surf, x, y, r, colour)
        gfx.filled_circle(surf, x, y, r, colour)

    def _pygame(self):
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        pygame = require("pygame", "render", "rendering")
        from pygame import gfxdraw

        if self.surf is None:
            # Only the display and fonts: pygame.init() would also open the audio device.
            if self.render_mode == "human":
                pygame.display.init()
                pygame.display.set_caption("bentknee-gym")
                self.screen = pygame.display.set_mode((self.width, self.height))
            self.surf = pygame.Surface((self.width, self.height))
            self.clock = pygame.time.Clock()
            pygame.font.init()
            self.font = pygame.font.Font(None, max(14, self.height // 18))
        return pygame, gfxdraw

    def close(self) -> None:
        # Only the window is this renderer's own: other environments in the process may still
        # draw on pygame surfaces, so pygame itself stays initialised.
        if self.screen is not None:
            import pygame
            pygame.display.quit()
        self.screen = self.surf = self.clock = self.font = None
