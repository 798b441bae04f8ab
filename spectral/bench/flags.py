"""``spectral bench flags``: the CPU compiler's flags (Warp's ``cpu_compiler_flags``) on S1.

Each setting renders S1 (Whitted, 2 threads by default) in its own child process with
``SPECTRAL_CPU_FLAGS`` set, so it compiles its own kernels (Warp keys its cache on the
flags); the first render's time includes that compile, the timings that follow are warm.
Settings run in turn, ``--rounds`` times, and the medians are compared with Warp's default.
A flag that changes floating-point results (``-ffp-contract=fast`` fuses multiplies and
adds) also changes the image's bits: the table says whether each image equals the default's.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

from spectral.bench import record

DEFAULT = ("-march=native -mllvm=-inline-threshold=9000 "
           "-mllvm=-inline-cold-callsite-threshold=3000 -mllvm=-slp-recursion-max-depth=4")
SETTINGS = {
    "Warp's default": None,
    "LLVM's inlining (-march=native)": "-march=native",
    "generic x86-64 (no -march)": "",
    "no SLP vectorizer": DEFAULT + " -fno-slp-vectorize",
    "SLP depth 12 (LLVM's)": DEFAULT.replace("-slp-recursion-max-depth=4",
                                              "-slp-recursion-max-depth=12"),
    "512-bit vectors preferred": DEFAULT + " -mprefer-vector-width=512",
    "fused multiply-add (-ffp-contract=fast)": DEFAULT + " -ffp-contract=fast",
}

_CHILD = """
import hashlib, json, sys, time
import spectral
size, spp, threads, runs = (int(x) for x in sys.argv[1:5])
t = time.perf_counter()
spectral.render("whitted", size=(16, 16), spp=1, threads=threads)
first = time.perf_counter() - t
times = []
for _ in range(runs):
    t = time.perf_counter()
    r = spectral.render("whitted", size=(size, size), spp=spp, threads=threads)
    times.append(time.perf_counter() - t)
print(json.dumps({"first_s": first, "times": times,
                  "image": hashlib.sha1(r.xyz.tobytes()).hexdigest()}))
"""


def _child(flags, a) -> dict:
    env = dict(os.environ)
    env.pop("SPECTRAL_CPU_FLAGS", None)
    if flags is not None:
        env["SPECTRAL_CPU_FLAGS"] = flags
    out = subprocess.run([sys.executable, "-c", _CHILD, str(a.size), str(a.spp),
                          str(a.threads), str(a.runs)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="spectral bench flags", description=__doc__)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--spp", type=int, default=16)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--runs", type=int, default=3, help="warm renders per child")
    p.add_argument("--rounds", type=int, default=2, help="times each setting runs, in turn")
    p.add_argument("--only", default="", help="comma-separated indices of SETTINGS to run")
    a = p.parse_args(argv)
    names = list(SETTINGS)
    if a.only:
        names = [names[0]] + [names[int(i)] for i in a.only.split(",") if int(i) != 0]
    print(f"S1 {a.size}x{a.size}, {a.spp} spp, {a.threads} threads; {a.rounds} rounds of "
          f"{a.runs} warm renders per setting, settings in turn")
    times = {n: [] for n in names}
    first, image = {}, {}
    for _ in range(a.rounds):
        for n in names:
            before = record.load()
            r = _child(SETTINGS[n], a)
            times[n] += r["times"]
            first.setdefault(n, r["first_s"])
            image[n] = r["image"]
            record.measured("flags", n, a.threads, statistics.median(r["times"]), before,
                            samples_per_s=a.size * a.size * a.spp / statistics.median(r["times"]))
    base = statistics.median(times[names[0]])
    print(f"{'setting':42s} {'median':>8s} {'vs default':>10s} {'first run':>10s}  image")
    for n in names:
        m = statistics.median(times[n])
        same = "same bits" if image[n] == image[names[0]] else "differs"
        print(f"{n:42s} {m:7.3f}s {base / m:9.2f}x {first[n]:9.1f}s  {same}")
    print("(first run: a 16x16 render in a fresh process, with the compile when the flags "
          "are new to the kernel cache; > 1x: faster than the default)")
    return 0
