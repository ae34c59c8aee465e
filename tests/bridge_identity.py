"""The per-bridge stress identity of physics-reference 7.1-7.2, shared by the capillary tests.

For a bridge between spheres of radii r1, r2 (filling angles d1, d2 [rad], contact angle theta,
suction s, surface tension gamma), the mu-UNSAT terms s (V + A1 + A2) + gamma (B1' + B2' + N),
written here from section 7.1 independently of the code under test: the lateral
(11) component vanishes and the axial (33) one equals F (R1 + R2 + D).
"""

import math


def mu_unsat_components(d1, d2, volume, nn11, nn33, r1, r2, s, gamma, theta):
    """(11-component, 33-component) of the per-bridge terms; nn11, nn33 are the liquid-gas
    area tensor's components (about the bridge axis, 3)."""

    def a_mat(al, r):  # the sphere's wetted cap: (A_11, A_33)
        omc = 1 - math.cos(al)
        return (
            math.pi * r**3 / 3 * omc**2 * (2 + math.cos(al)),
            2 * math.pi * r**3 / 3 * (1 - math.cos(al) ** 3),
        )

    def b_mat(al, r):  # the contact line's tension with the contact angle: (B'_11, B'_33)
        return (
            -math.pi * r**2 * math.sin(al) ** 2 * math.cos(al + theta),
            math.pi * r**2 * math.sin(2 * al) * math.sin(al + theta),
        )

    a1, a2, b1, b2 = a_mat(d1, r1), a_mat(d2, r2), b_mat(d1, r1), b_mat(d2, r2)
    c11 = s * (volume + a1[0] + a2[0]) + gamma * (b1[0] + b2[0] + nn11 + nn33)
    c33 = s * (volume + a1[1] + a2[1]) + gamma * (b1[1] + b2[1] + 2 * nn11)
    return c11, c33
