"""PNG plots: grid maps with labels and a trajectory, region graphs, learning curves.

Needs matplotlib (a base dependency), imported only when a plot is drawn. The
figures are drawn on matplotlib's Agg canvas directly, without pyplot, so plotting neither
needs a display nor changes the backend of a session that uses pyplot itself.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ldgba_rl._ldgba import MDP, Policy
from ldgba_rl.report import rolling_mean

_GRID_NAME = re.compile(r"^r(\d+)c(\d+)(?:h(\d+))?$")

OFFICE_LAYOUT: dict[str, tuple[float, float]] = {
    "S1": (0, 0), "S4": (2, 0), "S7": (4, 0), "S8": (6, 0), "S12": (8, 0),
    "S0": (-0.7, 1.5), "S2": (0.7, 1.5), "S3": (1.3, -1.5), "S5": (2.7, -1.5),
    "Obs": (4, 1.5), "S9": (6, -1.5), "S10": (8, 1.5),
}
"""Positions of the office's regions (docs/reproduction.md case 4): the corridor in a row, rooms off it."""


def _figure(**kwargs: Any) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise ImportError(
            "plotting needs matplotlib, which is not installed: pip install matplotlib"
        ) from None
    return Figure(**kwargs)


def available() -> bool:
    """Whether matplotlib can be imported."""
    try:
        _figure()
    except ImportError:
        return False
    return True


def grid_cells(mdp: MDP) -> list[tuple[int, int]] | None:
    """(row, col) of every state of a grid MDP (names ``r{row}c{col}[h{heading}]``), or None
    if some state is not named that way."""
    cells = []
    for name in mdp.state_names:
        m = _GRID_NAME.match(name)
        if m is None:
            return None
        cells.append((int(m.group(1)), int(m.group(2))))
    return cells


def _ap_probabilities(mdp: MDP, state: int) -> dict[str, float]:
    """Probability that each AP holds in `state`."""
    out: dict[str, float] = {}
    for names, p in mdp.labels(state):
        for ap in names:
            out[ap] = out.get(ap, 0.0) + p
    return out


def _colours(aps: list[str]) -> dict[str, Any]:
    from matplotlib import colormaps

    palette = colormaps["tab10"]
    # Red (tab10 index 3) is kept for obstacles.
    order = [2, 4, 1, 9, 0, 5, 6, 8, 7]
    out: dict[str, Any] = {}
    others = [a for a in aps if a != "obs"]
    for i, ap in enumerate(others):
        out[ap] = palette(order[i % len(order)])
    out["obs"] = (0.85, 0.1, 0.1, 1.0)
    return out


def _short(p: float) -> str:
    return "" if p >= 1.0 else f" {p:.2g}"


