"""Roughness laws: rough_power (closed form) and rough_gt (Greenwood-Tripp, numerical).

Continuity at every junction, light-load and high-load limits, the smooth limit sigma -> 0,
inverse/tangent consistency, and the measured difference between the two models.
"""
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import quad

from analysis.contact import hertz, rough_gt, rough_power, tatara

G = 29.0e9
NU = 0.2
E = 2.0 * G * (1.0 + NU)
R = 1.0e-3
SIGMA = 0.25e-6


def _slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


# ------------------------------------------------------------------------------------------ rough_power
@pytest.mark.parametrize("base", ["hertz", "tatara"])
@pytest.mark.parametrize("partner", [np.inf, R, 0.6 * R])
@pytest.mark.parametrize("p", [2.0, 3.0])
def test_power_law_continuous_in_force_and_stiffness(base, partner, p):
    joint = rough_power.transition(R, E, NU, partner, base, SIGMA, p)
    around = float(joint["overlap_m"]) * (1.0 + np.array([-1e-10, 0.0, 1e-10]))
    force = rough_power.normal_force(around, R, E, NU, partner, base, SIGMA, p)
    stiffness = rough_power.normal_stiffness(around, R, E, NU, partner, base, SIGMA, p)
    assert_allclose(force, force[1], rtol=1e-9)
    assert_allclose(stiffness, stiffness[1], rtol=1e-8)
    assert joint["offset_m"] > 0
    # the joint sits where the base branch has alpha = transition_alpha
    assert_allclose(rough_power.roughness_parameter(joint["force_n"], R, E, NU, partner, SIGMA), 0.05, rtol=1e-12)


def test_power_law_closed_form_joint_for_hertz():
    p, alpha = 2.0, 0.05
    joint = rough_power.transition(R, E, NU, np.inf, "hertz", SIGMA, p, alpha)
    assert_allclose(joint["base_overlap_m"], SIGMA / alpha, rtol=1e-14)
    assert_allclose(joint["overlap_m"], (2 * p / 3) * SIGMA / alpha, rtol=1e-14)
    assert_allclose(joint["offset_m"], (2 * p / 3 - 1) * SIGMA / alpha, rtol=1e-12)   # 6.67 sigma for p = 2
    # two grains: combined roughness sqrt(2) sigma_s
    pair = rough_power.transition(R, E, NU, R, "hertz", SIGMA, p, alpha)
    assert_allclose(pair["base_overlap_m"], np.sqrt(2) * SIGMA / alpha, rtol=1e-14)


@pytest.mark.parametrize("p", [2.0, 2.5, 4.0])
def test_power_law_exponents_light_and_heavy(p):
    joint = rough_power.transition(R, E, NU, np.inf, "hertz", SIGMA, p)
    light = float(joint["overlap_m"]) * np.logspace(-3, -0.5, 8)
    assert_allclose(_slope(light, rough_power.normal_force(light, R, E, NU, roughness_exponent=p)), p, rtol=1e-12)
    # stiffness ~ F^((p-1)/p): 1/2 for p = 2
    f = rough_power.normal_force(light, R, E, NU, roughness_exponent=p)
    k = rough_power.normal_stiffness(light, R, E, NU, roughness_exponent=p)
    assert_allclose(_slope(f, k), (p - 1) / p, rtol=1e-12)
    heavy = float(joint["overlap_m"]) * np.logspace(3, 4, 5)
    f = rough_power.normal_force(heavy, R, E, NU, roughness_exponent=p)
    assert_allclose(_slope(heavy - float(joint["offset_m"]), f), 1.5, rtol=1e-12)
    assert_allclose(_slope(heavy, f), 1.5, rtol=2e-3)
    assert_allclose(f / hertz.normal_force(heavy, R, E, NU), 1.0, rtol=3e-3)


def test_power_law_smooth_limit_and_inverse():
    overlaps = np.logspace(-9, -4, 30)
    for sigma in (1e-9, 1e-12):
        # above the joint F = F_H(delta - delta_0): 1 - F/F_H(delta) = 1.5 delta_0/delta (1 + O(delta_0/delta)),
        # with delta_0 = sigma/(3 alpha_T) -> 0 as sigma -> 0
        joint = rough_power.transition(R, E, NU, rms_roughness_m=sigma)
        heavy = overlaps[overlaps > 100 * joint["overlap_m"]]
        ratio = rough_power.normal_force(heavy, R, E, NU, rms_roughness_m=sigma) / hertz.normal_force(heavy, R, E, NU)
        assert_allclose(joint["offset_m"], sigma / 0.15, rtol=1e-12)
        assert_allclose(1.0 - ratio, 1.5 * joint["offset_m"] / heavy, rtol=5e-3)
    assert_allclose(rough_power.normal_force(overlaps, R, E, NU, rms_roughness_m=0.0),
                    hertz.normal_force(overlaps, R, E, NU), rtol=1e-15)
    for base in ("hertz", "tatara"):
        force = rough_power.normal_force(overlaps, R, E, NU, R, base)
        assert_allclose(rough_power.overlap_from_force(force, R, E, NU, R, base), overlaps, rtol=1e-13)
        step = overlaps * 1e-6
        numeric = (rough_power.normal_force(overlaps + step, R, E, NU, R, base)
                   - rough_power.normal_force(overlaps - step, R, E, NU, R, base)) / (2 * step)
        assert_allclose(rough_power.normal_stiffness(overlaps, R, E, NU, R, base), numeric, rtol=1e-6)


