#!/usr/bin/env python3
"""Merges Google Benchmark JSON files into one, and writes the latency table and the plot data.

    bench_report.py OUT_DIR RAW.json...
        writes OUT_DIR/latency.json, latency.md, horizon.dat and horizon.gp (gnuplot: horizon.png)

Used by scripts/bench.sh. Each RAW.json is one suite's --benchmark_out with every pass kept
(--benchmark_repetitions=R; aggregates are recomputed here). Per benchmark, over its R passes:
median = the median of the passes' median_us, p99 = the median of their p99_us, max = the
largest max_us of all passes (the slowest call measured). Benchmarks without those counters
(design time, random QPs) give the median time per call in the median column.
"""

import json
import os
import statistics
import sys


def fmt(v):
    if v is None:
        return "—"
    if v >= 100:
        return f"{v:.0f}"
    if v >= 10:
        return f"{v:.1f}"
    if v >= 1:
        return f"{v:.2f}"
    return f"{v:.3f}"


def to_us(value, unit):
    return value * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[unit]


def main():
    out_dir, raws = sys.argv[1], sys.argv[2:]
    merged = {"context": None, "benchmarks": []}
    for path in raws:
        with open(path) as f:
            data = json.load(f)
        suite = os.path.splitext(os.path.basename(path))[0]
        if merged["context"] is None:
            merged["context"] = data.get("context", {})
        for b in data.get("benchmarks", []):
            b["suite"] = suite
            merged["benchmarks"].append(b)
    with open(os.path.join(out_dir, "latency.json"), "w") as f:
        json.dump(merged, f, indent=1)

    # Passes per benchmark, in the order of appearance.
    order, passes = [], {}
    for b in merged["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        name = b.get("run_name", b["name"])
        if name not in passes:
            order.append(name)
            passes[name] = {"suite": b["suite"], "runs": []}
        passes[name]["runs"].append(b)

    rows = []
    for name in order:
        runs = passes[name]["runs"]
        shown = name.replace("/iterations:1", "").replace("/manual_time", "")
        med = lambda key: statistics.median(r[key] for r in runs) if key in runs[0] else None
        if "median_us" in runs[0]:
            row = [med("median_us"), med("p99_us"), max(r["max_us"] for r in runs)]
        else:
            row = [statistics.median(to_us(r["real_time"], r["time_unit"]) for r in runs),
                   None, None]
        rows.append((passes[name]["suite"], shown, row, med("mean_iterations"), len(runs)))

    ctx = merged["context"] or {}
    with open(os.path.join(out_dir, "latency.md"), "w") as f:
        f.write("# Control-step latency\n\n")
        about = os.path.join(out_dir, "about.txt")  # machine, compiler, flags (bench.sh)
        if os.path.exists(about):
            with open(about) as a:
                f.write("```\n" + a.read().strip() + "\n```\n\n")
        f.write(f"Google Benchmark context: {ctx.get('date', '')}, host "
                f"{ctx.get('host_name', '')}, {ctx.get('num_cpus', '?')} CPUs at "
                f"{ctx.get('mhz_per_cpu', '?')} MHz.\n\n")
        f.write("median and p99: the median over the passes of each pass's median and p99 of "
                "the per-call times; max: the slowest call of all passes; every call is the "
                "best of its repeats from the same state (benchmarks/latency.hpp). Without "
                "those counters (design time, random QPs): the median time per call.\n\n")
        suite = None
        for s, name, (m, p, x), iters, n in rows:
            if s != suite:
                suite = s
                f.write(f"\n## {s}\n\n| benchmark | median µs | p99 µs | max µs | "
                        "QP iterations / step | passes |\n|---|---|---|---|---|---|\n")
            it = "—" if iters is None else f"{iters:.3f}"
            f.write(f"| `{name}` | {fmt(m)} | {fmt(p)} | {fmt(x)} | {it} | {n} |\n")

    # The MPC sweep against the horizon: one data block per (n, Nu), rows by Nx.
    series = {}
    for s, name, (m, p, x), iters, n in rows:
        if not name.startswith("BM_Mpc_SweepStep/"):
            continue
        args = dict(part.split(":") for part in name.split("/")[1:] if ":" in part)
        key = (int(args["n"]), int(args["Nu"]))
        series.setdefault(key, []).append((int(args["Nx"]), m, p, x))
    data_path = os.path.join(out_dir, "horizon.dat")
    plots = []
    with open(data_path, "w") as f:
        index = 0
        for (states, nu), pts in sorted(series.items()):
            f.write(f"# n={states} Nu={nu}: Nx median_us p99_us max_us\n")
            for pt in sorted(pts):
                f.write(" ".join(str(v) for v in pt) + "\n")
            f.write("\n\n")
            plots.append((index, states, nu))
            index += 1
    # The thesis problem of §8.5.2 (Nx = 18, Nu = 6, 8 states, 2 inputs) as one point.
    thesis = [r for r in rows if r[1] == "BM_Mpc_ThesisStep/WarmFixed"]
    thesis_path = os.path.join(out_dir, "horizon_thesis.dat")
    with open(thesis_path, "w") as f:
        for _, _, (m, p, x), _, _ in thesis:
            f.write(f"18 {m} {p} {x}\n")
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"]
    lines = []
    for index, states, nu in plots:
        c = colours[sorted({p[2] for p in plots}).index(nu) % len(colours)]
        dash = {4: 3, 8: 1, 12: 2}.get(states, 4)
        lines.append(f'"{data_path}" index {index} using 1:2 with linespoints lw 2 dt {dash} '
                     f'lc rgb "{c}" title "n={states} Nu={nu}"')
    if thesis:
        lines.append(f'"{thesis_path}" using 1:2 with points pt 7 ps 2 lc rgb "black" '
                     'title "the §8.5.2 MPC (Nx=18, Nu=6), ours"')
    with open(os.path.join(out_dir, "horizon.gp"), "w") as f:
        f.write('set terminal pngcairo size 960,600 noenhanced font ",10"\n')
        f.write(f'set output "{os.path.join(out_dir, "horizon.png")}"\n')
        f.write('set title "MPC step time against the prediction horizon Nx '
                '(median, warm start; n states, Nu moves)"\n')
        f.write('set xlabel "prediction horizon Nx"\nset ylabel "step time [us]"\n')
        f.write("set logscale y\nset key outside right\nset grid\n")
        f.write("plot " + ", \\\n     ".join(lines) + "\n" if lines else 'print "no sweep"\n')


if __name__ == "__main__":
    main()
