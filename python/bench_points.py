#!/usr/bin/env python3
"""ns per point of vdbnoise.fbm (Python, numpy in and out) against the C++ batch API
(vdbnoise::evaluateBatch, timed by vdbnoise_python_bench), and their ratio; target <= 1.5.

Usage: PYTHONPATH=build/python /usr/bin/python3 python/bench_points.py [--points N]
       [--repeats R] [--cpp build/python/vdbnoise_python_bench]
Both time FBm with the library's defaults (8 octaves, omega 0.5, double) at N points uniform in
[-100, 100)^3, the best of R runs, threaded on every core. A bench, not a test: it prints figures.
"""

import argparse
import os
import subprocess
import time

import sys

import numpy as np

# This folder holds the package's sources (python/vdbnoise/ without the compiled part): import the
# built package from PYTHONPATH instead.
sys.path = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(
    os.path.abspath(__file__))]
import vdbnoise  # noqa: E402


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--points", type=int, default=1000000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--cpp", default=os.path.join(here, "..", "build", "python",
                                                      "vdbnoise_python_bench"))
    args = parser.parse_args()

    points = np.random.default_rng(1).uniform(-100, 100, size=(args.points, 3))
    vdbnoise.fbm(points[:1000])  # warm up the thread pool
    best = float("inf")
    for _ in range(args.repeats):
        start = time.perf_counter()
        vdbnoise.fbm(points)
        best = min(best, time.perf_counter() - start)
    python_ns = best * 1e9 / args.points

    out = subprocess.run([args.cpp, str(args.points), str(args.repeats)], check=True,
                         capture_output=True, text=True).stdout
    cpp_ns = float(out.split()[1])
    print("points               %d (best of %d)" % (args.points, args.repeats))
    print("vdbnoise.fbm         %.2f ns/point" % python_ns)
    print("C++ evaluateBatch    %.2f ns/point" % cpp_ns)
    ratio = python_ns / cpp_ns
    print("ratio                %.2fx (target <= 1.5x: %s)" % (ratio, "met" if ratio <= 1.5
                                                                  else "NOT met"))


if __name__ == "__main__":
    main()
