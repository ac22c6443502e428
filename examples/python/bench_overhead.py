#!/usr/bin/env python3
"""The cost of stepping from Python: `grainlab bench`'s model advanced in blocks from Python.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/bench_overhead.py
    ./build/grainlab bench            # the same model and step counts, stepped in C++

Prints us per particle-step as `grainlab bench` does, for blocks of --block steps per advance() call
(the GIL is released for each block of 100 steps inside advance(); see docs/python.md).
"""
import argparse
import time

import grainlab

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--packing", default="bench/packing-33480.txt")
parser.add_argument("--warmup", type=int, default=1000)
parser.add_argument("--steps", type=int, default=5000)
parser.add_argument("--block", type=int, default=1000, help="steps per advance() call")
parser.add_argument("--threads", type=int, default=0)
args = parser.parse_args()

sim = grainlab.standard_workload(args.packing, threads=args.threads)
sim.advance(args.warmup)
start = time.perf_counter()
done = 0
while done < args.steps:
    n = min(args.block, args.steps - done)
    sim.advance(n)
    done += n
seconds = time.perf_counter() - start
print(f"particles:            {len(sim)}")
print(f"steps:                {done} in blocks of {args.block}")
print(f"wall_time_s:          {seconds:.4f}")
print(f"us_per_particle_step: {1e6 * seconds / (done * len(sim)):.5f}")
