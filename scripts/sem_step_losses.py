#!/usr/bin/python3
"""Training loss against the optimisation step, from the progress lines of `caoa train sem` logs.

The trainer's progress bar (util/progress.h) prints, about every 10 s, the epoch, the step within
it and the loss of the last batch ("sem epoch 2/10: 56/168 (33%) ... loss 0.381018"). This reads
them back, so that runs stopped inside an epoch (no epoch record, no validation) still show a
curve: the mean of the printed batch losses per window of `--window` steps.

  /usr/bin/python3 scripts/sem_step_losses.py --window 25 out/sem_pool_ptv3c.log out/sem_pool_ptv3p.log
"""
import argparse
import re

LINE = re.compile(r"sem epoch (\d+)/\d+: (\d+)/(\d+) .*?loss ([0-9.eE+-]+)")


def steps_and_losses(path):
    with open(path, "rb") as f:
        text = f.read().decode("utf-8", "replace").replace("\r", "\n")
    seen = {}
    for line in text.split("\n"):
        m = LINE.search(line)
        if not m:
            continue
        epoch, step, per_epoch, loss = int(m[1]), int(m[2]), int(m[3]), float(m[4])
        seen[(epoch - 1) * per_epoch + step] = loss  # The last print of a step wins.
    return sorted(seen.items())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--window", type=int, default=25, help="steps per table row")
    parser.add_argument("--max-step", type=int, default=0, help="stop at this step (0: all)")
    parser.add_argument("logs", nargs="+")
    args = parser.parse_args()
    curves = [steps_and_losses(p) for p in args.logs]
    last = max((c[-1][0] for c in curves if c), default=0)
    if args.max_step:
        last = min(last, args.max_step)
    print("| steps | " + " | ".join(args.logs) + " |")
    print("|---|" + "---:|" * len(args.logs))
    for begin in range(0, last, args.window):
        end = begin + args.window
        cells = []
        for c in curves:
            window = [loss for step, loss in c if begin < step <= end]
            cells.append(f"{sum(window) / len(window):.3f} ({len(window)})" if window else "")
        print(f"| {begin + 1}-{end} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
