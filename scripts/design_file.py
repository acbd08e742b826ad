#!/usr/bin/env python3
"""Python reader of the design file (docs/design_file.md), for the figure scripts.

The C++ reader (formation_design) is the reference: formation_control's test_design_readers feeds both
readers every design that design_formation writes for scenarios/ and compares what they read.

    python3 scripts/design_file.py DESIGN [--robot NAME]   # prints what was read, as JSON
"""

import argparse
import json
import math
import sys

import numpy as np
import yaml


class DesignFileError(ValueError):
    """Malformed design content; the message names the key path."""


def _fail(path, what):
    raise DesignFileError("design file: '%s': %s (docs/design_file.md)" % (path, what))


def _number(value, path):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        _fail(path, "expected a finite number, got %r" % (value,))
    return float(value)


def wrap(angle):
    """Wraps to (-pi, pi], as the broadcaster does (docs/design_file.md)."""
    wrapped = np.remainder(np.asarray(angle) + math.pi, 2.0 * math.pi) - math.pi
    return np.where(wrapped <= -math.pi, wrapped + 2.0 * math.pi, wrapped)


def read_matrix(node, path, rows=None, cols=None):
    """A matrix in any of the file's forms: a list of rows, {rows, cols, select} or {rows, cols, entries}."""
    if isinstance(node, dict):
        r, c = int(node["rows"]), int(node["cols"])
        m = np.zeros((r, c))
        if "select" in node:
            if len(node["select"]) != r:
                _fail(path + ".select", "expected %d indices" % r)
            for i, j in enumerate(node["select"]):
                m[i, int(j)] = 1.0
        elif "entries" in node:
            for k, (i, j, v) in enumerate(node["entries"]):
                m[int(i), int(j)] = _number(v, "%s.entries[%d]" % (path, k))
        else:
            _fail(path, "a matrix map needs `select` or `entries`")
    elif isinstance(node, list):
        if not node:
            m = np.zeros((rows or 0, cols if cols is not None and rows else 0))
        else:
            width = len(node[0])
            if any(len(row) != width for row in node):
                _fail(path, "rows of different lengths")
            m = np.array([[_number(v, "%s[%d][%d]" % (path, i, j)) for j, v in enumerate(row)]
                          for i, row in enumerate(node)], dtype=float).reshape(len(node), width)
    else:
        _fail(path, "expected a matrix")
    if (rows is not None and m.shape[0] != rows) or (cols is not None and m.shape[1] != cols and m.shape[0]):
        _fail(path, "expected %s x %s, got %d x %d" % (rows, cols, m.shape[0], m.shape[1]))
    return m


