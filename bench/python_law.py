#!/usr/bin/env python3
"""What a formation law written in Python costs per simulation step, against the C++ law.

Runs the same scene (paper_four_usv.xml, or generated fleets) with the C++ law 1 ("velocity"),
with law 1 written again in Python (examples/python/law1.py, "python-velocity"), and with a
Python law that does nothing but return zeros ("python-zero": the cost of calling Python at
all), each the best of --repeat runs, and prints the time per step and per follower evaluation
(RK4: 4 per follower per step).

    PYTHONPATH=build/python python3 bench/python_law.py
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "examples", "python"))

import flotilla  # noqa: E402
import law1  # noqa: E402


class Zero(flotilla.Law):
    state_size = 2
    needs_relative_velocity = True

    def compute(self, obs, state):
        return 0.0, 0.0, (0.0, 0.0)


def best(scene, law, duration, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = scene.run(law=law, duration=duration, disturbances=False)
        times.append(time.perf_counter() - start)
        assert result.status == "completed", result.message
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=10)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fleets", type=int, nargs="*", default=[10, 100], help="generated lattice scenes of N vessels too")
    parser.add_argument("--flotilla", default=os.path.join(HERE, "..", "build", "flotilla"))
    args = parser.parse_args()

    law1.register()
    flotilla.register_law("python-zero", Zero)
    scenes = [os.path.join(HERE, "..", "scenes", "paper_four_usv.xml")]
    with tempfile.TemporaryDirectory() as work:
        for n in args.fleets:
            path = os.path.join(work, f"lattice_{n}.xml")
            subprocess.run([args.flotilla, "generate", "--vessels", str(n), "--out", path], check=True, capture_output=True)
            scenes.append(path)
        print(f"{'scene':28s} {'followers':>9s} {'C++ law 1':>12s} {'Python law 1':>14s} {'Python zero':>13s}"
              f" {'per evaluation: law 1':>22s} {'zero':>8s}")
        for path in scenes:
            scene = flotilla.Scene.load(path)
            steps = round(args.duration / scene.dt)
            followers = scene.roles.count("follower")
            cpp, py, zero = (best(scene, law, args.duration, args.repeat) for law in ("velocity", "python-velocity",
                                                                                       "python-zero"))
            per = lambda total: 1e6 * total / steps  # noqa: E731
            evaluation = lambda total: 1e6 * (total - cpp) / (4 * steps * followers)  # noqa: E731
            print(f"{os.path.basename(path):28s} {followers:9d} {per(cpp):9.1f} us {per(py):11.1f} us {per(zero):10.1f} us"
                  f" {evaluation(py):19.1f} us {evaluation(zero):5.1f} us")


if __name__ == "__main__":
    main()
