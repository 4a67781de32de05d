"""Writes the paper's example (examples/paper-section-4.json) as the cell as built, in three variants:

- examples/cell-paper.json: both arms of each calibration touch the same four points of a calibration
  block near the work, the tool pointing straight down, and the followers aim at the leader's
  reported pose;
- examples/cell-far-touches.json: the same, with the block about 470 mm from the work (below and
  behind the leader's grasp), so the touches meet the link deviations in other configurations;
- examples/cell-sensed-leader.json: the first, with an external sensor giving the leader's actual
  tool position (0.05 mm per axis) instead of its reported pose.

Each calibration is recorded by the arms themselves. The points are chosen in R1's base
frame and carried into the other arm's by the paper's transform (R1-R2: the two-point method's
estimate from the paper's points; R1-R3: the printed pose), so the error-free cell reproduces the
paper's calibration. The touch configurations are each arm's inverse kinematics nearest its desired
configuration, printed to 1e-9 degrees.

    PYTHONPATH=build/release/python python3 examples/make_cell_paper.py
"""
import copy
import json
import os
import re

import numpy as np

import mmrel

HERE = os.path.dirname(os.path.abspath(__file__))
# The block's corners in R1's base frame (mm), near the leader's grasp at about (371, 31, 511).
NEAR_BLOCK = [[300.0, 100.0, 250.0], [380.0, 100.0, 250.0], [380.0, 180.0, 250.0], [300.0, 180.0, 280.0]]
# About 470 mm from the grasp, below and behind it.
FAR_BLOCK = [[300.0, -250.0, 100.0], [380.0, -250.0, 100.0], [380.0, -170.0, 100.0], [300.0, -170.0, 130.0]]
TOOL_DOWN = [180.0, 0.0, 0.0]


def touch(scenario, arm, point):
    solved = mmrel.inverse_kinematics(scenario, arm, np.concatenate([point, TOOL_DOWN]))
    return [round(float(q), 9) for q in solved["solutions"][solved["chosen"]]]


def recorded_calibration(scenario, second, first_T_second, block):
    second_T_first = np.linalg.inv(first_T_second)
    first, in_second = [], []
    for p in block:
        first.append(touch(scenario, "R1", np.array(p)))
        in_second.append(touch(scenario, second, (second_T_first @ np.array(p + [1.0]))[:3]))
    return {"frames": ["R1", second], "method": "least-squares", "touch_q_first": first, "touch_q_second": in_second}


def main():
    with open(os.path.join(HERE, "paper-section-4.json")) as f:
        paper = json.load(f)
    scenario = mmrel.load_scenario(paper)
    # R1-R2: the paper's two-point estimate from its printed points (mmrel calibrate), full precision.
    r1_r2 = mmrel.pose_to_matrix([610.324381616422, 99.99320357930782, 2.920000000000016, 0.0, 0.0,
                                  -127.99993762110387])
    r1_r3 = mmrel.pose_to_matrix(paper["calibration"][1]["pose"])
    variants = [
        ("cell-paper.json", "paper-section-4-cell", NEAR_BLOCK, "reported",
         "The paper's example as the cell as built: the calibrations recorded by the arms' own touches"),
        ("cell-far-touches.json", "paper-section-4-cell-far-touches", FAR_BLOCK, "reported",
         "The paper's cell with its calibration block about 470 mm from the work"),
        ("cell-sensed-leader.json", "paper-section-4-cell-sensed-leader", NEAR_BLOCK, {"sensed": {"sigma": 0.05}},
         "The paper's cell with the leader's actual tool position sensed (0.05 mm per axis)"),
    ]
    for file, name, block, leader, comment in variants:
        cell = copy.deepcopy(paper)
        cell["name"] = name
        cell["_comment"] = comment + " (written by examples/make_cell_paper.py)."
        cell["calibration"] = [recorded_calibration(scenario, "R2", r1_r2, block),
                               recorded_calibration(scenario, "R3", r1_r3, block)]
        cell["cell"] = {"touch": {"noise_sigma": 0.02, "clearance": "fresh"}, "leader": leader}
        text = json.dumps(cell, indent=2)
        # Arrays of numbers on one line each, as in the other examples.
        text = re.sub(r"\[\s*(-?[0-9][^\[\]{}]*?)\s*\]", lambda m: "[" + re.sub(r"\s+", " ", m.group(1)) + "]", text)
        with open(os.path.join(HERE, file), "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
