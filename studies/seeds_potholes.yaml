# Seeds 001 and 002: their three-axle truck under the asymmetric loads A, B and E, over potholes
# under the wheels of the excitation patterns I (every wheel), III (the rear tandem's) and V (the
# front left and the left rear wheels), 25 mm deep at 60 and 80 km/h and 50 mm at 60 km/h (seed
# 002, Table 2 of forcing functions: their time windows). The seeds ran AI, AIII, AV, BI, BIII,
# BV, EI, EIII and EV at 25 mm and 60 km/h (seed 001) and these at all three potholes (seed 002)
# in SIMWISE 4D; here the linear full vehicle (doc/full_vehicle.md) runs all 27.
#
#     panhard-study studies/seeds_potholes.yaml --csv
name: seeds_potholes
kind: full_vehicle_potholes
description: seeds 001/002, the truck's loads x excitation patterns x potholes
source: seeds 001 (section 4) and 002 (section IV, Tables 2-4)
vehicles: [three_axle_truck_load_a, three_axle_truck_load_b, three_axle_truck_load_e]
patterns: [I, III, V]
potholes: [w25_60, w25_80, w50_60]
duration_s: 25.0
