"""A picture of a Drake diagram without Graphviz (this machine has no ``dot``).

``draw_diagram`` reads the diagram's own connection map, the same connections
``Diagram.GetGraphvizString()`` lists, and draws its systems in columns by data flow from a
root system (the plant): every system stands one column right of the furthest system that
feeds it. Connections into an earlier column (the feedback to the plant) run below the
boxes. Each arrow is labelled with its ports, ``output → input`` (one name when both are
the same).
"""

import os
from collections.abc import Collection, Sequence
from pathlib import Path
from typing import Any

#: A connection: (source, output port, destination, input port) names.
Edge = tuple[str, str, str, str]


def connections(diagram: Any,
                hidden_types: Collection[str] = ("VectorLogSink",)) -> tuple[list[Edge], int]:
    """The diagram's connections as (source, output port, destination, input port)
    names, sorted, leaving out systems whose type is in ``hidden_types``; and how many
    systems were left out."""
    hidden = {id(s) for s in diagram.GetSystems() if type(s).__name__ in hidden_types}
    edges = []
    for (destination, input_index), (source, output_index) in diagram.connection_map().items():
        if id(destination) in hidden or id(source) in hidden:
            continue
        edges.append((source.get_name(), source.get_output_port(output_index).get_name(),
                      destination.get_name(), destination.get_input_port(input_index).get_name()))
    return sorted(edges), len(hidden)


def columns(names: Sequence[str], edges: Sequence[Edge],
            root: str) -> tuple[dict[str, int], set[int]]:
    """Each system's column: a depth-first walk from ``root`` marks the feedback
    connections (into a system still on the walk's path); over the others, a system's
    column is one more than its furthest source's. Returns (columns dict, feedback set of
    edge indices)."""
    successors: dict[str, list[tuple[str, int]]] = {name: [] for name in names}
    for index, (source, _, destination, _) in enumerate(edges):
        successors[source].append((destination, index))
    feedback: set[int] = set()
    state: dict[str, str] = {}

    def walk(name: str) -> None:
        state[name] = "open"
        for destination, index in successors[name]:
            if state.get(destination) == "open":
                feedback.add(index)
            elif destination not in state:
                walk(destination)
        state[name] = "done"

    for name in [root] + sorted(names):
        if name not in state:
            walk(name)
    column = {name: 0 for name in names}
    for _ in names:                         # longest path: at most len(names) sweeps
        for index, (source, _, destination, _) in enumerate(edges):
            if index not in feedback:
                column[destination] = max(column[destination], column[source] + 1)
    return column, feedback


