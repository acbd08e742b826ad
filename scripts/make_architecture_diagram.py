#!/usr/bin/python3
"""Draws the architecture into docs/architecture.svg and .png.

Deterministic (no dates in the files, fixed SVG ids); python3 and
matplotlib only:

    /usr/bin/python3 scripts/make_architecture_diagram.py [OUTPUT_DIR]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402

TOOL = "#dbe9f6"
DATA = "#fdf3d0"
NODE = "#dff0d8"
HW = "#f6dede"
CENTRAL = "#f4f4f4"
ROBOT = "#eef4fb"
MONO = "monospace"


def box(ax, x, y, w, h, title, lines=(), color=NODE, size=10.5):
    """Rounded box, (x, y) its lower left corner, a bold title, lines."""
    ax.add_patch(FancyBboxPatch(
        (x, y), w, h, boxstyle="round,pad=0.3,rounding_size=0.8",
        facecolor=color, edgecolor="#333333", linewidth=1.2))
    text = [title] + list(lines)
    step = 2.1
    top = y + h / 2 + step * (len(text) - 1) / 2
    for i, line in enumerate(text):
        first = i == 0
        ax.text(x + w / 2, top - i * step, line, ha="center", va="center",
                fontsize=size if first else size - 2,
                fontweight="bold" if first else "normal",
                family=MONO if first and title[0] == "/" else "sans-serif")


def region(ax, x, y, w, h, label, color):
    """A dashed background region (a machine) with its label."""
    ax.add_patch(FancyBboxPatch(
        (x, y), w, h, boxstyle="round,pad=0.2,rounding_size=1.5",
        facecolor=color, edgecolor="#888888", linewidth=1.0,
        linestyle="--"))
    ax.text(x + 1.2, y + h - 1.6, label, ha="left", va="center",
            fontsize=9.5, style="italic", color="#444444")


def arrow(ax, start, end, label="", offset=(0.0, 0.0), dashed=False):
    """An arrow from start to end, its label at the midpoint + offset."""
    ax.add_patch(FancyArrowPatch(
        start, end, arrowstyle="-|>", mutation_scale=14, linewidth=1.3,
        color="#333333", linestyle="--" if dashed else "-",
        shrinkA=2, shrinkB=2))
    if label:
        mx = (start[0] + end[0]) / 2 + offset[0]
        my = (start[1] + end[1]) / 2 + offset[1]
        ax.text(mx, my, label, ha="center", va="center", fontsize=8.5,
                family=MONO,
                bbox=dict(boxstyle="round,pad=0.2", facecolor="white",
                          edgecolor="none", alpha=0.9))


def draw():
    fig = plt.figure(figsize=(14, 9.4))
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 140)
    ax.set_ylim(0, 94)
    ax.axis("off")
    ax.text(70, 91, "formation_observers: offline design, then one "
            "process per role", ha="center", va="center", fontsize=14,
            fontweight="bold")

    # Offline design chain (top row).
    box(ax, 2, 74, 24, 10, "formation spec",
        ["scenarios/*.yaml", "docs/spec_format.md"], DATA)
    box(ax, 34, 74, 28, 10, "design_formation",
        ["observer_design (offline)", "Eigen, SLICOT, Ceres"], TOOL)
    box(ax, 70, 74, 26, 10, "design file",
        ["YAML: F, E L G K W per robot", "docs/design_file.md"], DATA)
    box(ax, 104, 74, 33, 10, "/formation/design_yaml",
        ["ROS parameter (text of the", "design file), read at start"],
        DATA)
    arrow(ax, (26.4, 79), (33.6, 79))
    arrow(ax, (62.4, 79), (69.6, 79), "-o FILE")
    arrow(ax, (96.4, 79), (103.6, 79), "launch")

    # Machines.
    region(ax, 1, 3, 70, 64, "central machine: roscore, broadcaster, "
           "sequencer (and the baseline)", CENTRAL)
    region(ax, 77, 3, 62, 64, "robot machine, one per robot: driver + "
           "controller", ROBOT)

    box(ax, 6, 50, 30, 9, "formation_sequencer",
        ["scenario.schedule, service", "~switch_formation"])
    box(ax, 6, 27, 30, 11, "platoon_broadcaster",
        ["exogenous unit: theta_bar, h", "path segment, events"])
    box(ax, 6, 7, 30, 9, "centralized_controller",
        ["baseline u = F S", "(mode:=centralized)"])
    box(ax, 88, 44, 44, 11, "observer_controller (robot i)",
        ["z' = E z + L B u + G y", "u = K z + W y, clamped"])
    box(ax, 88, 10, 44, 12, "amigobot_driver (robot i)",
        ["serial or TCP to the AmigoBot", "in simulation: amigobot_sim,",
         "all robots in one process"], HW)

    # The design parameter, read by every formation_control component.
    arrow(ax, (120, 73.6), (120, 55.6), "design", (3.5, 0), dashed=True)
    arrow(ax, (110, 73.6), (36.4, 56), "design", (8, 5), dashed=True)

    # Data flow.
    arrow(ax, (21, 49.6), (21, 38.4), "/platoon/command")
    arrow(ax, (36.4, 35), (87.6, 50), "/platoon/state", (0, 2.5))
    arrow(ax, (110, 43.6), (110, 22.4), "<robot>/cmd_vel", (-10.5, 0))
    arrow(ax, (125, 22.4), (125, 43.6), "<robot>/odom", (7.5, 0))
    arrow(ax, (87.6, 15), (36.4, 30),
          "poses: tf map -> <robot>/base_link\nor <robot>/ground_truth",
          (-4, -6.5))
    arrow(ax, (21, 26.6), (21, 16.4), "/platoon/state")
    arrow(ax, (36.4, 11), (87.6, 13), "every <robot>/cmd_vel", (6, -3.2))
    return fig


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(
        here, "..", "docs")
    plt.rcParams["svg.hashsalt"] = "formation_observers"
    plt.rcParams["svg.fonttype"] = "none"
    fig = draw()
    fig.savefig(os.path.join(out_dir, "architecture.svg"),
                metadata={"Date": None})
    fig.savefig(os.path.join(out_dir, "architecture.png"), dpi=100,
                metadata={"Software": None})
    plt.close(fig)


if __name__ == "__main__":
    main()
