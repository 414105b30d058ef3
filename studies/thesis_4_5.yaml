# Yin (1997), section 4.5: the influence of suspension parameters, speed and road roughness on the
# highway bus's ride and handling, one parameter at a time about the nominal bus (Table 2.2), with
# the 5-DOF model. The thesis evaluates each variant under a 0.3 g harmonic lateral acceleration, a
# 0.01 m harmonic out-of-phase road and the rough random road at 110 km/h; here the same three
# (the first two as peak frequency responses, the third as the random response from the road
# spectrum and as time-domain simulations over three road seeds). Ranges as the thesis gives them:
# spring rate 350-1050 kN/m (4.5.1), damping 28.12-48.69 kN s/m (4.5.2), tyre vertical stiffness
# 2755-4755 kN/m (4.5.3), sprung mass 13111-15111 kg (4.5.4), speed 70-110 km/h (4.5.5), the
# smooth, medium and rough roads of Table 3.1 (4.5.6); the intermediate values are ours.
# The thesis reports numbers for the roll frequency only: 0.56 Hz at 350 kN/m, 0.92 Hz at
# 1050 kN/m (the tests check them against this study's cases).
#
#     panhard-study studies/thesis_4_5.yaml --csv
name: thesis_4_5
description: Yin 1997 section 4.5, sensitivity of the highway bus (5-DOF)
source: Yin 1997, section 4.5
vehicle: highway_bus
model: {dof: 5}
design: one_at_a_time
vary:
  vehicle.spring_rate_n_per_m: [350000.0, 480000.0, 700000.0, 1050000.0]
  vehicle.damping_n_s_per_m: [28120.0, 32920.0, 40000.0, 48690.0]
  vehicle.tyre_vertical_stiffness_n_per_m: [2755000.0, 3755000.0, 4755000.0]
  vehicle.sprung_mass_kg: [13111.0, 14111.0, 15111.0]
  scenario.road.speed_m_per_s: [19.4444, 25.0, 30.5556]
  scenario.road.class: [smooth, medium, rough]
scenario:
  scenario: random_road
  road.spectrum: thesis
  road.class: rough
  road.speed_m_per_s: 30.5556
  road.record_s: 62.0
seeds: {count: 3}
duration_s: 60.0
metrics:
  - sprung_roll_frequency_hz
  - sprung_bounce_frequency_hz
  - sprung_lateral_frequency_hz
  - sprung_roll_damping_ratio
  - lateral_0_3g_peak_sprung_roll_deg
  - lateral_0_3g_peak_sprung_y_m
  - out_of_phase_10mm_peak_sprung_roll_deg
  - random_sprung_roll_rms_deg
  - random_sprung_ay_rms_m_per_s2
  - random_sprung_az_rms_m_per_s2
  - sim_sprung_roll_rms_deg
  - sim_sprung_ay_rms_m_per_s2
  - sim_peak_abs_ltr
  - sim_iso2631_wk_rms_m_per_s2
  - sim_iso2631_wd_rms_m_per_s2