# ------------------------------------------------------------------------------------------ rough_gt
def test_height_integrals_against_quadrature():
    for order in (0.5, 1.5, 2.5):
        for h in (-5.0, -1.0, 0.0, 1.3, 2.9):
            expected = quad(lambda s: (s - h) ** order * np.exp(-s * s / 2) / np.sqrt(2 * np.pi), h, 3.0,
                            epsabs=0, epsrel=1e-13)[0]
            assert_allclose(rough_gt.height_integral(order, h), expected, rtol=1e-11)
    assert rough_gt.height_integral(1.5, 3.0) == 0.0 and rough_gt.height_integral(1.5, 4.0) == 0.0


def test_gt_light_load_limit_by_hand():
    # Negligible deflection: F = 2 pi R sigma P0 int rho F_{3/2}(z_c - delta + rho^2/2) d rho
    #                          = (4 pi/5) lambda F_{5/2}(z_c - delta)   (units E* sqrt(R) sigma^1.5)
    # and at first touch F_{5/2}(z_c - s) -> phi(z_c) (2/7) s^(7/2).
    lam = float(rough_gt.gt_parameter(R))
    s = np.array([1e-3, 1e-2, 3e-2])
    solved = rough_gt.solve_dimensionless(s, lam)["force"]
    assert_allclose(solved, rough_gt.light_load_force(s, lam), rtol=3e-5)   # ring discretisation ~1e-5
    phi_c = np.exp(-4.5) / np.sqrt(2 * np.pi)
    tiny = np.array([1e-6, 1e-5])
    assert_allclose(rough_gt.light_load_force(tiny, lam), 0.8 * np.pi * lam * phi_c * (2 / 7) * tiny ** 3.5,
                    rtol=3e-5 * 10)
    # through the dimensional kernel (below the table: closed form)
    sigma = SIGMA
    scale = E / (1 - NU ** 2) * np.sqrt(R) * sigma ** 1.5
    overlap = 1e-4 * sigma
    assert_allclose(rough_gt.normal_force(overlap, R, E, NU) / scale,
                    rough_gt.light_load_force(1e-4, lam), rtol=1e-4)
    assert_allclose(_slope(tiny * sigma, rough_gt.normal_force(tiny * sigma, R, E, NU)), 3.5, rtol=1e-4)


def test_gt_table_interpolation_matches_direct_solve():
    lam = float(rough_gt.gt_parameter(R))
    s = np.array([0.0137, 0.5, 2.7, 3.9, 11.1, 77.0, 850.0, 2.2e4])
    direct = rough_gt.solve_dimensionless(s, lam)["force"]
    assert_allclose(rough_gt.table(lam).force(s)[0], direct, rtol=2e-5)


def test_gt_high_load_and_smooth_limits_are_hertz():
    # high load at the default roughness: F/F_H(delta) -> 1, local exponent -> 3/2
    overlaps = SIGMA * np.array([1e2, 1e3, 1e4, 1e5])
    ratio = rough_gt.normal_force(overlaps, R, E, NU) / hertz.normal_force(overlaps, R, E, NU)
    assert np.all(np.diff(ratio) > 0) and np.all(ratio < 1.0)
    assert_allclose(ratio[-1], 1.0, rtol=2e-3)
    local = np.gradient(np.log(rough_gt.normal_force(overlaps, R, E, NU)), np.log(overlaps))
    assert np.all(np.diff(local) < 0) and np.all(local > 1.5)
    assert_allclose(local[-1], 1.5, rtol=1.5e-3)
    # sigma -> 0 at a fixed overlap (1 um): monotone convergence onto Hertz
    overlap = 1e-6
    errors = [abs(float(rough_gt.normal_force(overlap, R, E, NU, rms_roughness_m=s)
                        / hertz.normal_force(overlap, R, E, NU)) - 1.0) for s in (1e-8, 1e-9, 1e-10, 1e-11)]
    assert np.all(np.diff(errors) < 0)
    assert errors[-1] < 1e-3


