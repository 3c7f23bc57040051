#!/usr/bin/env python3
"""Sweeps the switching gain gamma on the paper's scene, both laws, and plots the final tracking
error and the control effort against gamma (matplotlib). The runs go in parallel threads: the
simulations release the GIL.

    PYTHONPATH=build/python python3 examples/python/gamma_sweep.py --out gamma_sweep.png
"""
import argparse
import concurrent.futures
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flotilla  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", default=os.path.join(HERE, "..", "..", "scenes", "paper_four_usv.xml"))
    parser.add_argument("--gammas", type=float, nargs="+", default=[0, 0.25, 0.5, 1, 2, 3, 5, 8])
    parser.add_argument("--duration", type=float, default=40)
    parser.add_argument("--threads", type=int, default=os.cpu_count())
    parser.add_argument("--out", default="gamma_sweep.png")
    parser.add_argument("--dpi", type=int, default=120)
    args = parser.parse_args()

    scene = flotilla.Scene.load(args.scene)
    laws = ["velocity", "no-velocity"]
    jobs = [(law, gamma) for law in laws for gamma in args.gammas]
    with concurrent.futures.ThreadPoolExecutor(args.threads) as pool:
        results = list(pool.map(lambda job: scene.run(law=job[0], gamma=job[1], duration=args.duration), jobs))

    figure, (error_axis, effort_axis) = plt.subplots(1, 2, figsize=(9, 3.5))
    for law in laws:
        rows = [(gamma, r) for (l, gamma), r in zip(jobs, results) if l == law]
        gammas = np.array([g for g, _ in rows])
        final = [max(a["final_error"] for a in r.summary["agents"] if a["role"] == "follower") for _, r in rows]
        effort = [r.summary["fleet"]["effort"]["F2"] for _, r in rows]
        error_axis.semilogy(gammas, final, "o-", label=law)
        effort_axis.plot(gammas, effort, "o-", label=law)
        for (gamma, r), e in zip(rows, final):
            print(f"{law:12s} gamma {gamma:5.2f}: final error {e:.3e} m, effort F^2 {r.summary['fleet']['effort']['F2']:.4g}")
    error_axis.set(xlabel="switching gain $\\gamma$", ylabel="largest final error (m)", title="tracking error at the end")
    effort_axis.set(xlabel="switching gain $\\gamma$", ylabel="$\\int F^2 dt$ over the followers (N$^2$ s)",
                    title="control effort")
    for axis in (error_axis, effort_axis):
        axis.grid(True, which="both", alpha=0.3)
        axis.legend()
    figure.tight_layout()
    figure.savefig(args.out, dpi=args.dpi)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
