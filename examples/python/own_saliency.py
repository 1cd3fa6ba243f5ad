#!/usr/bin/env python3
"""Feeding one's own attention model to the Engine: three frames of a wall 3 m in front of the
camera, with a saliency image that marks one patch (here a fixed mask; in practice the output
of one's own model, H x W uint8, 0-255), then one planning iteration.

    PYTHONPATH=build/python python3 examples/python/own_saliency.py"""

import numpy as np

import vsep

h, w = 180, 320
K = np.array([[160.0, 0, 159.5], [0, 160.0, 89.5], [0, 0, 1]])
T_W_C = np.eye(4)  # the optical frame (x right, y down, z forward) in the world
T_W_C[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # looking along world +x
T_W_C[:3, 3] = (1.0, 2.0, 1.2)
rgb = np.full((h, w, 3), 120, np.uint8)
depth = np.full((h, w), 3.0, np.float32)  # metres along the optical axis
my_saliency = np.zeros((h, w), np.uint8)
my_saliency[60:100, 100:140] = 255

engine = vsep.Engine("data/configs/table1.yaml", bounds=((0, 0, 0), (6, 4, 2.5)))
for i in range(3):
    print(engine.integrate(rgb, depth, K, T_W_C, stamp=0.25 * i, saliency=my_saliency))
print("map:", engine.map().counts())
plan = engine.plan((1.0, 2.0, 1.2, 0.0), stamp=1.0, deadline_ms=100)
print(plan["status"], plan["phase"], "path (x, y, z, yaw):")
print(plan["path"])
