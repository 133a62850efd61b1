#!/usr/bin/env python3
"""The sampling-based peers of `airfar bench`: OMPL's RRT* and BIT* on the voxel grids the
ground truth was searched on.

Usage: ompl_peers.py JOB.json RESULT.json
       ompl_peers.py --check    (prints OMPL's version: the bindings import)

JOB.json (written by `airfar bench`):
  {"seed": 7, "budget_s": 10.0, "planners": ["RRTstar", "BITstar"],
   "queries": [{"index": 0, "grid": "q0.bits", "origin": [x, y, z], "voxel": 0.15,
                "dims": [nx, ny, nz], "start": [x, y, z], "goal": [x, y, z],
                "gt_len_m": 84.2}, ...]}
`grid` is relative to JOB.json: one bit a voxel, least significant first, voxel (i, j, k) at
bit (k * ny + j) * nx + i; a set bit is an obstacle (already grown by the drone's radius).

A state is valid when it lies inside the grid in a free voxel; a motion is checked at half a
voxel, as OMPL's discrete motion validator does at the resolution it is given. Each planner
runs twice per query from a fresh start: once until its first solution, and once until its
path is no longer than 1.05 times the ground truth (the paper's "refined" time), each for at
most budget_s seconds. Validity goes through a Python callback, so these times include the
interpreter's overhead; the number of checks is reported so that a reader can weigh it.
"""

import json
import math
import os
import sys
import time

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

NEAR_OPTIMAL = 1.05


class Grid:
    def __init__(self, path, origin, voxel, dims):
        with open(path, "rb") as f:
            self.bits = f.read()
        self.origin = origin
        self.voxel = voxel
        self.nx, self.ny, self.nz = dims
        need = (self.nx * self.ny * self.nz + 7) // 8
        if len(self.bits) != need:
            raise ValueError(f"{path}: {len(self.bits)} bytes, expected {need} for dims {dims}")
        self.checks = 0

    def free(self, x, y, z):
        self.checks += 1
        inv = 1.0 / self.voxel
        i = math.floor((x - self.origin[0]) * inv)
        j = math.floor((y - self.origin[1]) * inv)
        k = math.floor((z - self.origin[2]) * inv)
        if not (0 <= i < self.nx and 0 <= j < self.ny and 0 <= k < self.nz):
            return False
        bit = (k * self.ny + j) * self.nx + i
        return not (self.bits[bit >> 3] >> (bit & 7)) & 1


def solve_once(planner_name, grid, query, threshold, budget_s):
    """One fresh planner run: (seconds to stop, path length or None, validity checks)."""
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    dims = (grid.nx, grid.ny, grid.nz)
    for axis in range(3):
        bounds.setLow(axis, grid.origin[axis])
        bounds.setHigh(axis, grid.origin[axis] + dims[axis] * grid.voxel)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: grid.free(s[0], s[1], s[2]))
    si.setStateValidityCheckingResolution(0.5 * grid.voxel / space.getMaximumExtent())
    si.setup()
    start, goal = space.allocState(), space.allocState()
    for axis in range(3):
        start[axis] = query["start"][axis]
        goal[axis] = query["goal"][axis]
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal, 0.5 * grid.voxel)
    objective = ob.PathLengthOptimizationObjective(si)
    objective.setCostThreshold(ob.Cost(threshold))
    pdef.setOptimizationObjective(objective)
    planner = getattr(og, planner_name)(si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    grid.checks = 0
    clock = time.perf_counter()
    planner.solve(budget_s)
    seconds = time.perf_counter() - clock
    length = None
    if pdef.hasExactSolution():
        length = pdef.getSolutionPath().length()
    return seconds, length, grid.checks


def run(job, base):
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(job["seed"]))
    budget = float(job["budget_s"])
    results = []
    for query in job["queries"]:
        grid = Grid(os.path.join(base, query["grid"]), query["origin"], query["voxel"],
                    query["dims"])
        for name in job["planners"]:
            first_s, first_len, first_checks = solve_once(name, grid, query, math.inf, budget)
            row = {
                "index": query["index"],
                "planner": name,
                "budget_s": budget,
                "first_ms": first_s * 1e3 if first_len is not None else None,
                "first_m": first_len,
                "first_checks": first_checks,
                "near_ms": None,
                "best_m": None,
                "near_checks": 0,
            }
            gt = query.get("gt_len_m")
            if first_len is not None and gt is not None:
                target = NEAR_OPTIMAL * gt
                near_s, best, near_checks = solve_once(name, grid, query, target, budget)
                row["best_m"] = best
                row["near_checks"] = near_checks
                # OMPL returns at the budget with the best it has; only a path within the
                # target counts as reaching it.
                if best is not None and best <= target:
                    row["near_ms"] = near_s * 1e3
            results.append(row)
            print(f"ompl_peers: query {query['index']} {name}: first solution "
                  f"{shown_ms(row['first_ms'])}, to {NEAR_OPTIMAL} x ground truth "
                  f"{shown_ms(row['near_ms'])}", file=sys.stderr, flush=True)
    return {"ompl_version": ompl_version(), "results": results}


def shown_ms(ms):
    return "not within the budget" if ms is None else f"{ms:.1f} ms"


def ompl_version():
    try:
        from importlib.metadata import version
        return version("ompl")
    except Exception:  # noqa: BLE001 - a missing distribution record is not an error here
        return "unknown"


def main():
    if sys.argv[1:] == ["--check"]:
        print(ompl_version())
        return 0
    if len(sys.argv) != 3:
        print("usage: ompl_peers.py JOB.json RESULT.json | --check", file=sys.stderr)
        return 2
    job_path, out_path = sys.argv[1], sys.argv[2]
    try:
        with open(job_path) as f:
            job = json.load(f)
        out = run(job, os.path.dirname(os.path.abspath(job_path)))
    except (OSError, ValueError, KeyError) as e:
        print(f"ompl_peers: {job_path}: {e}", file=sys.stderr)
        return 2
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(out, f)
    os.replace(tmp, out_path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
