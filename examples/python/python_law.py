#!/usr/bin/env python3
"""Runs a law written in Python (law1.py: the paper's law 1 from the equations) on a scene next
to the C++ law it reimplements, reports how far apart their trajectories are and what the
Python law costs per step, and plots both tracking errors.

    PYTHONPATH=build/python python3 examples/python/python_law.py --out python_law.png
"""
import argparse
import os
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flotilla  # noqa: E402
import law1  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", default=os.path.join(HERE, "..", "..", "scenes", "paper_four_usv.xml"))
    parser.add_argument("--duration", type=float, default=40)
    parser.add_argument("--out", default="python_law.png")
    parser.add_argument("--dpi", type=int, default=120)
    args = parser.parse_args()

    law1.register()
    scene = flotilla.Scene.load(args.scene)
    timed = {}
    for law in ("velocity", "python-velocity"):
        start = time.perf_counter()
        timed[law] = (scene.run(law=law, duration=args.duration), time.perf_counter() - start)
    (cpp, cpp_time), (py, py_time) = timed["velocity"], timed["python-velocity"]
    steps = round(args.duration / scene.dt)
    followers = scene.roles.count("follower")
    print(f"largest hand-point difference, Python law against C++ law: {np.abs(py.h - cpp.h).max():.2e} m")
    print(f"C++ law: {cpp_time:.2f} s; Python law: {py_time:.2f} s for {steps} steps of {followers} followers")
    per_call = (py_time - cpp_time) / (steps * 4 * followers)
    print(f"the Python law costs {1e6 * (py_time - cpp_time) / steps:.1f} us per step more "
          f"({1e6 * per_call:.1f} us per follower evaluation, 4 per RK4 step)")

    figure, axis = plt.subplots(figsize=(6, 3.5))
    for index, role in enumerate(scene.roles):
        if role == "follower":
            axis.semilogy(cpp.t, cpp.error[:, index], label=f"{scene.agents[index]}, C++ law 1")
            axis.semilogy(py.t, py.error[:, index], "--", label=f"{scene.agents[index]}, Python law 1")
    axis.set(xlabel="t (s)", ylabel="$|h - h^*|$ (m)", title="law 1 in C++ and in Python")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
    figure.tight_layout()
    figure.savefig(args.out, dpi=args.dpi)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
