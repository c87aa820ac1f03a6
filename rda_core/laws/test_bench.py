"""The test-bench law: a carrier held at a constant velocity, so thrusters can be tested alone.

Parameter vector ``[n]``: the number of thrusters.  States ``[nu, eta]`` (12): nu is the
carrier's (constant) velocity, which sets the thrusters' ambient flow; eta does not move.
Input: the thrusts [N] (n); output: the same thrusts (what a load cell reads).
"""

from numba import njit


@njit
def test_bench(t, x, u, xv, p, dx, y):
    """Block law of the test bench: dx = 0 (12,), y = u (n,)."""
    for i in range(12):
        dx[i] = 0.0
    for i in range(int(p[0])):
        y[i] = u[i]