def test_gt_continuous_everywhere_including_table_ends():
    for s_end in (1e-3, 1e5):
        around = SIGMA * s_end * (1.0 + np.array([-1e-9, 1e-9]))
        force = rough_gt.normal_force(around, R, E, NU)
        stiffness = rough_gt.normal_stiffness(around, R, E, NU)
        assert_allclose(force[0], force[1], rtol=1e-7)
        assert_allclose(stiffness[0], stiffness[1], rtol=3e-4)   # heavy tail: offset frozen (documented)
    overlaps = SIGMA * np.logspace(-4, 5.5, 4000)
    stiffness = rough_gt.normal_stiffness(overlaps, R, E, NU)
    assert np.all(np.diff(rough_gt.normal_force(overlaps, R, E, NU)) > 0) and np.all(np.diff(stiffness) > 0)
    # no jumps: neighbouring values (spacing 0.55 %) differ smoothly
    assert np.max(np.abs(np.diff(np.log(stiffness), 2))) < 1e-3


@pytest.mark.parametrize("base", ["hertz", "tatara"])
def test_gt_inverse_and_tangent(base):
    overlaps = np.logspace(-11, -4, 300)
    for partner in (np.inf, R):
        force = rough_gt.normal_force(overlaps, R, E, NU, partner, base)
        assert_allclose(rough_gt.overlap_from_force(force, R, E, NU, partner, base), overlaps, rtol=1e-10)
        step = overlaps * 1e-6
        numeric = (rough_gt.normal_force(overlaps + step, R, E, NU, partner, base)
                   - rough_gt.normal_force(overlaps - step, R, E, NU, partner, base)) / (2 * step)
        assert_allclose(rough_gt.normal_stiffness(overlaps, R, E, NU, partner, base), numeric, rtol=1e-5)


@pytest.mark.parametrize("roughness", [rough_gt, rough_power])
@pytest.mark.parametrize("base", ["hertz", "tatara"])
def test_scalar_and_2d_inputs_keep_their_shape(roughness, base):
    for overlap in (2e-6, np.full((2, 3), 2e-6)):
        for kernel in (roughness.normal_force, roughness.normal_stiffness, roughness.overlap_from_force):
            out = kernel(overlap, R, E, NU, R, base)
            assert np.shape(out) == np.shape(overlap) and np.all(np.isfinite(out)) and np.all(out > 0)


def test_gt_tatara_composition_adds_the_extensive_term():
    force = np.logspace(-2, 3, 11)
    delta = rough_gt.overlap_from_force(force, R, E, NU, base="tatara")
    assert_allclose(delta, rough_gt.overlap_from_force(force, R, E, NU)
                    + tatara.overlap_from_force(force, R, E, NU) - hertz.overlap_from_force(force, R, E, NU),
                    rtol=1e-13)


def test_gt_roughness_sweep_and_alpha():
    force = np.array([0.1, 1.0, 10.0, 100.0])
    # alpha = sigma R / a0^2 by hand
    a0 = (3 * force * R * (1 - NU ** 2) / (4 * E)) ** (1 / 3)
    assert_allclose(rough_gt.roughness_parameter(force, R, E, NU), SIGMA * R / a0 ** 2, rtol=1e-14)
    previous = None
    for sigma in (0.05e-6, 0.1e-6, 0.25e-6, 0.5e-6, 1.0e-6):
        delta = rough_gt.overlap_from_force(force, R, E, NU, rms_roughness_m=sigma)
        assert np.all(np.isfinite(delta)) and np.all(np.diff(delta) > 0)
        assert np.all(delta > hertz.overlap_from_force(force, R, E, NU))   # rough = more compliant
        if previous is not None:
            assert np.all(delta > previous)                               # rougher = more compliant
        previous = delta


