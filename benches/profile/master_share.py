#!/usr/bin/env python3
"""The master's share of a profile: which samples of a run are not the FMU's.

Reads the output of `perf script -F period,ip,sym,dso` of a `perf record --call-graph
dwarf` profile on stdin. A sample is the FMU's when any frame of its call chain lies in
`Vehicle5Dof.so`: the model's own code, and the libc, libm and kernel calls it makes
(memcpy, exp, page faults of its buffers), which a split by the sampled library alone
would count as the master's. Every other sample is the master's: process start, FMU
unpacking and loading, the importer, the pool, the optimizer, the result files.

    perf record -F 1000 --call-graph dwarf,16384 -o run.data \\
        target/release/mfde optimize --preset paper-5obj --threads 1 --out /tmp/run
    perf script -i run.data -F period,ip,sym,dso | python3 benches/profile/master_share.py

Prints the shares, then the master's samples by leaf symbol and by the mfde functions
on their call chains (inclusive), as a percentage of all samples. The master's cost per
evaluation is its share times the run's CPU time over the evaluations; given the number
of evaluations as a second argument (`master_share.py 15 19280`), the script sums the
master's sample periods (the CPU time each cpu-clock sample stands for) and prints it.
"""

import collections
import sys


PERIODS = []


def samples(lines):
    """Each sample's call chain, leaf first, as (symbol, library) pairs; each sample's
    period (nanoseconds of CPU for the default cpu-clock event) is appended to PERIODS."""
    chain = None
    for line in lines:
        if not line.strip():
            if chain is not None:
                yield chain
            chain = None
        elif not line.startswith("\t"):
            fields = line.split()
            PERIODS.append(int(fields[0]) if fields and fields[0].isdigit() else 0)
            chain = []
        elif chain is not None:
            frame = line.strip().split(" ", 1)[1] if " " in line.strip() else ""
            cut = frame.rfind(" (")
            chain.append((frame[:cut], frame[cut + 2 : -1]) if cut > 0 else (frame, ""))
    if chain is not None:
        yield chain


def main():
    shown = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    evaluations = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    every = list(samples(sys.stdin))
    if not every:
        sys.exit("no samples on stdin: pipe in `perf script -F period,ip,sym,dso`")
    is_master = [not any("Vehicle5Dof" in lib for _, lib in s) for s in every]
    master = [s for s, mine in zip(every, is_master) if mine]
    total = len(every)
    print(
        f"{total} samples: FMU {100 * (total - len(master)) / total:.2f} %, "
        f"master {100 * len(master) / total:.2f} %"
    )
    if len(PERIODS) == total and evaluations:
        # The cpu-clock event's period is the CPU time a sample stands for.
        master_ns = sum(p for p, mine in zip(PERIODS, is_master) if mine)
        print(
            f"master CPU {master_ns / 1e9:.4f} s of {sum(PERIODS) / 1e9:.3f} s: "
            f"{master_ns / 1e3 / evaluations:.2f} us per evaluation of {evaluations}"
        )
    leaves = collections.Counter()
    inclusive = collections.Counter()
    for chain in master:
        if chain:
            symbol, library = chain[0]
            leaves[f"{symbol[:90]} [{library.split('/')[-1]}]"] += 1
        names = {symbol[:100] for symbol, _ in chain if "mfde::" in symbol}
        inclusive.update(names)
    for title, counter in (("leaf", leaves), ("inclusive mfde", inclusive)):
        print(f"master by {title} symbol (% of all samples):")
        for name, count in counter.most_common(shown):
            print(f"  {100 * count / total:5.2f} %  {name}")


if __name__ == "__main__":
    main()
