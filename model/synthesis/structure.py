"""What refinement must not undo in a candidate's drawing (issue "outlines a type designer
keeps", item 2): its smooth nodes, and the extrema among them.

An on-curve point where two segments meet is *smooth* when its two tangents point the same
way within ``Settings.smooth_deg`` in the candidate as it enters refinement — curve to curve (both
handles on one line through the node) or curve to line (the handle on the line's extension).
A smooth curve-to-curve node whose tangent lies within ``Settings.axis_deg`` of the horizontal or the
vertical is an *extremum* (where a designer puts a point, so the curve's bounds sit on it).
Corners are left free: they stay corners by themselves.

``Structure.of`` finds these nodes in a ``Parametrised`` outline (``model.synthesis.refine``),
and ``project`` moves the handles back onto them after each optimiser step — the handles keep
their lengths and turn to the nodes' common tangent (the mean of the two directions, snapped to
its axis at an extremum; a line's direction where a curve meets a line). Projected gradient
descent: the image loss moves the points, the projection keeps the drawing's structure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from model.synthesis.settings import DEFAULTS

_SMOOTH_DEG = DEFAULTS.smooth_deg  # tangents this close are one smooth node (integer font units bend ~0.5°)
_AXIS_DEG = DEFAULTS.axis_deg  # a smooth node's tangent this close to an axis is an extremum
_TINY = 1e-9


def angle(u, v) -> float:
    """Degrees between two direction vectors (180 where one has no length)."""
    nu, nv = math.hypot(*u), math.hypot(*v)
    if nu < _TINY or nv < _TINY:
        return 180.0
    c = (u[0] * v[0] + u[1] * v[1]) / (nu * nv)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def tangent(t_in, t_out) -> np.ndarray:
    """A node's common tangent: the sum of its two unit tangents."""
    return t_in / max(np.linalg.norm(t_in), _TINY) + t_out / max(np.linalg.norm(t_out), _TINY)


def off_axis(t, axis: int) -> float:
    """Degrees between a tangent and the horizontal (``axis`` 1) or the vertical (2)."""
    a = math.degrees(math.atan2(abs(t[1]), abs(t[0])))
    return a if axis == 1 else 90.0 - a


def _axis(t) -> int:
    """0: no axis, 1: horizontal, 2: vertical, for a tangent within _AXIS_DEG of one."""
    return 1 if off_axis(t, 1) <= _AXIS_DEG else 2 if off_axis(t, 2) <= _AXIS_DEG else 0


@dataclass
class Structure:
    """Point indices of one outline's smooth nodes: ``curves`` (node, handle in, handle out,
    axis) and ``lines`` (node, handle, the line's other end)."""

    curves: np.ndarray  # (N, 4) int64
    lines: np.ndarray  # (M, 3) int64

    @classmethod
    def of(cls, par) -> "Structure":
        pts, segs = par.points, par.segs
        curves, lines = [], []
        for ci in np.unique(par.contour_of_seg):
            rows = segs[par.contour_of_seg == ci]
            n = len(rows)
            for k in range(n):
                a, b = rows[k], rows[(k + 1) % n]  # a ends where b starts: the node
                p = int(a[3])
                if a[1] >= 0 and b[1] >= 0:  # curve → curve
                    t_in, t_out = pts[p] - pts[a[2]], pts[b[1]] - pts[p]
                    if angle(t_in, t_out) <= _SMOOTH_DEG:
                        curves.append((p, int(a[2]), int(b[1]), _axis(tangent(t_in, t_out))))
                elif a[1] >= 0:  # curve → line: the curve's last handle before the line
                    if angle(pts[p] - pts[a[2]], pts[b[3]] - pts[p]) <= _SMOOTH_DEG:
                        lines.append((p, int(a[2]), int(b[3])))
                elif b[1] >= 0:  # line → curve: the curve's first handle after the line
                    if angle(pts[p] - pts[a[0]], pts[b[1]] - pts[p]) <= _SMOOTH_DEG:
                        lines.append((p, int(b[1]), int(a[0])))
        return cls(np.asarray(curves, np.int64).reshape(-1, 4), np.asarray(lines, np.int64).reshape(-1, 3))

    @property
    def size(self) -> int:
        return len(self.curves) + len(self.lines)


class Projection:
    """The smooth nodes of a batch of outlines as flat indices into its (B × P, 2) points."""

    def __init__(self, structures: list, per_outline: int):
        cur = [s.curves + np.array([b * per_outline] * 3 + [0]) for b, s in enumerate(structures)]
        lin = [s.lines + b * per_outline for b, s in enumerate(structures)]
        c = torch.from_numpy(np.concatenate(cur) if cur else np.zeros((0, 4), np.int64))
        m = torch.from_numpy(np.concatenate(lin) if lin else np.zeros((0, 3), np.int64))
        self.node, self.h_in, self.h_out, self.axis = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
        self.l_node, self.l_handle, self.l_far = m[:, 0], m[:, 1], m[:, 2]

    @torch.no_grad()
    def __call__(self, points: torch.Tensor) -> None:
        """Put every smooth node's handles back on its tangent, in place (``points``: (B, P, 2))."""
        flat = points.view(-1, 2)
        if len(self.node):
            p = flat[self.node]
            v_in, v_out = p - flat[self.h_in], flat[self.h_out] - p
            l_in, l_out = v_in.norm(dim=1, keepdim=True), v_out.norm(dim=1, keepdim=True)
            d = v_in / l_in.clamp_min(_TINY) + v_out / l_out.clamp_min(_TINY)
            horizontal, vertical = (self.axis == 1)[:, None], (self.axis == 2)[:, None]
            d = torch.where(horizontal, torch.stack([d[:, 0].sign(), torch.zeros_like(d[:, 0])], 1), d)
            d = torch.where(vertical, torch.stack([torch.zeros_like(d[:, 1]), d[:, 1].sign()], 1), d)
            n = d.norm(dim=1, keepdim=True)
            ok = (n > 1e-6) & (l_in > _TINY) & (l_out > _TINY)  # a node folded back on itself: leave it
            d = d / n.clamp_min(_TINY)
            flat[self.h_in] = torch.where(ok, p - l_in * d, flat[self.h_in])
            flat[self.h_out] = torch.where(ok, p + l_out * d, flat[self.h_out])
        if len(self.l_node):
            p = flat[self.l_node]
            line = flat[self.l_far] - p
            n = line.norm(dim=1, keepdim=True)
            length = (flat[self.l_handle] - p).norm(dim=1, keepdim=True)
            ok = n > _TINY
            flat[self.l_handle] = torch.where(ok, p - length * line / n.clamp_min(_TINY), flat[self.l_handle])
