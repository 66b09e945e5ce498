#!/usr/bin/env python3
"""Independent reference values for tests/stats/statistics_test.cpp (standard library only).

The Clopper-Pearson bounds of s successes in n trials at level 1 - alpha solve
    P(X >= s | n, low) = alpha/2   and   P(X <= s | n, high) = alpha/2,   X ~ Binomial(n, .)
(low = 0 for s = 0, high = 1 for s = n). This script evaluates those binomial tails as exact finite
sums in 60-digit decimal arithmetic and bisects on the rate (200 halvings) - no incomplete beta,
no continued fraction, nothing shared with lib/stats. It also prints exact McNemar p-values and
the runs a claimed rate needs, by the same sums. Usage: python3 clopper_pearson_reference.py
"""
from decimal import Decimal, getcontext
from math import comb

getcontext().prec = 60


def pmf(n, p):
    """P(X = j), j = 0..n, for X ~ Binomial(n, p)."""
    p = Decimal(p)
    return [Decimal(comb(n, j)) * p**j * (1 - p)**(n - j) for j in range(n + 1)]


def tail_ge(s, n, p):
    return sum(pmf(n, p)[s:])


def tail_le(s, n, p):
    return sum(pmf(n, p)[:s + 1])


def incomplete_beta(a, b, x):
    """I_x(a, b) = P(Binomial(a + b - 1, x) >= a) for integer a, b, at the double x exactly."""
    n = a + b - 1
    x = Decimal(x)  # Decimal(float) is the exact binary value
    t = Decimal(comb(n, a)) * x**a * (1 - x)**(n - a)
    s = Decimal(0)
    for j in range(a, n + 1):
        s += t
        t = t * Decimal(n - j) / Decimal(j + 1) * x / (1 - x)
    return s


def solve(f, target, increasing):
    lo, hi = Decimal(0), Decimal(1)
    for _ in range(200):
        mid = (lo + hi) / 2
        v = f(mid)
        if (v < target) == increasing:
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


def clopper_pearson(s, n, conf=Decimal("0.95")):
    a2 = (1 - conf) / 2
    low = Decimal(0) if s == 0 else solve(lambda p: tail_ge(s, n, p), a2, True)
    high = Decimal(1) if s == n else solve(lambda p: tail_le(s, n, p), a2, False)
    return low, high


def mcnemar(b, c):
    n = b + c
    if n == 0:
        return Decimal(1)
    k = min(b, c)
    return min(Decimal(1), 2 * sum(Decimal(comb(n, j)) for j in range(k + 1)) / Decimal(2)**n)


def runs_needed(claim, k, conf=Decimal("0.95")):
    a2 = (1 - conf) / 2
    claim = Decimal(claim)
    n = k + 1
    while tail_le(k, n, 1 - claim) > a2:  # P(at most k failures | failure rate 1 - claim)
        n += 1
    return n


if __name__ == "__main__":
    for s, n in [(0, 10), (10, 10), (1, 10), (5, 10), (3, 7), (82, 200), (196, 200), (0, 1000), (999, 1000)]:
        lo, hi = clopper_pearson(s, n)
        print(f"CP {s:5d}/{n:5d}: {lo:.17e} {hi:.17e}")
    lo, hi = clopper_pearson(7, 20, Decimal("0.90"))
    print(f"CP90 7/20: {lo:.17e} {hi:.17e}")
    for b, c in [(10, 2), (2, 10), (5, 5), (0, 6), (25, 40)]:
        print(f"McNemar b={b} c={c}: {mcnemar(b, c):.17e}")
    for a, b, x in [(4410, 5591, 0.44), (4410, 5591, 0.43), (9000, 1001, 0.9), (19990, 11, 0.9993),
                    (199000, 1001, 0.995), (995000, 5001, 0.9948)]:
        print(f"I_x(a, b) a={a} b={b} x={x}: {incomplete_beta(a, b, x):.17e}")
    for claim, k in [("0.9", 1), ("0.99", 1), ("0.99", 3), ("0.995", 2)]:
        print(f"runs_needed {claim} with {k} failures: {runs_needed(claim, k)}")
