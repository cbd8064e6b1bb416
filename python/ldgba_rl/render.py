"""RGB frames of an environment's MDP for ``render_mode="rgb_array"`` (and so for
``gymnasium.wrappers.RecordVideo``): the map with its labels, the robot, and the states where
a move violated the task.

Grid MDPs (state names ``r{row}c{col}[h{heading}]``) are drawn as their cells, the office as
in the paper, and every other MDP as a region graph on a circle (edges from ``go_<region>``
actions). Needs matplotlib; the static map is drawn once and each frame only moves the robot,
the violation marks and the caption.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ldgba_rl._ldgba import MDP
from ldgba_rl.plot import (
    OFFICE_LAYOUT,
    _ap_probabilities,
    _colours,
    _figure,
    grid_cells,
    region_edges,
)

__all__ = ["MapRenderer"]

GRID_SIZE = (512, 512)
"""Pixel size (width, height) of a grid frame; multiples of 16, as video encoders want."""
REGION_SIZE = (768, 432)
"""Pixel size (width, height) of a region-graph frame."""
_DPI = 64


class MapRenderer:
    """Draws frames of `mdp`: :meth:`frame` returns an ``(height, width, 3)`` uint8 array."""

    def __init__(self, mdp: MDP) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        self.mdp = mdp
        cells = grid_cells(mdp)
        size = GRID_SIZE if cells is not None else REGION_SIZE
        self._fig = _figure(figsize=(size[0] / _DPI, size[1] / _DPI), dpi=_DPI)
        self._canvas = FigureCanvasAgg(self._fig)
        ax = self._fig.add_axes((0.02, 0.02, 0.96, 0.84))
        colours = _colours(mdp.aps)
        if cells is not None:
            self._pos = _draw_grid(ax, mdp, cells, colours)
        else:
            self._pos = _draw_regions(ax, mdp, colours)
        (self._robot,) = ax.plot([], [], "o", ms=14, mfc="tab:blue", mec="black", zorder=6)
        self._marks = ax.scatter(
            np.empty(0), np.empty(0), marker="x", s=120, c="red", linewidths=2.5, zorder=5
        )
        handles: list[Any] = [
            Line2D([], [], marker="o", ls="", ms=9, mfc="tab:blue", mec="black", label="robot"),
            Line2D([], [], marker="o", ls="", ms=9, mfc="red", mec="black",
                   label="robot, last move violated"),
            Line2D([], [], marker="x", ls="", ms=9, c="red", mew=2.5, label="violation"),
        ]
        aps = [a for a in mdp.aps if a in colours][:12]
        handles += [Patch(color=colours[a], alpha=0.7, label=a) for a in aps]
        self._fig.legend(handles=handles, loc="upper right", fontsize=8, frameon=False,
                         ncols=1 + len(handles) // 4)
        self._caption = self._fig.text(0.02, 0.985, "", ha="left", va="top", fontsize=10)

    def frame(
        self,
        state: int,
        label: Sequence[str],
        *,
        step: int,
        cost: float,
        total_cost: float,
        violations: Sequence[int],
        automaton: str = "",
    ) -> np.ndarray:
        """The frame with the robot in MDP state `state` seeing `label`, a red cross on every
        state in `violations` and, when `cost` (the last move's violation cost) is positive,
        a red robot; the caption gives the step, the label, `automaton` and the costs."""
        x, y = self._pos[state]
        self._robot.set_data([x], [y])
        self._robot.set_markerfacecolor("red" if cost > 0 else "tab:blue")
        pts = np.array([self._pos[v] for v in violations], dtype=np.float64).reshape(-1, 2)
        self._marks.set_offsets(pts)
        name = self.mdp.state_names[state]
        seen = "{" + ", ".join(label) + "}"
        self._caption.set_text(
            f"step {step}   state {name}   label {seen}   {automaton}\n"
            f"move cost {cost:g}   total violation cost {total_cost:g}"
        )
        self._canvas.draw()
        rgba = np.asarray(self._canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[..., :3])


def _draw_grid(
    ax: Any, mdp: MDP, cells: list[tuple[int, int]], colours: dict[str, Any]
) -> list[tuple[float, float]]:
    from matplotlib.patches import Rectangle

    rows = max(r for r, _ in cells) + 1
    cols = max(c for _, c in cells) + 1
    first: dict[tuple[int, int], int] = {}
    for s, cell in enumerate(cells):
        first.setdefault(cell, s)
    small = rows * cols <= 100
    for (r, c), s in first.items():
        probs = _ap_probabilities(mdp, s)
        if probs:
            ap = max(probs, key=lambda a: (a == "obs", probs[a]))
            ax.add_patch(Rectangle((c, r), 1, 1, color=colours[ap], alpha=0.25 + 0.6 * probs[ap]))
            if small:
                text = "\n".join(
                    a + ("" if p >= 1 else f" {p:.2g}") for a, p in sorted(probs.items())
                )
                ax.text(c + 0.06, r + 0.06, text, ha="left", va="top", fontsize=9)
    for (r, c) in {(r, c) for r in range(rows) for c in range(cols)} - set(first):
        ax.add_patch(Rectangle((c, r), 1, 1, color="0.35"))
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(cols + 1), [])
    ax.set_yticks(np.arange(rows + 1), [])
    if small:
        ax.grid(color="0.8", lw=0.5)
    return [(c + 0.5, r + 0.5) for r, c in cells]


def _draw_regions(ax: Any, mdp: MDP, colours: dict[str, Any]) -> list[tuple[float, float]]:
    names = mdp.state_names
    if all(n in OFFICE_LAYOUT for n in names):
        pos = [OFFICE_LAYOUT[n] for n in names]
    else:
        k = max(1, len(names))
        pos = [(math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)) for i in range(k)]
    for a, b in region_edges(mdp):
        (x1, y1), (x2, y2) = pos[a], pos[b]
        ax.plot([x1, x2], [y1, y2], color="0.6", lw=2, zorder=1)
    big = len(names) > 40
    for i, name in enumerate(names):
        probs = _ap_probabilities(mdp, i)
        main = max(probs, key=lambda a: (a == "obs", probs[a])) if probs else None
        colour = colours[main] if main is not None else "white"
        x, y = pos[i]
        ax.scatter([x], [y], s=80 if big else 1300, color=colour, alpha=0.45,
                   edgecolors="black", zorder=2)
        if not big:
            aps = ",".join(sorted(probs))
            # Below the node, so that the robot and the violation marks do not hide it.
            ax.text(x, y - 0.32, f"{name}: {aps}" if aps else name, ha="center", va="top",
                    fontsize=8, zorder=7)
    ax.set_aspect("equal")
    ax.margins(0.12)
    ax.axis("off")
    return [(float(x), float(y)) for x, y in pos]