def plot_grid(
    mdp: MDP,
    path: str | Path | None = None,
    rollout: Mapping[str, np.ndarray] | None = None,
    *,
    steps: int = 300,
    title: str | None = None,
) -> Any:
    """The grid with each cell's APs (shaded by probability) and the first `steps` steps of a
    rollout drawn through the cell centres, its violating steps (cost > 0) as red crosses;
    saved to `path` (PNG) unless None; returns the matplotlib figure."""
    cells = grid_cells(mdp)
    if cells is None:
        raise ValueError("not a grid MDP: its state names are not of the form r{row}c{col}")
    rows = max(r for r, _ in cells) + 1
    cols = max(c for _, c in cells) + 1
    # Cells of 0.6 inches up to a 10-inch map (a 40x40 grid: 0.25 inches), so the legend's
    # text keeps its size against the map; 2.5 inches more for the legend beside the grid.
    inch = min(0.6, 10.0 / max(rows, cols))
    fig = _figure(figsize=(max(4.0, cols * inch + 1) + 2.5, max(4.0, rows * inch + 1)),
                  layout="constrained")
    ax = fig.subplots()
    colours = _colours(mdp.aps)
    first: dict[tuple[int, int], int] = {}
    for s, cell in enumerate(cells):
        first.setdefault(cell, s)
    from matplotlib.patches import Rectangle

    small = rows * cols > 100
    for r in range(rows):
        for c in range(cols):
            state = first.get((r, c))
            if state is None:
                ax.add_patch(Rectangle((c, r), 1, 1, color="0.35"))
                continue
            probs = _ap_probabilities(mdp, state)
            if probs:
                ap = max(probs, key=lambda a: (a == "obs", probs[a]))
                ax.add_patch(Rectangle((c, r), 1, 1, color=colours[ap], alpha=0.25 + 0.6 * probs[ap]))
                if not small:
                    text = "\n".join(f"{a}{_short(p)}" for a, p in sorted(probs.items()))
                    # In a corner, so that the trajectory through the centre does not hide it.
                    ax.text(c + 0.06, r + 0.06, text, ha="left", va="top", fontsize=7, zorder=5)
    if rollout is not None and len(rollout["s"]) > 0:
        n = min(steps, len(rollout["s"]))
        idx = np.asarray(rollout["s"][:n], dtype=np.int64)
        pts = np.array([cells[i] for i in idx], dtype=np.float64)
        # A small shift per heading (unicycle states) separates passes through the same cell.
        jitter = np.linspace(-0.15, 0.15, n)
        ys, xs = pts[:, 0] + 0.5 + jitter * 0.3, pts[:, 1] + 0.5 + jitter * 0.3
        ax.plot(xs, ys, color="0.2", lw=1, alpha=0.6)
        ax.scatter(xs, ys, c=np.arange(n), cmap="viridis", s=10, zorder=3)
        ax.scatter([xs[0]], [ys[0]], marker="*", s=250, color="gold", edgecolors="black", zorder=4)
        bad = _violating(rollout, n)
        ax.scatter(xs[bad], ys[bad], marker="x", s=60, color="red", linewidths=2, zorder=6)
    violations = (len(bad), n) if rollout is not None and len(rollout["s"]) > 0 else None
    _legend(ax, colours, [a for a in mdp.aps if a in colours], rollout is not None, violations)
    ax.set_xlim(0, cols)
    ax.set_ylim(rows, 0)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(cols) + 0.5, [str(c) for c in range(cols)] if cols <= 25 else [])
    ax.set_yticks(np.arange(rows) + 0.5, [str(r) for r in range(rows)] if rows <= 25 else [])
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    shown = f"first {steps} steps, ★ = start, dark to light = early to late"
    ax.set_title(f"{title}\n({shown})" if title else shown, fontsize=10)
    return _save(fig, path)


def _violating(rollout: Mapping[str, np.ndarray], n: int) -> np.ndarray:
    """Indices of the first `n` steps whose move paid violation cost."""
    if "cost" not in rollout:
        return np.zeros(0, dtype=np.int64)
    return np.flatnonzero(np.asarray(rollout["cost"][:n]) > 0)