def draw_diagram(diagram: Any, path: str | os.PathLike[str], root: str = "plant",
                 title: str | None = None,
                 hidden_types: Collection[str] = ("VectorLogSink",)) -> Path:
    """Write a picture (SVG or PNG, by ``path``'s suffix) of ``diagram``'s systems and
    named connections; ``hidden_types`` (the loggers, by default) are left out and
    counted in the caption. Returns the path."""
    from matplotlib import rc_context
    from matplotlib.figure import Figure        # no pyplot: the caller's backend is kept
    from matplotlib.patches import FancyBboxPatch

    edges, hidden = connections(diagram, hidden_types)
    names = sorted({e[0] for e in edges} | {e[2] for e in edges})
    if root not in names:
        raise ValueError(f"the diagram has no connected system named {root!r}; "
                         f"its systems: {names}")
    column, feedback = columns(names, edges, root)
    types = {s.get_name(): type(s).__name__ for s in diagram.GetSystems()}
    # Rows within a column, in the order of the sources' rows (fewer crossings).
    row: dict[str, int] = {}
    for c in range(max(column.values()) + 1):
        members = [n for n in names if column[n] == c]
        def order(name: str) -> tuple[float, str]:
            rows = [row[e[0]] for i, e in enumerate(edges)
                    if e[2] == name and i not in feedback and e[0] in row]
            return (sum(rows) / len(rows) if rows else 0.0, name)
        for k, name in enumerate(sorted(members, key=order)):
            row[name] = k
    width, height, dx, dy = 2.8, 0.9, 4.8, 1.6
    centre = {n: (column[n] * dx, -row[n] * dy) for n in names}
    depth = max(row.values())
    figure = Figure(figsize=(2.0 + 3.0 * (max(column.values()) + 1), 4.0 + 1.25 * (depth + 1)))
    axes = figure.subplots()
    for name, (x, y) in centre.items():
        axes.add_patch(FancyBboxPatch((x - width / 2, y - height / 2), width, height,
                                      boxstyle="round,pad=0.05", facecolor="#e8eef6",
                                      edgecolor="#34495e", linewidth=1.2))
        axes.text(x, y + 0.12, name, ha="center", va="center", fontsize=9, weight="bold")
        axes.text(x, y - 0.2, types.get(name, ""), ha="center", va="center", fontsize=7,
                  color="#555555")
    bottom = -depth * dy - height / 2
    # One arrow per pair of systems, labelled with every connection between them.
    groups: dict[tuple[str, str, bool], list[str]] = {}
    for index, (source, output, destination, input_name) in enumerate(edges):
        label = output if output == input_name else f"{output} → {input_name}"
        groups.setdefault((source, destination, index in feedback), []).append(label)
    lanes = {"over": 0, "under": 0}
    for (source, destination, back), labels in sorted(groups.items()):
        text = "\n".join(labels)
        (x0, y0), (x1, y1) = centre[source], centre[destination]
        span = column[destination] - column[source]
        if back or span > 1:
            # Around the boxes: feedback below them (red), long jumps above them.
            side = "under" if back else "over"
            lane = lanes[side]
            lanes[side] += 1
            if back:
                level = bottom - 0.35 - 0.3 * lane
                y_start, y_end = y0 - height / 2, y1 - height / 2
                colour, x_end = "#c0392b", x1 + 0.3 + 0.2 * (lane % 4)
                xs, ys = [x0, x0, x_end], [y_start, level, level]
            else:
                level = height / 2 + 0.35 + 0.3 * lane
                y_end = y1 + height / 2
                colour, x_end = "#2c3e50", x1 - 0.9 + 0.2 * (lane % 4)
                if row[source] == 0:          # straight up from the box's top
                    x_start = x0 + 0.3 + 0.2 * (lane % 3)
                    xs, ys = [x_start, x_start, x_end], [y0 + height / 2, level, level]
                else:                         # out of its right side, up between columns
                    x_start = x0 + width / 2 + 0.25 + 0.15 * (lane % 3)
                    xs = [x0 + width / 2, x_start, x_start, x_end]
                    ys = [y0, y0, level, level]
            axes.plot(xs, ys, color=colour, linewidth=1.0)
            axes.annotate("", xy=(x_end, y_end), xytext=(x_end, level),
                          arrowprops=dict(arrowstyle="-|>", color=colour, linewidth=1.0,
                                          shrinkA=0, shrinkB=0))
            axes.text(0.5 * (xs[-2] + x_end), level + 0.04, text.replace("\n", ", "),
                      ha="center", va="bottom", fontsize=6.5, color=colour)
            continue
        start, end = (x0 + width / 2, y0), (x1 - width / 2, y1)
        axes.annotate("", xy=end, xytext=start,
                      arrowprops=dict(arrowstyle="-|>", color="#2c3e50", linewidth=0.9,
                                      shrinkA=0, shrinkB=2))
        axes.text(0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1]) + 0.05, text,
                  ha="center", va="bottom", fontsize=6, color="#2c3e50", linespacing=1.1)
    top = height / 2 + 0.35 + 0.3 * lanes["over"]
    bottom -= 0.3 * lanes["under"]
    caption = f"red: feedback into {root}'s column or before"
    if hidden:
        caption += f"; {hidden} loggers ({', '.join(hidden_types)}) not shown"
    axes.text(-width / 2, bottom - 0.45, caption, fontsize=7, color="#555555", va="top")
    if title:
        axes.set_title(title, fontsize=11)
    axes.set_xlim(-width / 2 - 0.3, max(column.values()) * dx + width / 2 + 0.3)
    axes.set_ylim(bottom - 0.8, top + 0.2)
    axes.set_aspect("equal")
    axes.axis("off")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # The same diagram gives the same file, byte for byte: no date, fixed element ids.
    metadata = {"Date": None} if path.suffix.lower() == ".svg" else {}
    with rc_context({"svg.hashsalt": "drake-grasp"}):
        figure.savefig(path, bbox_inches="tight", metadata=metadata)
    return path


def graphviz_text(diagram: Any) -> str:
    """``diagram.GetGraphvizString()`` with its connection lines sorted: Drake lists them
    in an order that changes from run to run, so the same diagram gives the same text."""
    lines = diagram.GetGraphvizString().splitlines()
    edges = sorted(line for line in lines if "->" in line)
    others = [line for line in lines if "->" not in line]
    closing = len(others) - 1 - others[::-1].index("}")
    return "\n".join(others[:closing] + edges + others[closing:]) + "\n"

