"""
Figures reported by Yin (1997) for the candidate highway bus, the physics acceptance test.

Source: Q. Yin, An Analytical Investigation of a Panhard Rod Restraint for Beam-Axle Vehicle
Suspensions, MASc thesis, Concordia University, 1997: Table 4.1 (free vibration), sections 2.4 and
2.5.2 (kinetostatics), 4.3.1 (0.3 g harmonic lateral acceleration) and 4.5 (sensitivity). Angles in
degrees and forces in kN as the thesis prints them; SI elsewhere.
"""

# Table 4.1: damped natural frequencies (Hz) of the five low modes, 9-DOF and 5-DOF models.
TABLE_4_1_HZ = {
    'sprung_roll': (0.6581, 0.6583),
    'sprung_bounce': (1.2328, 1.2524),
    'sprung_lateral': (3.0711, 3.0753),
    'unsprung_vertical': (7.3506, 7.3584),
    'unsprung_roll': (8.4469, 8.4684),
}
TABLE_4_1_MODELS_AGREE_PERCENT = 1.32

# Section 4.5: sprung roll frequency (Hz) against suspension spring rate (N/m, each side).
ROLL_FREQUENCY_VS_SPRING_RATE_HZ = {350e3: 0.56, 1050e3: 0.92}

# Section 2.4, alpha_0 = 0, psi = 0, |F| = 44.5 kN. Keys: F toward the rod's axle-end joint E
# (REP 103 F_y = -44.5 kN with E on the right) and toward the body-end joint S (+44.5 kN).
KINETOSTATICS_FORCE_N = 44.5e3
KINETOSTATICS = {
    'toward_E': {
        'sprung_roll_deg': 3.893,
        'rod_angle_deg': 2.087,
        'roll_stiffness_knm_per_rad': 493.0,
        'roll_centre_below_cg_m': 0.608,
        'cg_lateral_shift_m': 0.042,
    },
    'toward_S': {
        'sprung_roll_deg': -4.122,
        'rod_angle_deg': -1.932,
        'roll_stiffness_knm_per_rad': 468.0,
        'roll_centre_below_cg_m': 0.635,
        'cg_lateral_shift_m': 0.045,
    },
}
CG_HEIGHT_ABOVE_AXLE_M = (0.720, 0.721)  # at rest, and under either load
AXLE_ROLL_3_DEG_ADDS_SPRUNG_ROLL_DEG = 3.6  # section 2.5.2

# Section 4.3.1: response to a harmonic lateral acceleration of 0.3 g.
LATERAL_ACCELERATION_G = 0.3
HARMONIC_LATERAL = {
    'static_sprung_roll_deg': 3.4,
    'static_sprung_lateral_m': 0.05,
    'static_unsprung_lateral_m': 0.01,
    'peak_sprung_roll_deg': 12.6,
    'peak_sprung_roll_frequency_hz': 0.67,
    'peak_sprung_lateral_m': 0.14,
    'sprung_roll_below_0_5_hz_deg': 7.2,
    'unsprung_roll_below_0_5_hz_deg': 0.4,
    'peak_unsprung_roll_deg': 1.4,
    'peak_unsprung_roll_frequency_hz': 3.1,
}
