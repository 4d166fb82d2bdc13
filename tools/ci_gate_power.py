#!/usr/bin/python3
"""The CI gate's false alarm and power (docs/ci.md), computed exactly.

    tools/ci_gate_power.py [--baseline-trials 20] [--trials 30] [--rate 0.95] [--drop 0.70]

The gate (src/batch/stats.cc, TestAgainstBaseline): k successes in n trials are below a
baseline of kb in nb when P(K <= k | n, p0) <= alpha, p0 = min(kb / nb, cap), alpha 0.01, cap
0.97. Printed: for every n the chance that a scenario whose true rate stays at --rate is failed
(false alarm), and that one whose rate fell to --drop is caught (power), averaged over the
baseline's own draw at --rate (its kb is a sample too), and with the baseline at exactly --rate.
"""
import argparse
from math import comb

CAP, ALPHA = 0.97, 0.01


def pmf(k, n, p):
    return comb(n, k) * p ** k * (1 - p) ** (n - k)


def lower_tail(k, n, p):
    return sum(pmf(i, n, p) for i in range(k + 1))


def below(k, n, kb, nb):
    return lower_tail(k, n, min(kb / nb, CAP)) <= ALPHA


def rates(n, nb, rate, drop):
    fa = pw = 0.0
    for kb in range(nb + 1):
        w = pmf(kb, nb, rate)
        for k in range(n + 1):
            if below(k, n, kb, nb):
                fa += w * pmf(k, n, rate)
                pw += w * pmf(k, n, drop)
    p0 = min(rate, CAP)
    c = [k for k in range(n + 1) if lower_tail(k, n, p0) <= ALPHA]
    fa0 = lower_tail(c[-1], n, rate) if c else 0.0
    pw0 = lower_tail(c[-1], n, drop) if c else 0.0
    return fa, pw, fa0, pw0, (c[-1] if c else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline-trials", type=int, default=20)
    ap.add_argument("--trials", type=int, nargs="+", default=[4, 10, 20, 30, 40])
    ap.add_argument("--rate", type=float, default=0.95)
    ap.add_argument("--drop", type=float, default=0.70)
    a = ap.parse_args()
    print("alpha %.2f, cap %.2f, baseline %d trials, true rate %.2f, dropped to %.2f" % (
        ALPHA, CAP, a.baseline_trials, a.rate, a.drop))
    print("| CI trials | fails at k <= (baseline at %.2f) | false alarm | power | false alarm, "
          "baseline drawn | power, baseline drawn |" % a.rate)
    print("|---|---|---|---|---|---|")
    for n in a.trials:
        fa, pw, fa0, pw0, c = rates(n, a.baseline_trials, a.rate, a.drop)
        print("| %d | %s | %.4f | %.3f | %.4f | %.3f |" % (n, "never" if c is None else c, fa0,
                                                          pw0, fa, pw))


if __name__ == "__main__":
    main()