class Design:
    """What the figures and the cross-reader test use of a design file."""

    def __init__(self, path, robot=None, text=None):
        """Reads the design file at `path`, or `text` (a design file's contents, e.g. a supervisor's DesignUpdate;
        `path` then only names it in messages)."""
        if text is None:
            with open(path) as stream:
                text = stream.read()
        docs = [doc for doc in yaml.safe_load_all(text) if doc is not None]
        if not docs or not isinstance(docs[0], dict):
            _fail("", "the first document must be the header map")
        header = docs[0]
        if header.get("format_version") != 2:
            _fail("format_version", "this reader understands format_version 2")
        self.path = path
        self.name = header["name"]
        self.robots = list(header["robots"])
        self.nominal_speed = float(header["nominal_speed"])
        self.path_heading = float(header["path_heading"])
        n_robots = len(self.robots)
        self.H = read_matrix(header["platoon_functions"]["H"], "platoon_functions.H", cols=3 * n_robots)
        self.shapes = {name: read_matrix(offsets, "shapes." + name, n_robots, 2)
                       for name, offsets in header["shapes"].items()}
        self.limits = {key: float(value) for key, value in header["limits"].items()}
        self.states = list(header.get("states", []))
        self.scenario = header.get("scenario", {}) or {}
        # A track's (shape, curvature) modes 1..; their blocks carry `mode: K` (the figures use mode 0's).
        self.track_modes = [(str(m["shape"]), float(m["curvature"])) for m in header.get("track_modes", []) or []]
        n = n_robots + self.H.shape[0]
        self.order, self.L, self.exact = {}, {}, {}
        self.verification = {}
        # A track's control modes: one model and robot blocks per mode, each tagged `mode: m`; their observers go
        # to mode_L[m][robot] (make_figures' observer error on a track), the untagged documents are mode 0.
        self.mode_L, self.mode_order = {}, {}
        for doc in docs[1:]:
            mode = int(doc.get("mode", 0))
            if not 0 <= mode <= len(self.track_modes):
                _fail("mode", "block for mode %d, the header lists %d track_modes" % (mode, len(self.track_modes)))
            if mode > 0:
                name = doc.get("robot")
                if name is not None and (robot is None or name == robot):
                    order = int(doc["observer"]["order"])
                    self.mode_order.setdefault(mode, {})[name] = order
                    self.mode_L.setdefault(mode, {})[name] = read_matrix(
                        doc["observer"]["L"], "mode %d %s.observer.L" % (mode, name), order, n) if order > 0 \
                        else np.zeros((0, n))
                continue
            if "model" in doc:
                if robot is None:  # like the C++ reader, a one-robot read skips the model
                    self.verification = doc.get("verification", {}) or {}
                continue
            name = doc.get("robot")
            if name not in self.robots:
                _fail("robot", "block for unknown robot %r" % (name,))
            if robot is not None and name != robot:
                continue
            observer = doc["observer"]
            order = int(observer["order"])
            self.order[name] = order
            self.exact[name] = bool(observer["exact"])
            self.L[name] = read_matrix(observer["L"], name + ".observer.L", order, n) if order > 0 \
                else np.zeros((0, n))
        missing = [r for r in self.robots if r not in self.order and (robot is None or r == robot)]
        if missing:
            _fail(missing[0], "missing: no block for this robot")

    def evaluate(self, shape, heading, point, x, y, theta):
        """Platoon functions on poses (arrays over samples x robots): returns (theta_bar, h, xi, eta)."""
        offsets = self.shapes[shape]
        c, s = math.cos(heading), math.sin(heading)
        dx, dy = x - point[0], y - point[1]
        xi = c * dx + s * dy
        eta = -s * dx + c * dy
        theta_bar = wrap(theta - heading)
        errors = np.concatenate([xi - offsets[:, 0], eta - offsets[:, 1], theta_bar], axis=-1)
        h = errors @ self.H.T
        return theta_bar, h, xi, eta

    def as_json(self):
        """The same fields, in the same layout, as formation_design's design_file_dump."""
        scenario = self.scenario
        schedule = []
        for entry in scenario.get("schedule", []) or []:
            item = {"t": float(entry["t"])}
            if "shape" in entry:
                item["shape"] = entry["shape"]
            if "heading" in entry:
                item["heading"] = float(entry["heading"])
            schedule.append(item)
        return {
            "name": self.name, "robots": self.robots, "nominal_speed": self.nominal_speed,
            "path_heading": self.path_heading, "H": self.H.tolist(),
            "shapes": {name: m.tolist() for name, m in self.shapes.items()},
            "limits": self.limits, "states": self.states,
            "observers": {r: {"order": self.order[r], "exact": self.exact[r], "L": self.L[r].tolist()}
                          for r in self.robots if r in self.order},
            "scenario": {"duration": float(scenario.get("duration", 0.0)),
                         "settle_time": float(scenario.get("settle_time", 0.0)),
                         "initial_poses": [[float(v) for v in pose] for pose in scenario.get("initial_poses", [])],
                         "schedule": schedule},
            "verification": {"exact": bool(self.verification.get("exact", False)),
                             "spectral_abscissa": float(self.verification.get("spectral_abscissa", 0.0))},
        }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("design")
    parser.add_argument("--robot")
    args = parser.parse_args()
    try:
        design = Design(args.design, args.robot)
    except (OSError, KeyError, TypeError, yaml.YAMLError, DesignFileError) as error:
        print("design_file.py: %s: %s" % (args.design, error), file=sys.stderr)
        return 2
    json.dump(design.as_json(), sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
