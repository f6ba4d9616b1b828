#!/usr/bin/env python3
"""The IRB120 kernels before and after the general serial chain (issue 10), in one session.

Issue 10 asks for "no loss of speed on the IRB120" when FK, the Jacobian and RNEA moved from the
table-only kernel to the general chain, and states that as absolute times (FK <= 60 ns, Jacobian
<= 100 ns, RNEA <= 200 ns) measured on the host of 2026-12-13, where the table-only kernel ran at
47 / 53 / 158 ns. An absolute time only means something on one host, so this script measures both
kernels on this host, in the same session, alternating:

1. checks out BEFORE (the last commit before the general chain, 6e61220) in a git worktree with its
   own target directory, and builds its `kinematics` and `dynamics` criterion benches;
2. runs the same benches of BEFORE and of the working tree in alternation (ROUNDS rounds each), the
   same 1000 IRB120 configurations in both, and reads criterion's medians (per call = median of a
   1000-call iteration / 1000); rs-opw-kinematics' `forward`, built with the same flags in both
   trees, is the host's yardstick;
3. reads the figures of the host of 2026-12-13 from bench/RESULTS.md as committed then (DAY_ONE,
   `git show`), and prints a markdown section: each kernel before and after, their ratio, and the
   host factor (rs-opw-kinematics today / then).

Run: /work/venv/bin/python bench/kernel_ab.py [--rounds N] [--quick]
Takes about 15 minutes with the worktree built; never run it while other work compiles.
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "6e61220"  # bspline: specialised quintic fit ... (the commit before `ab3c962` robot: the general serial-chain model)
DAY_ONE = "d53c3a9"  # bench/RESULTS.md from one run of bench/run_all.py on 2026-12-13
N = 1000
KERNELS = [
    # (label, bench, criterion filter, group, name)
    ("FK (TCP pose)", "kinematics", "^fk/", "fk", "burnish"),
    ("Jacobian (6x6, TCP)", "kinematics", "^jacobian/burnish$", "jacobian", "burnish"),
    ("RNEA", "dynamics", "^rnea/burnish$", "rnea", "burnish"),
    ("OPW IK, all in-range solutions", "kinematics", "^ik/burnish$", "ik", "burnish"),
    ("rs-opw-kinematics `forward` (host yardstick)", "kinematics", "^fk/", "fk", "rs-opw-kinematics"),
    ("rs-opw-kinematics `inverse`", "kinematics", "^ik/rs-opw-kinematics$", "ik", "rs-opw-kinematics"),
]
# One criterion filter per bench, from the kernels' own filters (each once).
FILTERS = {
    bench: "|".join(dict.fromkeys(k[2] for k in KERNELS if k[1] == bench))
    for bench in dict.fromkeys(k[1] for k in KERNELS)
}


def run(cmd, cwd, env=None):
    return subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, check=True)


def median_ns(target, group, name):
    path = target / "criterion" / group / name / "new" / "estimates.json"
    return json.loads(path.read_text())["median"]["point_estimate"] / N


def day_one_figures():
    """FK, Jacobian, RNEA and rs-opw FK [ns] from bench/RESULTS.md as committed in DAY_ONE."""
    text = run(["git", "show", f"{DAY_ONE}:bench/RESULTS.md"], ROOT).stdout
    fk = re.search(r"\| FK \(TCP pose\) \| ([0-9.]+) ns \| rs-opw-kinematics [^|]*\| ([0-9.]+) ns", text)
    jac = re.search(r"\| Jacobian \(6x6, TCP, base frame\) \| ([0-9.]+) ns", text)
    rnea = re.search(r"burnish rnea \(per call\)\s+([0-9.]+) ns", text)
    ik = re.search(r"\| IK, all in-range solutions \| ([0-9.]+) ns \| rs-opw-kinematics [^|]*\| ([0-9.]+) ns", text)
    return {
        ("fk", "burnish"): float(fk.group(1)),
        ("fk", "rs-opw-kinematics"): float(fk.group(2)),
        ("jacobian", "burnish"): float(jac.group(1)),
        ("rnea", "burnish"): float(rnea.group(1)),
        ("ik", "burnish"): float(ik.group(1)),
        ("ik", "rs-opw-kinematics"): float(ik.group(2)),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds per tree")
    ap.add_argument("--quick", action="store_true", help="short criterion measurement times")
    ap.add_argument("--tree", default="/tmp/burnish-kernel-ab", help="worktree of BEFORE")
    ap.add_argument("--before-target", help="its target directory (default: TREE/target)")
    args = ap.parse_args()
    extra = ["--warm-up-time", "1", "--measurement-time", "3" if args.quick else "5"]

    tree = Path(args.tree)
    if not (tree / ".git").exists():
        # A worktree has a `.git` file; anything else at the path is replaced.
        if tree.exists():
            shutil.rmtree(tree)
        run(["git", "worktree", "prune"], ROOT)
        run(["git", "worktree", "add", "--detach", str(tree), BEFORE], ROOT)
    trees = {
        "before": (tree, Path(args.before_target or tree / "target")),
        "after": (ROOT, Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))),
    }
    for label, (cwd, target) in trees.items():
        env = dict(os.environ, CARGO_TARGET_DIR=str(target))
        benches = [arg for bench in FILTERS for arg in ("--bench", bench)]
        run(["cargo", "bench", "-p", "burnish", *benches, "--no-run"], cwd, env)

    samples = {(label, k[3], k[4]): [] for label in trees for k in KERNELS}
    for _ in range(args.rounds):
        for label, (cwd, target) in trees.items():
            env = dict(os.environ, CARGO_TARGET_DIR=str(target))
            for bench, filt in FILTERS.items():
                run(["cargo", "bench", "-p", "burnish", "--bench", bench, "--", filt, *extra], cwd, env)
            for _, _, _, group, name in KERNELS:
                samples[(label, group, name)].append(median_ns(target, group, name))

    then = day_one_figures()
    load = os.getloadavg()[0]
    med = {key: statistics.median(v) for key, v in samples.items()}
    low = {key: min(v) for key, v in samples.items()}
    host = med[("after", "fk", "rs-opw-kinematics")] / then[("fk", "rs-opw-kinematics")]
    print("## IRB120 kernels before and after the general chain (bench/kernel_ab.py)\n")
    print(f"Same session, {args.rounds} alternating rounds per tree, median of the rounds' criterion "
          f"medians (and the fastest round, the least disturbed by other guests of the host); before = {BEFORE} (the table-only kernel), after = the working tree; "
          f"1-minute load at the end {load:.2f} on {os.cpu_count()} cores. "
          f"2026-12-13 = bench/RESULTS.md as committed in {DAY_ONE}, another host.\n")
    print("| kernel | before, today | after, today | after / before | least disturbed round: before, after, ratio "
          "| 2026-12-13 (before) |")
    print("|---|---|---|---|---|---|")
    for label, _, _, group, name in KERNELS:
        b, a = med[("before", group, name)], med[("after", group, name)]
        bl, al = low[("before", group, name)], low[("after", group, name)]
        old = then.get((group, name))
        old_text = f"{old:.1f} ns" if old is not None else ""
        print(f"| {label} | {b:.1f} ns | {a:.1f} ns | {a / b:.2f} | {bl:.1f} ns, {al:.1f} ns, {al / bl:.2f} "
              f"| {old_text} |")
    ratio = lambda label: med[(label, "ik", "rs-opw-kinematics")] / med[(label, "ik", "burnish")]  # noqa: E731
    then_ratio = then[("ik", "rs-opw-kinematics")] / then[("ik", "burnish")]
    print(f"\nOPW IK, rs-opw-kinematics `inverse` / Burnish: before {ratio('before'):.2f}x, after "
          f"{ratio('after'):.2f}x today; {then_ratio:.2f}x on 2026-12-13.")
    print(f"\nHost factor (rs-opw-kinematics `forward`, today / 2026-12-13): {host:.2f}. "
          "Every round:")
    for key, v in samples.items():
        print(f"- {key[0]} {key[1]}/{key[2]}: " + ", ".join(f"{x:.1f}" for x in v) + " ns")


if __name__ == "__main__":
    main()
