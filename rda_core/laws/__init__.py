"""The laws of RDA, each written once, as numba-compiled functions of one sample.

Every physical law (kinematics, eq. (1) of the matrix vehicle, the
coefficient vehicles, thruster dynamics, allocation) and every control law
lives in this package, and nowhere else.  A law is a plain function of one
sample's numbers with the *block signature*::

    law(t, x, u, xv, p, dx, y)

``t`` time [s]; ``x`` the block's own states; ``u`` its input signal (set
point, commands, forces); ``xv`` the vehicle's states (what a controller
measures, what a thruster sees of the flow) — its first entries: a law may be
handed a longer vector and must not depend on its length; ``p`` the block's parameters as
one flat float64 vector (its layout is the block's business: the Python
class packs it, the law reads it); ``dx`` (out) the state derivatives; ``y``
(out) the output signal.  Laws write their outputs and return nothing.

Two evaluators are derived from every law by :mod:`rda_core.jit`: the
single-state kernel (the law itself, called from Python or from a composed
plant) and the batched kernel (a parallel loop of the same function over
rows of states and parameter sets).  This package imports numba; the rest
of rda_core imports it only when a kernel is first needed, so that
``import rda_core`` stays fast.
"""
