#!/usr/bin/env python3
"""Same-run speed comparison of closure-lod's path tracer with Mitsuba 3 on the reference cases.

The reference JSONs record Mitsuba's render time on the machine that made them; this machine's
speed varies from session to session (shared host), so those times cannot be compared with ours
taken today. This script renders each case with both renderers back to back, at the same
resolution and spp, on 2 threads, and prints the ratio.

  bash cmake/setup-mitsuba.sh                      # once: Mitsuba 3.9.1 in a venv
  ~/.cache/closure-lod/mitsuba/bin/python tests/bench/vs_mitsuba.py --build build [--spp 512]
      [--runs 3] [--case NAME]... [--base OTHER/closure-lod]

Mitsuba: the scene is built by the reference's own tools (../shared/reference/tools/common.py,
mitsuba_scene_dict), variant llvm_ad_rgb, rendered as the reference did, in passes of 128 spp.
One untimed pass first compiles (or loads from Dr.Jit's cache) the kernels, so Mitsuba's JIT
time is excluded: this favours Mitsuba. closure-lod: `closure-lod render` of
tests/reference/<case>.json with --spp and --threads 2; its reported render time (scene loading
and start-up excluded, as for Mitsuba). Each figure is the median over --runs alternating runs.
--base: another closure-lod binary (an earlier build) timed in the same alternation, so that
the before/after ratio comes from one run on the same machine state.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DEFAULT_REF = os.path.normpath(os.path.join(ROOT, "..", "shared", "reference"))
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"


def mitsuba_seconds(mi, scene, spp, spp_pass):
    passes = max(1, spp // spp_pass)
    mi.render(scene, spp=spp_pass, seed=7).numpy()  # untimed, evaluated: kernel compilation / cache load
    t0 = time.perf_counter()
    for k in range(passes):
        img = mi.render(scene, spp=spp_pass, seed=1000 + k)
        img.numpy()  # force evaluation of the pass
    return time.perf_counter() - t0, passes * spp_pass


def ours_seconds(exe, scene_json, spp, out_dir):
    out = os.path.join(out_dir, "ours.exr")
    r = subprocess.run([exe, "render", scene_json, "-o", out, "--spp", str(spp), "--threads", "2"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("closure-lod render failed on %s:\n%s" % (scene_json, r.stderr))
    m = re.search(r"samples in ([0-9.]+) s", r.stdout + r.stderr)
    if not m:
        raise SystemExit("cannot read the render time from closure-lod's output:\n" + r.stdout + r.stderr)
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="closure-lod build directory")
    ap.add_argument("--reference", default=DEFAULT_REF)
    ap.add_argument("--spp", type=int, default=512, help="samples per pixel for both renderers")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--case", action="append", default=[])
    ap.add_argument("--base", help="another closure-lod executable to time alongside (A/B)")
    a = ap.parse_args()

    if os.path.exists(LLVM):
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", LLVM)
    sys.path.insert(0, os.path.join(a.reference, "tools"))
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    from common import mitsuba_scene_dict

    exe = os.path.join(a.build, "closure-lod")
    cases = a.case or sorted(f[:-5] for f in os.listdir(os.path.join(a.reference, "cases")) if f.endswith(".json"))
    print("vs_mitsuba: Mitsuba %s llvm_ad_rgb against %s, %d spp, 2 threads, median of %d alternating runs"
          % (mi.__version__, exe, a.spp, a.runs))
    print("load average at start: %.2f %.2f %.2f" % os.getloadavg())
    if a.base:
        print("base: %s" % a.base)
    print("%-26s %10s %10s %10s %12s %12s" % ("case", "Mitsuba s", "ours s", "ours/Mts", "Mts Msamp/s",
                                              "ours Msamp/s") + ("%10s %10s" % ("base s", "ours/base") if a.base else ""))
    ratios, base_ratios = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in cases:
            with open(os.path.join(a.reference, "cases", name + ".json")) as f:
                case = json.load(f)
            scene_json = os.path.join(ROOT, "tests", "reference", name + ".json")
            scene = mi.load_dict(mitsuba_scene_dict(mi, case, a.reference))
            spp_pass = min(128, a.spp)
            mts, ours, base = [], [], []
            for _ in range(a.runs):
                s, spp_done = mitsuba_seconds(mi, scene, a.spp, spp_pass)
                mts.append(s)
                ours.append(ours_seconds(exe, scene_json, spp_done, tmp))
                if a.base:
                    base.append(ours_seconds(a.base, scene_json, spp_done, tmp))
            m, o = statistics.median(mts), statistics.median(ours)
            samples = case["film"]["width"] * case["film"]["height"] * spp_done
            ratios.append(o / m)
            line = "%-26s %10.2f %10.2f %10.2f %12.2f %12.2f" % (name, m, o, o / m, samples / m / 1e6,
                                                                samples / o / 1e6)
            if a.base:
                b = statistics.median(base)
                base_ratios.append(o / b)
                line += "%10.2f %10.3f" % (b, o / b)
            print(line, flush=True)
    print("ours/Mitsuba: median %.2f, best %.2f, worst %.2f (below 1: closure-lod is faster)"
          % (statistics.median(ratios), min(ratios), max(ratios)))
    if base_ratios:
        print("ours/base: median %.3f, best %.3f, worst %.3f" % (statistics.median(base_ratios), min(base_ratios),
                                                                  max(base_ratios)))
    print("load average at end: %.2f %.2f %.2f" % os.getloadavg())


if __name__ == "__main__":
    main()
