"""
Figures seeds 001 and 002 report for their three-axle truck (SIMWISE 4D, 18 and 24 DOF).

Sources: seed 001, "Effects of general asymmetries on the road vehicle lateral vibration"
(section 4 and its Table 3); seed 002, "Effects of general asymmetries on heavy vehicles vertical
displacement dynamics responses" (section IV, Tables 3 and 4). Their axes are SIMWISE's: X
longitudinal, Y vertical, Z transverse; Rx the roll. Lengths in mm and angles in degrees, as
printed.
"""

# Seed 002, Table 3: the chassis's static equilibrium position (COM), mm: X, Y (vertical),
# Z (transverse), for the loads A, B and E.
TABLE_3_COM_MM = {
    'a': (-0.198, -24.1, 0.00148),
    'b': (-0.208, -24.2, 5.19),
    'e': (-0.775, -23.4, 2.59),
}
# Seed 002, Table 4: the chassis's static equilibrium orientation, deg: Rx (roll), Ry, Rz.
TABLE_4_ORIENTATION_DEG = {
    'a': (-0.0015, 0.000185, 0.0216),
    'b': (0.969, 0.00268, 0.0226),
    'e': (0.484, 0.00173, 0.0862),
}
# Seed 001, section 4: the frequencies of the sprung mass's lateral response to excitation I, Hz.
LATERAL_RESPONSE_HZ = {'a': (1.75, 3.15), 'b': (3.50, 5.61, 8.06), 'e': (3.50, 5.61, 8.06)}
# Seed 001, Table 3: and to excitation V, Hz, per load.
LATERAL_RESPONSE_V_HZ = {'a': (3.50, 5.26), 'b': (3.50, 4.56, 5.61), 'e': (3.50, 4.56, 5.61)}
# Seed 002, section IV: the sprung mass's vertical response, load A, excitation I, Hz (the paper
# reads them as the rear axles, the sprung mass and the front axle).
VERTICAL_RESPONSE_HZ = (5.1, 7.7, 11.9)
