#!/usr/bin/python3
"""How urdf2dyn and its output scale with the number of joints.

    scripts/scaling_benchmark.py [--build-dir build] [--sizes 6,12,24,48]

For the Fanuc M-710iC/70 (models/fanuc_m710ic70.urdf, first row) and for synthetic n-DoF
serial chains (scripts/synthetic_chain.py: revolute joints about x/y/z with non-trivial rpy
origins, full inertia tensors; deterministic from --seed), measures

  - generation: wall time of `urdf2dyn` (median of --gen-runs runs, default 5);
  - operation count of each generated function, read from the header comment;
  - header size in bytes;
  - compile time: `g++ -std=c++20 -O2 -c` of a translation unit that includes the header and
    explicitly instantiates every function for double (median of --compile-runs, default 3);
  - ns per call of mass_matrix, bias, mass_matrix_and_bias and coriolis_matrix: a small C++
    harness (many calls over --states random states, median of --reps passes; wall time from
    std::chrono::steady_clock and CPU time from std::clock) linked against the object file
    above, so the functions are called, not inlined;

then prints a Markdown table and the exponent k of a least-squares fit ops ~ n^k over the
synthetic chains. Everything temporary goes to a fresh temporary folder, removed at the end
(--keep keeps it). A step that exceeds --timeout seconds, or a compiler run that exceeds
--mem-limit-gb of address space, is reported in the notes under the table and skipped.
"""

import argparse
import math
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import synthetic_chain  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
FANUC_URDF = REPO / "models" / "fanuc_m710ic70.urdf"
FUNCTIONS = ["mass_matrix", "coriolis_matrix", "gravity", "bias", "inverse_dynamics",
             "mass_matrix_and_bias"]
TIMED = ["mass_matrix", "bias", "mass_matrix_and_bias", "coriolis_matrix"]
SIGNATURES = {
    "mass_matrix": "(const double*, double*)",
    "coriolis_matrix": "(const double*, const double*, double*)",
    "gravity": "(const double*, double*)",
    "bias": "(const double*, const double*, double*)",
    "inverse_dynamics": "(const double*, const double*, const double*, double*)",
    "mass_matrix_and_bias": "(const double*, const double*, double*, double*)",
    "friction": "(const double*, double*, double)",
}

HARNESS = r"""
// Written by scripts/scaling_benchmark.py: ns per call of the generated functions.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <random>
#include <vector>

#include "@NAME@.hpp"

@EXTERNS@

namespace dyn = @NAME@;
constexpr int kN = dyn::kDof;

struct Timing {
  double wall_ns, cpu_ns;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Median over `reps` repetitions of the time per call, wall clock (steady_clock) and process
// CPU time (std::clock, which leaves out the time this process is descheduled on a busy box).
template <class F>
Timing median_ns_per_call(int states, int reps, F&& call) {
  // Calibrate: enough passes over all states for ~@TARGET_MS@ ms per repetition.
  using clock = std::chrono::steady_clock;
  long passes = 1;
  for (;;) {
    const auto t0 = clock::now();
    for (long p = 0; p < passes; ++p)
      for (int s = 0; s < states; ++s) call(s);
    const double ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    if (ms > @TARGET_MS@ || passes > (1L << 30)) break;
    passes = ms < 1.0 ? passes * 10 : static_cast<long>(passes * @TARGET_MS@ / ms) + 1;
  }
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const std::clock_t c0 = std::clock();
    const auto t0 = clock::now();
    for (long p = 0; p < passes; ++p)
      for (int s = 0; s < states; ++s) call(s);
    const double t = std::chrono::duration<double, std::nano>(clock::now() - t0).count();
    const double c = 1e9 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const double calls = static_cast<double>(passes) * states;
    wall.push_back(t / calls);
    cpu.push_back(c / calls);
  }
  return {median(wall), median(cpu)};
}

void print(const char* name, Timing t) { std::printf("%s %.2f %.2f\n", name, t.wall_ns, t.cpu_ns); }

template <class T>
inline void keep(T* p) { asm volatile("" : : "g"(p) : "memory"); }

int main(int argc, char** argv) {
  const int states = argc > 1 ? std::atoi(argv[1]) : 256;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 11;
  std::mt19937_64 rng(2023);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> q(states * kN), qd(states * kN);
  for (int i = 0; i < states * kN; ++i) { q[i] = 2.0 * u(rng); qd[i] = u(rng); }
  std::vector<double> m(kN * kN), c(kN * kN), b(kN);
  const double* Q = q.data();
  const double* QD = qd.data();
  print("mass_matrix", median_ns_per_call(states, reps, [&](int s) {
    dyn::mass_matrix(Q + s * kN, m.data()); keep(m.data()); }));
  print("bias", median_ns_per_call(states, reps, [&](int s) {
    dyn::bias(Q + s * kN, QD + s * kN, b.data()); keep(b.data()); }));
  print("mass_matrix_and_bias", median_ns_per_call(states, reps, [&](int s) {
    dyn::mass_matrix_and_bias(Q + s * kN, QD + s * kN, m.data(), b.data());
    keep(m.data()); keep(b.data()); }));
  print("coriolis_matrix", median_ns_per_call(states, reps, [&](int s) {
    dyn::coriolis_matrix(Q + s * kN, QD + s * kN, c.data()); keep(c.data()); }));
  return 0;
}
"""