def _legend(ax: Any, colours: dict[str, Any], aps: list[str], trajectory: bool,
            violations: tuple[int, int] | None = None) -> None:
    """A legend beside the axes: the trajectory's marks (with a rollout; `violations` =
    (violating steps, steps drawn) goes into the mark's label) and the AP colours."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = []
    if trajectory:
        handles += [
            Line2D([], [], color="0.2", marker="o", ms=4, mfc="C2", label="trajectory"),
            Line2D([], [], ls="", marker="*", ms=12, mfc="gold", mec="black", label="start"),
            Line2D([], [], ls="", marker="x", ms=7, mew=2, c="red",
                   label="violating step (cost > 0)" + (
                       f"\n{violations[0]} of {violations[1]} steps" if violations else "")),
        ]
    handles += [Patch(color=colours[a], alpha=0.7, label=a) for a in aps[:16]]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
              borderaxespad=0.0)


def region_edges(mdp: MDP) -> list[tuple[int, int]]:
    """Undirected edges of a region graph, read from its ``go_<region>`` actions."""
    index = {n: i for i, n in enumerate(mdp.state_names)}
    edges = set()
    for s in range(mdp.num_states):
        for a in mdp.actions(s):
            if a.startswith("go_") and a[3:] in index:
                edges.add(tuple(sorted((s, index[a[3:]]))))
    return sorted(edges)  # type: ignore[arg-type]


def plot_regions(
    mdp: MDP,
    path: str | Path | None = None,
    rollout: Mapping[str, np.ndarray] | None = None,
    *,
    title: str | None = None,
) -> Any:
    """A region graph (the office laid out as in the paper, others on a circle) with each
    region's APs; with a rollout, edge widths show how often each was travelled, node labels
    how often each region was visited, and a red ring and ``✗n`` mark the regions where `n`
    moves violated the task. Saved to `path` unless None; returns the figure."""
    names = mdp.state_names
    if all(n in OFFICE_LAYOUT for n in names):
        pos = [OFFICE_LAYOUT[n] for n in names]
    else:
        k = max(1, len(names))
        pos = [(math.cos(2 * math.pi * i / k), math.sin(2 * math.pi * i / k)) for i in range(k)]
    fig = _figure(figsize=(11 if rollout is not None else 9, 4.5), layout="constrained")
    ax = fig.subplots()
    moves: Counter[tuple[int, int]] = Counter()
    visits: Counter[int] = Counter()
    bad: Counter[int] = Counter()
    if rollout is not None:
        s = [int(x) for x in rollout["s"]]
        visits.update(s)
        bad.update(s[i] for i in _violating(rollout, len(s)))
        moves.update(tuple(sorted(p)) for p in zip(s, s[1:]) if p[0] != p[1])  # type: ignore[misc]
    top = max(moves.values(), default=1)
    for a, b in region_edges(mdp):
        (x1, y1), (x2, y2) = pos[a], pos[b]
        width = 1 + 6 * moves.get((a, b), 0) / top
        ax.plot([x1, x2], [y1, y2], color="0.5", lw=width, zorder=1)
    colours = _colours(mdp.aps)
    for i, name in enumerate(names):
        probs = _ap_probabilities(mdp, i)
        colour = colours["obs"] if "obs" in probs else "white"
        x, y = pos[i]
        ring = {"edgecolors": "red", "linewidths": 3} if bad[i] else {"edgecolors": "black"}
        ax.scatter([x], [y], s=1400, color=colour, zorder=2, **ring)
        text = name + (f"\n{visits[i]}" if rollout is not None else "")
        text += f" ✗{bad[i]}" if bad[i] else ""
        ax.text(x, y, text, ha="center", va="center", fontsize=8, zorder=3)
    ax.set_aspect("equal")
    ax.margins(0.15)
    ax.axis("off")
    if rollout is not None:
        from matplotlib.lines import Line2D

        handles = [
            Line2D([], [], color="0.5", lw=4, label="edge width: moves along it"),
            Line2D([], [], ls="", marker="o", ms=12, mfc="white", mec="black",
                   label="region: name, visits"),
            Line2D([], [], ls="", marker="o", ms=12, mfc="white", mec="red", mew=3,
                   label="✗n: n violating moves there"),
            Line2D([], [], ls="", marker="o", ms=12, mfc=colours["obs"], mec="black",
                   label="obstacle (obs)"),
        ]
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    ax.set_title(title or ("region visits along the trajectory" if rollout is not None else "regions"))
    return _save(fig, path)


REGION_PLOT_LIMIT = 60
"""Largest generic (non-grid) MDP that :func:`plot_trajectory` draws whole, as a region graph;
beyond it the plot shows only the states the rollout visits (:func:`plot_visits`)."""

VISIT_CAP = 40
"""Most states :func:`plot_visits` shows (the most visited of the rollout's first steps)."""


def trajectory_kind(mdp: MDP) -> str:
    """What :func:`plot_trajectory` draws for `mdp`: ``"grid"``, ``"regions"`` (every state,
    up to :data:`REGION_PLOT_LIMIT`) or ``"visits"`` (the states a rollout visits)."""
    if mdp.num_states <= REGION_PLOT_LIMIT:
        return "grid" if grid_cells(mdp) is not None else "regions"
    # A large model's state names are read only when it might be a grid (first name).
    if _GRID_NAME.match(mdp.state_name(0)) and grid_cells(mdp) is not None:
        return "grid"
    return "visits"


def plot_visits(
    mdp: MDP,
    path: str | Path | None,
    rollout: Mapping[str, np.ndarray],
    *,
    steps: int = 300,
    cap: int = VISIT_CAP,
    title: str | None = None,
) -> Any:
    """The first `steps` steps of a rollout as a trace over the states it visits: one row per
    state (the `cap` most visited, in the order first reached; the others in one row
    "other"), one dot per step coloured by the step's APs, a red cross on each violating
    step (cost > 0). Touches only the visited states,
    so it costs the same on a model of any size."""
    n = min(steps, len(rollout["s"]))
    seq = [int(x) for x in rollout["s"][:n]]
    counts = Counter(seq)
    shown = {s for s, _ in counts.most_common(cap)}
    order: dict[int, int] = {}
    for s in seq:
        if s in shown and s not in order:
            order[s] = len(order)
    other = len(order)
    ys = np.array([order.get(s, other) for s in seq], dtype=np.float64)
    colours = _colours(mdp.aps)
    rows = [mdp.state_name(s) for s in order] + (["other"] if len(counts) > len(order) else [])
    rows = [r if len(r) <= 40 else r[:37] + "..." for r in rows]
    fontsize = 6 if len(rows) > 20 else 8
    height = max(3.0, 0.22 * (len(order) + 1) + 1.5)
    fig = _figure(figsize=(10, height))
    # Margins from the longest row name and the legend's width, not a layout engine: the
    # constrained layout measured every text and took half of this plot's time.
    left = min(0.45, (0.25 + max(map(len, rows), default=1) * fontsize * 0.55 / 72) / 10)
    fig.subplots_adjust(left=left, right=0.78, bottom=0.5 / height + 0.05, top=1 - 0.75 / height)
    ax = fig.subplots()
    ax.plot(np.arange(n), ys, color="0.6", lw=0.8, zorder=1)
    point_colours = []
    for s in seq:
        probs = _ap_probabilities(mdp, s)
        aps = [a for a in probs if a != "init"]
        point_colours.append(colours[max(aps, key=lambda a: probs[a])] if aps else (0.3, 0.3, 0.3, 1))
    ax.scatter(np.arange(n), ys, c=point_colours, s=14, zorder=2)
    bad = _violating(rollout, n)
    ax.scatter(bad, ys[bad], marker="x", s=40, color="red", linewidths=1.5, zorder=3)
    ax.set_yticks(np.arange(len(rows)), rows, fontsize=fontsize)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlabel("step")
    ax.grid(alpha=0.3)
    from matplotlib.lines import Line2D

    used = sorted({a for s in set(seq) for a in _ap_probabilities(mdp, s)}
                  & set(colours) - {"init"})
    handles = [Line2D([], [], ls="", marker="o", color=colours[a], label=a) for a in used]
    handles.append(Line2D([], [], ls="", marker="x", ms=6, mew=1.5, c="red",
                          label=f"violating step (cost > 0)\n{len(bad)} of {n} steps"))
    ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    what = (f"first {n} steps over {len(counts)} of {mdp.num_states} states"
            f"{f', the {len(order)} most visited shown' if len(counts) > len(order) else ''}")
    ax.set_title(f"{title}\n({what})" if title else what, fontsize=10)
    return _save(fig, path)


def plot_trajectory(
    policy: Policy, rollout: Mapping[str, np.ndarray], path: str | Path | None = None,
    *, mdp: MDP | None = None, **kwargs: Any,
) -> Any:
    """The rollout on its MDP, as :func:`trajectory_kind` says: :func:`plot_grid` for grids,
    :func:`plot_regions` for small generic models, :func:`plot_visits` for the others; saved
    to `path` unless None; returns the figure. `mdp` is the policy's MDP if the caller has
    it already (``policy.product.mdp`` copies the model, seconds at 10⁶ states)."""
    mdp = policy.product.mdp if mdp is None else mdp
    kind = trajectory_kind(mdp)
    if kind == "grid":
        return plot_grid(mdp, path, rollout, **kwargs)
    if kind == "visits":
        return plot_visits(mdp, path, rollout, **kwargs)
    kwargs.pop("steps", None)
    return plot_regions(mdp, path, rollout, **kwargs)


CURVE_POINTS = 4000
"""Most points per line of :func:`plot_learning_curves` (the rolling mean is of every episode)."""


def plot_learning_curves(
    stats: Mapping[str, np.ndarray],
    path: str | Path | None = None,
    *,
    window: int | None = None,
    title: str | None = None,
    exact_curve: Mapping[str, np.ndarray] | None = None,
    optimal_value: float | None = None,
    max_p_phi: float | None = None,
) -> Any:
    """Per-episode return, earning (accepting) moves, violation cost and completed rounds,
    each with its rolling mean over `window` episodes (default: 1 % of the run); runs of more
    than :data:`CURVE_POINTS` episodes are drawn at every k-th episode. With `exact_curve`
    (``TrainResult.exact_curve``) a first row shows the greedy policy's exact Pr(task) and
    value at its points against `max_p_phi` and `optimal_value` (:func:`plot_exact_curve`).
    Saved to `path` unless None; returns the figure."""
    n = len(stats["return"])
    window = window or max(1, n // 100)
    rows = 3 if exact_curve is not None else 2
    # Fixed margins, not the constrained layout (which measured every tick label, half of
    # the figure's time); the panels' titles and labels are short.
    fig = _figure(figsize=(10, 3 * rows))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.45 / (3 * rows) + 0.04,
                        top=1 - 0.6 / (3 * rows), hspace=0.35, wspace=0.18)
    grid = fig.subplots(rows, 2, sharex=True)
    if exact_curve is not None:
        plot_exact_curve(exact_curve, optimal_value=optimal_value, max_p_phi=max_p_phi,
                         axes=grid[0])
    axes = grid[-2:].ravel()
    panels = [("return", "return of the exploring agent"),
              ("accepting", "accepting rewards (earning moves)"),
              ("violation", "violation cost"), ("rounds", "rounds completed")]
    # Every `stride`-th episode: a line of more points than pixels shows nothing more.
    stride = max(1, math.ceil(n / CURVE_POINTS))
    episodes = np.arange(1, n + 1)[::stride]
    for ax, (key, label) in zip(axes, panels):
        values = np.asarray(stats[key], dtype=np.float64)
        ax.plot(episodes, values[::stride], color="0.75", lw=0.5, label="per episode")
        ax.plot(episodes, rolling_mean(values, window)[::stride], color="C0", lw=1.5,
                label=f"rolling mean ({window} episodes)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    for ax in axes[2:]:
        ax.set_xlabel("episode")
    fig.suptitle(title or "learning curves")
    return _save(fig, path)


def plot_exact_curve(
    curve: Mapping[str, np.ndarray],
    path: str | Path | None = None,
    *,
    optimal_value: float | None = None,
    max_p_phi: float | None = None,
    axes: Any = None,
    title: str | None = None,
) -> Any:
    """Two panels over the episodes of `curve` (``TrainResult.exact_curve``): the greedy
    policy's exact Pr(task) with `max_p_phi` (the best any policy achieves) and its exact
    value of the training objective with `optimal_value`. Draws into `axes` (two matplotlib
    axes) if given, else a new figure saved to `path` unless None; returns the figure."""
    fig = None
    if axes is None:
        fig = _figure(figsize=(10, 3.2), layout="constrained")
        axes = fig.subplots(1, 2, sharex=True)
        fig.suptitle(title or "greedy policy, evaluated exactly")
    episodes = np.asarray(curve["episode"])
    panels = [("p_exact", "greedy policy: exact Pr(task)", max_p_phi, "max Pr(φ), any policy"),
              ("value", "greedy policy: exact value (training objective)", optimal_value,
               "optimal value")]
    for ax, (key, label, best, best_label) in zip(axes, panels):
        ax.plot(episodes, np.asarray(curve[key]), color="C2", marker="o", ms=4, lw=1.5,
                label=f"greedy policy ({len(episodes)} points)")
        if best is not None:
            ax.axhline(best, color="C3", ls="--", lw=1, label=best_label)
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[0].set_ylim(-0.03, 1.03)
    if fig is None:
        return axes[0].get_figure()
    for ax in axes:
        ax.set_xlabel("episode")
    return _save(fig, path)


def _save(fig: Any, path: str | Path | None) -> Any:
    """Write `fig` to `path` (atomically) unless None; returns the figure."""
    from ldgba_rl import _files

    if path is not None:
        _files.write_figure(fig, path, dpi=100)
    return fig