def test_gt_against_power_law_measured_difference():
    # Defaults (sigma_s 0.25 um, beta 50 um, eta 3.2e9 / m^2; p = 2, alpha_T = 0.05), 1 mm grain on a wall.
    # Measured: above the joint (alpha <= 0.05, F >= 34 N) the overlaps agree to 3.4 % and the tangent
    # stiffnesses at equal force to 5.1 % (GT stays softer: its rough layer keeps compressing);
    # at alpha ~ 1 (F ~ 0.3 N) the stiffness differs by ~25 %.
    force = np.logspace(np.log10(34.2), 3, 15)
    d_gt = rough_gt.overlap_from_force(force, R, E, NU)
    d_pw = rough_power.overlap_from_force(force, R, E, NU)
    assert np.max(np.abs(np.log(d_pw / d_gt))) < 0.035
    k_gt = rough_gt.normal_stiffness(d_gt, R, E, NU)
    k_pw = rough_power.normal_stiffness(d_pw, R, E, NU)
    assert np.all(k_gt < k_pw) and np.max(np.abs(np.log(k_pw / k_gt))) < 0.06
    # GJM: at alpha = 0.05 Hertz is good to a few per cent; GT's stiffness there is 5.4 % below Hertz's
    joint = np.array([34.1768])
    k_ratio = rough_gt.normal_stiffness(rough_gt.overlap_from_force(joint, R, E, NU), R, E, NU) / \
        hertz.normal_stiffness(hertz.overlap_from_force(joint, R, E, NU), R, E, NU)
    assert_allclose(k_ratio, 0.946, atol=0.002)
    light = np.array([0.3])
    d_gt, d_pw = rough_gt.overlap_from_force(light, R, E, NU), rough_power.overlap_from_force(light, R, E, NU)
    ratio = rough_power.normal_stiffness(d_pw, R, E, NU) / rough_gt.normal_stiffness(d_gt, R, E, NU)
    assert 0.6 < ratio[0] < 0.9


def test_gt_lambda_interpolation_and_polydisperse_consistency():
    # any lambda is interpolated across node tables: within 1e-6 of its own exact table
    lam = float(rough_gt.gt_parameter(R))
    s = np.logspace(-3, 5, 60)
    value, slope = rough_gt.log_force(s, np.full(s.shape, lam))
    exact, exact_slope = rough_gt.table(lam).force(s)
    assert_allclose(np.exp(value), exact, rtol=2e-6)
    assert_allclose(slope, exact_slope * s / exact, rtol=1e-4, atol=1e-5)
    # a contact's force does not depend on the other contacts of the call
    rng = np.random.default_rng(3)
    radii = rng.uniform(0.5e-3, 1.5e-3, 500)
    partners = np.where(rng.uniform(size=500) < 0.2, np.inf, rng.uniform(0.5e-3, 1.5e-3, 500))
    overlaps = np.exp(rng.uniform(np.log(1e-9), np.log(1e-5), 500))
    together = rough_gt.normal_force(overlaps, radii, E, NU, partners)
    alone = [float(rough_gt.normal_force(o, r, E, NU, p)) for o, r, p in zip(overlaps[:20], radii[:20], partners[:20])]
    assert_allclose(together[:20], alone, rtol=1e-14)
    assert_allclose(rough_gt.overlap_from_force(together, radii, E, NU, partners), overlaps, rtol=1e-10)


def test_gt_influence_matrix_reproduces_hertz_deflection():
    # Hertz pressure p0 sqrt(1 - r^2/a^2) on the unit disc (a = 1, E* = 1) deflects the surface by
    # pi p0 (2 - r^2)/4 inside the contact (Johnson 1985, Sec. 3.4/4.2): the kernel the GT solve uses.
    edges, mids, matrix = rough_gt._unit_influence(160)          # the solver's ring count
    # exact ring averages of the Hertz pressure (p0 = 1)
    pressure = ((1 - edges[:-1] ** 2) ** 1.5 - (1 - edges[1:] ** 2) ** 1.5) / (1.5 * (edges[1:] ** 2 - edges[:-1] ** 2))
    assert_allclose(matrix @ pressure, np.pi * (2 - mids ** 2) / 4, rtol=5e-5)   # measured 2.8e-5, O(N^-2)
    # uniform unit pressure on the whole disc: centre deflection 2 (= 2 p c (1 - nu^2)/E)
    assert_allclose(rough_gt._disc_deflection(np.array([0.0]), np.array([1.0])), 2.0, rtol=1e-14)


def test_shipped_node_tables_match_the_solver():
    # the tables in analysis/contact/data are used only with a matching signature; check one is current
    stored = rough_gt._stored()
    assert stored, "regenerate: python3 -m analysis.contact.rough_gt --write-tables"
    assert set(stored) == set(range(rough_gt.STORED_NODES[0], rough_gt.STORED_NODES[1] + 1))
    node = int(np.floor(np.log10(float(rough_gt.gt_parameter(R))) * rough_gt.LAMBDA_NODES_PER_DECADE))
    fresh = rough_gt._Table(rough_gt.lambda_node(node)).y
    assert_allclose(stored[node], fresh, rtol=0, atol=1e-12)


def test_node_tables_written_elsewhere_round_trip(tmp_path):
    path = rough_gt.write_tables(tmp_path / "tables.npz", nodes=(-30, -30))
    with np.load(path) as data:
        assert str(data["signature"]) == rough_gt.solver_signature()
        assert_allclose(data["log_forces"][0], rough_gt.table(rough_gt.lambda_node(-30)).y, rtol=0, atol=1e-12)