class StepTimeout(Exception):
    pass


class StepFailed(Exception):
    pass


def _limit_memory(limit_bytes):
    def apply():
        if limit_bytes > 0:
            resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))
    return apply


def run(cmd, timeout, mem_limit_gb=0.0):
    """Run cmd; return (wall time in s, peak RSS in MiB).

    Raises StepTimeout past `timeout` seconds, StepFailed on a non-zero exit. With
    mem_limit_gb > 0 the child's address space is capped (so a compiler that runs away fails
    instead of bringing the machine into the out-of-memory killer)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            preexec_fn=_limit_memory(int(mem_limit_gb * 2**30)))
    stderr = b""
    try:
        _, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired as e:
        proc.kill()
        proc.communicate()
        raise StepTimeout(f"> {timeout:g} s") from e
    wall = time.perf_counter() - t0
    # Peak RSS of the children reaped so far; the largest one dominates, which is what we want
    # for a single compiler run measured right after it exits.
    peak_mib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    if proc.returncode != 0:
        tail = stderr.decode(errors="replace").strip().splitlines()[-3:]
        raise StepFailed(f"exit {proc.returncode}: {' | '.join(tail)}")
    return wall, peak_mib


def parse_operation_counts(header: Path) -> dict:
    counts = {}
    pattern = re.compile(r"^//\s+(\w+)\s+[\d, ]+=\s*(\d+)\s*$")
    with open(header, encoding="utf-8") as f:
        in_block = False
        for line in f:
            if line.startswith("// Operations per call"):
                in_block = True
                continue
            if in_block:
                m = pattern.match(line)
                if not m:
                    break
                counts[m.group(1)] = int(m.group(2))
    return counts


def instantiation_unit(name: str) -> str:
    lines = [f'#include "{name}.hpp"', ""]
    for fn, sig in SIGNATURES.items():
        lines.append(f"template void {name}::{fn}<double>{sig};")
    return "\n".join(lines) + "\n"


def extern_declarations(name: str) -> str:
    return "\n".join(f"extern template void {name}::{fn}<double>{sig};"
                     for fn, sig in SIGNATURES.items())


def measure(label, urdf: Path, name: str, work: Path, args, cxx: str) -> dict:
    row = {"label": label, "notes": []}
    out = work / name
    out.mkdir(parents=True, exist_ok=True)
    urdf2dyn = args.build_dir / "bin" / "urdf2dyn"
    cmd = [str(urdf2dyn), str(urdf), "--out", str(out), "--name", name]
    times = []
    try:
        for _ in range(args.gen_runs):
            times.append(run(cmd, args.timeout)[0])
    except StepTimeout as e:
        row["notes"].append(f"generation timed out ({e})")
        return row
    except StepFailed as e:
        row["notes"].append(f"generation failed ({e})")
        return row
    row["gen_s"] = statistics.median(times)
    header = out / f"{name}.hpp"
    row["bytes"] = header.stat().st_size
    row["ops"] = parse_operation_counts(header)
    row["dof"] = int(re.search(r"kDof = (\d+);", header.read_text(encoding="utf-8")).group(1))
    print(f"  {label}: generated in {row['gen_s']:.3f} s, {row['bytes']} bytes", file=sys.stderr,
          flush=True)

    inst = out / "instantiate.cpp"
    inst.write_text(instantiation_unit(name), encoding="utf-8")
    obj = out / "instantiate.o"
    compile_cmd = [cxx, "-std=c++20", "-O2", "-c", str(inst), "-I", str(out), "-o", str(obj)]
    times = []
    try:
        for _ in range(args.compile_runs):
            t, peak = run(compile_cmd, args.timeout, args.mem_limit_gb)
            times.append(t)
            # If a single compile is slow, one run is enough to know it (said in the notes).
            if times[-1] * args.compile_runs > args.timeout:
                row["notes"].append(f"compile time from {len(times)} run(s), not "
                                    f"{args.compile_runs}")
                break
    except StepTimeout as e:
        row["notes"].append(f"compile timed out ({e}); no timings")
        return row
    except StepFailed as e:
        row["notes"].append(f"compile failed under a {args.mem_limit_gb:g} GiB address-space "
                            f"limit ({e}); no timings")
        return row
    row["compile_s"] = statistics.median(times)
    row["compile_mib"] = peak
    print(f"  {label}: compiled in {row['compile_s']:.1f} s", file=sys.stderr, flush=True)

    harness = out / "harness.cpp"
    harness.write_text(HARNESS.replace("@NAME@", name)
                       .replace("@EXTERNS@", extern_declarations(name))
                       .replace("@TARGET_MS@", str(args.target_ms)), encoding="utf-8")
    exe = out / "harness"
    try:
        run([cxx, "-std=c++20", "-O2", str(harness), str(obj), "-I", str(out), "-o", str(exe)],
            args.timeout, args.mem_limit_gb)
        result = subprocess.run([str(exe), str(args.states), str(args.reps)], check=True,
                                timeout=args.timeout, capture_output=True, text=True)
    except StepTimeout as e:
        row["notes"].append(f"timing harness timed out ({e})")
        return row
    except subprocess.TimeoutExpired:
        row["notes"].append(f"timing harness timed out (> {args.timeout:g} s)")
        return row
    except (StepFailed, subprocess.CalledProcessError) as e:
        row["notes"].append(f"timing harness failed ({e})")
        return row
    row["ns"] = {}
    for line in result.stdout.splitlines():
        fn, wall, cpu = line.split()
        row["ns"][fn] = (float(wall), float(cpu))
    return row


def fmt_int(x):
    return f"{x:,}".replace(",", " ")


def fmt_ns(x):
    if x is None:
        return "–"

    def one(v):
        return fmt_int(round(v))
    return f"{one(x[0])} / {one(x[1])}"


def print_table(rows):
    head = ["model", "DoF", "gen (s)", "header (bytes)"]
    head += [f"ops {fn}" for fn in FUNCTIONS]
    head += ["compile (s)", "compile peak RSS (MiB)"] + [f"ns {fn} (wall / cpu)" for fn in TIMED]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        cells = [r["label"], str(r.get("dof", "–"))]
        cells.append(f"{r['gen_s']:.3f}" if "gen_s" in r else "timeout")
        cells.append(fmt_int(r["bytes"]) if "bytes" in r else "–")
        for fn in FUNCTIONS:
            cells.append(fmt_int(r["ops"][fn]) if "ops" in r and fn in r["ops"] else "–")
        cells.append(f"{r['compile_s']:.1f}" if "compile_s" in r else "failed")
        cells.append(fmt_int(round(r["compile_mib"])) if "compile_mib" in r else "–")
        for fn in TIMED:
            cells.append(fmt_ns(r.get("ns", {}).get(fn)))
        print("| " + " | ".join(cells) + " |")
    notes = [(r["label"], n) for r in rows for n in r["notes"]]
    if notes:
        print()
        for label, note in notes:
            print(f"- {label}: {note}")


def print_fits(rows):
    synth = [r for r in rows if r["label"].startswith("synthetic") and "ops" in r]
    if len(synth) < 2:
        return
    n = np.array([r["dof"] for r in synth], dtype=float)
    print()
    print("Operation-count growth over the synthetic chains, least-squares fit of "
          "log ops = k log n + c (and the local exponent between consecutive sizes):")
    print()
    print("| function | k | " + " | ".join(
        f"{int(a)}→{int(b)}" for a, b in zip(n[:-1], n[1:])) + " |")
    print("|---|---|" + "---|" * (len(n) - 1))
    for fn in FUNCTIONS + ["total"]:
        if fn == "total":
            ops = np.array([sum(r["ops"].values()) for r in synth], dtype=float)
        else:
            ops = np.array([r["ops"][fn] for r in synth], dtype=float)
        k, _ = np.polyfit(np.log(n), np.log(ops), 1)
        local = np.diff(np.log(ops)) / np.diff(np.log(n))
        print(f"| {fn} | {k:.2f} | " + " | ".join(f"{x:.2f}" for x in local) + " |")
    print()
    print("Polynomial growth shows as a roughly constant local exponent; exponential growth as "
          "one that keeps rising with n.")
    timed = [r for r in synth if "gen_s" in r]
    if len(timed) >= 2:
        nn = np.array([r["dof"] for r in timed], dtype=float)
        g = np.array([r["gen_s"] for r in timed])
        k, _ = np.polyfit(np.log(nn), np.log(g), 1)
        print(f"Generation time fit: gen ~ n^{k:.2f}.")


def check_targets(rows):
    print()
    print("Targets:")
    for r in rows:
        if r["label"].startswith("fanuc"):
            if "gen_s" in r:
                print(f"- Fanuc generates in < 0.5 s: {r['gen_s']:.3f} s, "
                      f"{'met' if r['gen_s'] < 0.5 else 'NOT met'}")
            if "compile_s" in r:
                print(f"- Fanuc compiles in < 10 s: {r['compile_s']:.1f} s, "
                      f"{'met' if r['compile_s'] < 10 else 'NOT met'}")
        if r.get("dof") == 24 and r["label"].startswith("synthetic") and "gen_s" in r:
            print(f"- 24 DoF generates in < 10 s: {r['gen_s']:.2f} s, "
                  f"{'met' if r['gen_s'] < 10 else 'NOT met'}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default="build", type=Path,
                        help="build folder holding bin/urdf2dyn (default: build)")
    parser.add_argument("--sizes", default="6,12,24,48",
                        help="comma-separated DoF of the synthetic chains (default: 6,12,24,48)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the synthetic chains")
    parser.add_argument("--no-fanuc", action="store_true", help="skip the Fanuc row")
    parser.add_argument("--gen-runs", type=int, default=5)
    parser.add_argument("--compile-runs", type=int, default=3)
    parser.add_argument("--states", type=int, default=256, help="random states per timing pass")
    parser.add_argument("--reps", type=int, default=11, help="timed repetitions (median)")
    parser.add_argument("--target-ms", type=int, default=40,
                        help="approximate duration of one timed repetition")
    parser.add_argument("--timeout", type=float, default=600.0,
                        help="seconds after which one step is abandoned (default: 600)")
    parser.add_argument("--mem-limit-gb", type=float, default=12.0,
                        help="address-space limit of each compiler run, GiB (0: none; "
                             "default 12)")
    parser.add_argument("--cxx", default=os.environ.get("CXX", "g++"))
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    args = parser.parse_args()
    if not args.build_dir.is_absolute():
        args.build_dir = (Path.cwd() / args.build_dir)
        if not (args.build_dir / "bin" / "urdf2dyn").exists():
            args.build_dir = REPO / parser.parse_args().build_dir
    if not (args.build_dir / "bin" / "urdf2dyn").exists():
        parser.error(f"no bin/urdf2dyn in {args.build_dir}; build the urdf2dyn target first")
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]

    work = Path(tempfile.mkdtemp(prefix="urdf2dyn_scaling_"))
    rows = []
    try:
        if not args.no_fanuc:
            print("measuring fanuc_m710ic70 ...", file=sys.stderr, flush=True)
            rows.append(measure("fanuc_m710ic70", FANUC_URDF, "fanuc_m710ic70", work, args,
                                args.cxx))
        for n in sizes:
            name = f"synthetic_{n}dof"
            print(f"measuring {name} ...", file=sys.stderr, flush=True)
            urdf = work / f"{name}.urdf"
            urdf.write_text(synthetic_chain.chain_urdf(n, args.seed), encoding="utf-8")
            rows.append(measure(name, urdf, name, work, args, args.cxx))
    finally:
        if args.keep:
            print(f"kept {work}", file=sys.stderr)
        else:
            shutil.rmtree(work, ignore_errors=True)

    print(f"urdf2dyn scaling; {args.cxx} -std=c++20 -O2; ns per call = median of {args.reps} "
          f"passes over {args.states} random states; generation median of {args.gen_runs} runs, "
          f"compile median of {args.compile_runs}.")
    print()
    print_table(rows)
    print_fits(rows)
    check_targets(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
