"""Mass properties against closed forms; parallel axis; symmetry; the plausibility check."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rda_core.design import Component, mass_properties, parallel_axis
from rda_core.errors import DesignError


def test_solid_sphere():
    m, r = 7.0, 0.2
    mp = mass_properties([Component("s", "sphere", (2 * r,), mass=m, position=(1, 2, 3))])
    assert mp.mass == m
    np.testing.assert_allclose(mp.cg, [1, 2, 3])
    np.testing.assert_allclose(mp.inertia, 0.4 * m * r * r * np.eye(3), atol=1e-14)


@pytest.mark.parametrize("axis, k", [("x", 0), ("y", 1), ("z", 2)])
def test_cylinder_about_both_axes(axis, k):
    m, L, R = 5.0, 1.3, 0.1
    I = mass_properties([Component("c", "cylinder", (L, 2 * R), mass=m, axis=axis)]).inertia
    trans = m * (3 * R * R + L * L) / 12
    expected = np.full(3, trans)
    expected[k] = m * R * R / 2
    np.testing.assert_allclose(np.diag(I), expected, rtol=1e-12)
    np.testing.assert_allclose(I - np.diag(np.diag(I)), 0, atol=1e-14)


def test_tilted_cylinder_inertia_is_rotated_tensor():
    m, L, R = 2.0, 1.0, 0.05
    e = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    I = mass_properties([Component("c", "cylinder", (L, 2 * R), mass=m, axis=tuple(e))]).inertia
    np.testing.assert_allclose(I @ e, m * R * R / 2 * e, rtol=1e-12)          # the axis is principal
    assert mass_properties([Component("c", "cylinder", (L, 2 * R), mass=m, axis=tuple(e))]).products[0] != 0


def test_box_from_density():
    lx, ly, lz, rho = 0.6, 0.4, 0.2, 500.0
    mp = mass_properties([Component("b", "box", (lx, ly, lz), density=rho)])
    m = rho * lx * ly * lz
    assert mp.mass == pytest.approx(m)
    np.testing.assert_allclose(np.diag(mp.inertia), m / 12 * np.array([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2]))


def test_parallel_axis_two_point_masses():
    mp = mass_properties([Component("a", "point", mass=2.0, position=(1, 0, 0)),
                          Component("b", "point", mass=2.0, position=(-1, 0, 0)),
                          Component("c", "sphere", (0.2,), mass=1.0, position=(0, 0, 0))])
    np.testing.assert_allclose(mp.cg, 0, atol=1e-15)
    assert mp.inertia[1, 1] == pytest.approx(4.0 + 0.4 * 0.01)
    assert mp.inertia[0, 0] == pytest.approx(0.4 * 0.01)


def test_parallel_axis_shift_matches_origin_tensor():
    comps = [Component("a", "box", (0.5, 0.2, 0.1), mass=3.0, position=(0.3, -0.1, 0.2)),
             Component("b", "cylinder", (0.8, 0.1), mass=2.0, position=(-0.2, 0.3, -0.1), axis="y")]
    mp = mass_properties(comps)
    direct = sum(parallel_axis(c.inertia_own, c.total_mass, np.array(c.position)) for c in comps)
    np.testing.assert_allclose(mp.inertia_origin, direct, rtol=1e-12)
    Ixy = sum(c.total_mass * c.position[0] * c.position[1] for c in comps) - mp.mass * mp.cg[0] * mp.cg[1]
    assert mp.products[0] == pytest.approx(Ixy)        # int(x y dm) about CG, off-diagonal -Ixy


@settings(max_examples=30, deadline=None)
@given(st.floats(0.1, 10), st.floats(0.05, 1), st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_symmetric_layouts_have_zero_products(m, size, x, y, z):
    comps = [Component(f"{i}{j}{k}", "box", (size, size / 2, size / 3), mass=m, position=(i * x, j * y, k * z))
             for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]
    mp = mass_properties(comps)
    np.testing.assert_allclose(mp.products, 0, atol=1e-12 * max(1, m))
    np.testing.assert_allclose(mp.cg, 0, atol=1e-12)


def test_mirror_symmetry_about_xz_plane_gives_zero_xy_yz_only():
    comps = [Component("p", "sphere", (0.2,), mass=1, position=(0.3, -0.2, 0.1)),
             Component("s", "sphere", (0.2,), mass=1, position=(0.3, 0.2, 0.1)),
             Component("k", "sphere", (0.2,), mass=2, position=(-0.1, 0.0, -0.2))]
    Ixy, Ixz, Iyz = mass_properties(comps).products
    assert abs(Ixy) < 1e-15 and abs(Iyz) < 1e-15 and abs(Ixz) > 1e-3


def test_cad_values_are_taken_as_given():
    cad = Component("hull", "cad", mass=113.2, inertia=(6.1, 5.98, 9.59, -0.00016, -0.185, 0.0006),
                    position=(0, 0, 0.01), volume=0.11, cb=(0, 0, -0.038))
    mp = mass_properties([cad])
    assert mp.products == pytest.approx((-0.00016, -0.185, 0.0006))
    assert mp.moments == pytest.approx((6.1, 5.98, 9.59))


def test_impossible_inertia_rejected():
    with pytest.raises(DesignError, match="inertia: .*not positive-definite"):
        mass_properties([Component("a", "point", mass=1, position=(1, 0, 0)),
                         Component("b", "point", mass=1, position=(-1, 0, 0))])
    with pytest.raises(DesignError, match="triangle inequality"):
        mass_properties([Component("cad", "cad", mass=1.0, inertia=(1.0, 1.0, 3.0, 0, 0, 0))])
