# panhard_ros: the three-axle truck of three_axle_truck.yaml with the seeds' load E: both payloads towards a back corner of the bed (seed 002: "towards one of the back corners"),
# the right one, at the lateral place that gives seed 002's static roll of 0.484 deg (Table 4).
# The seeds name two payloads, Ma and Mb (seed 001, Fig. 1), and give neither mass nor size:
# both are assumed, 1000 kg boxes 1.2 m long, 1.0 m wide and 0.8 m high standing on a bed floor
# 1.2 m above the road. Everything else is three_axle_truck.yaml:
#
# the three-axle heavy truck of seeds 001/002 as a full vehicle: the body in heave,
# sway, roll and pitch on a front beam axle and a tandem rear on a walking beam (seed 001, Figs. 1
# and 2), each axle located laterally by lateral springs beside its leaf springs (seed 001: "lateral
# linear springs ... with stiffness strengths and damping coefficients similar to those used for
# the leaf springs"). Table 1 of both papers gives the masses, the pitch inertia, the stiffnesses,
# the dampings and the cg's distances to the axles; every other value is assumed, marked so below
# with the reason. Table 1's stiffnesses and dampings are read per wheel station (each side of each
# axle): load A's static sag is then 43 mm, against seed 002's 24.1 mm, and 86 mm read per axle (half
# of each value a side), so the seeds' figures favour this reading (doc/full_vehicle.md). Without
# payloads (vehicle.payloads empty); the loads A, B and E are three_axle_truck_load_{a,b,e}.yaml.
# ROS 2 parameters file: `ros2 run panhard_ros sim_node --ros-args --params-file <this file>`.
/**:
  ros__parameters:
    vehicle:
      # the axles, front to back; each has its section under axle
      axles: [front, rear1, rear2]
      # walking-beam bogies; each has its section under bogie
      bogies: [tandem]
      # payloads on the bed; each has its section under payload
      payloads: [ma, mb]
      # body mass without payloads [kg]; seeds 001/002, Table 1 (mass of the truck)
      sprung_mass_kg: 7200.0
      # body roll inertia about its cg [kg m^2]; assumed: not in Table 1; 7200 kg x (0.8 m)^2, as heavy_truck.yaml
      sprung_roll_inertia_kg_m2: 4608.0
      # body pitch inertia about its cg [kg m^2]; seeds 001/002, Table 1 (truck pitch moment of inertia)
      sprung_pitch_inertia_kg_m2: 100000.0
      # body inertia tensor element J_xy about its cg [kg m^2]; assumed: 0, a body symmetric about its centre plane
      sprung_roll_pitch_product_kg_m2: 0.0
      # body cg above the road in the design pose [m]; assumed: not in Table 1; 1.3 m, as heavy_truck.yaml
      sprung_cg_height_m: 1.3
      # body cg left of the centre plane [m]; seed 001: 0.12 mm for the symmetric load A, taken as 0
      sprung_cg_lateral_offset_m: 0.0
      # height of the axles' longitudinal links (the pitch moment of a longitudinal acceleration acts about it) [m]; assumed: the axle centres, where leaf springs carry it
      pitch_centre_height_m: 0.5
      # gravitational acceleration [m/s^2]; as the roll-plane vehicles
      gravity_m_per_s2: 9.81
    axle:
      front:
        # ahead of the body's cg [m]; seeds 001/002, Table 1 (distance from front axle to centre of gravity)
        x_m: 3.757
        # axle mass with its wheels [kg]; seeds 001/002, Table 1 (front tire and axle assembly mass)
        unsprung_mass_kg: 353.0
        # axle roll inertia about its cg [kg m^2]; assumed: not in Table 1; 353 kg x (0.75 m)^2, the mass spread over the track
        unsprung_roll_inertia_kg_m2: 198.6
        # spring rate, each side [N/m]; seeds 001/002, Table 1 (K_sf, per wheel station)
        spring_rate_n_per_m: 295300.0
        # damping, each side [N s/m]; seeds 001/002, Table 1 (C_sf, per wheel station)
        damping_n_s_per_m: 2900.0
        # tyre vertical stiffness, each side [N/m]; seeds 001/002, Table 1 (K_Tf)
        tyre_vertical_stiffness_n_per_m: 1100000.0
        # tyre vertical damping, each side [N s/m]; seeds 001/002, Table 1 (C_Tf)
        tyre_vertical_damping_n_s_per_m: 400.0
        # tyre lateral stiffness, each side [N/m]; assumed: not in Table 1; 0.9 x the vertical, the bus tyres' ratio (875.9 / 938.7)
        tyre_lateral_stiffness_n_per_m: 990000.0
        # tyre lateral damping, each side [N s/m]; assumed: not in Table 1; 0, as for the bus
        tyre_lateral_damping_n_s_per_m: 0.0
        # half spring track [m]; assumed: not in Table 1; leaf springs under frame rails about 1 m apart
        half_spring_track_m: 0.5
        # half damper track [m]; assumed: not in Table 1; dampers just outboard of the springs
        half_damper_track_m: 0.55
        # half tyre track [m]; assumed: not in Table 1; a 2.0 m front track of single tyres
        half_tyre_track_m: 1.0
        # axle cg above the road [m]; assumed: not in Table 1; the rolling radius of a 22.5 in truck tyre
        unsprung_cg_height_m: 0.5
        # spring and damper tops above the road [m]; assumed: not in the seeds; the frame rails' underside, 0.4 m above the axle cg
        spring_top_height_m: 0.9
        # road-tyre friction coefficient [-]; assumed: a dry road, as the roll-plane vehicles
        tyre_friction_coefficient: 1.0
        # bump stop clearance from the design pose [m]; assumed: a typical jounce clearance
        bump_stop_clearance_m: 0.05
        # bump stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        bump_stop_stiffness_n_per_m: 0.0
        # rebound stop clearance from the design pose [m]; assumed: a typical rebound clearance
        rebound_stop_clearance_m: 0.05
        # rebound stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        rebound_stop_stiffness_n_per_m: 0.0
        # lateral location [-]; seed 001: lateral springs beside the leaf springs (no Panhard rod)
        lateral_location: lateral_spring
        # height of the lateral springs above the axle cg [m]; assumed: at the spring seats on top of the axle
        rod_above_unsprung_cg_m: 0.15
        # lateral stiffness between axle and body [N/m]; seed 001 (a lateral spring of K_sf beside each leaf spring): 2 x 295.3 kN/m
        lateral_stiffness_n_per_m: 590600.0
        # lateral damping between axle and body [N s/m]; seed 001 (C_sf beside each leaf spring): 2 x 2.9 kN s/m
        lateral_damping_n_s_per_m: 5800.0
      rear1:
        # ahead of the body's cg [m]; seeds 001/002, Table 1 (2.441 m from the rear axle to the cg, read as the tandem's centre) less half an assumed 1.3 m tandem spread
        x_m: -1.791
        # axle mass with its wheels [kg]; seeds 001/002, Table 1 (rear tire and axle assembly mass, per axle)
        unsprung_mass_kg: 653.0
        # axle roll inertia about its cg [kg m^2]; assumed: not in Table 1; 653 kg x (0.75 m)^2
        unsprung_roll_inertia_kg_m2: 367.3
        # spring rate, each side [N/m]; seeds 001/002, Table 1 (K_sr, per wheel station)
        spring_rate_n_per_m: 797300.0
        # damping, each side [N s/m]; seeds 001/002, Table 1 (C_sr, per wheel station)
        damping_n_s_per_m: 5900.0
        # tyre vertical stiffness, each side [N/m]; seeds 001/002, Table 1 (K_Tr, the dual tyres of a wheel station)
        tyre_vertical_stiffness_n_per_m: 2200000.0
        # tyre vertical damping, each side [N s/m]; seeds 001/002, Table 1 (C_Tr)
        tyre_vertical_damping_n_s_per_m: 800.0
        # tyre lateral stiffness, each side [N/m]; assumed: not in Table 1; 0.9 x the vertical
        tyre_lateral_stiffness_n_per_m: 1980000.0
        # tyre lateral damping, each side [N s/m]; assumed: not in Table 1; 0
        tyre_lateral_damping_n_s_per_m: 0.0
        # half spring track [m]; assumed: not in Table 1; as the front
        half_spring_track_m: 0.5
        # half damper track [m]; assumed: not in Table 1; as the front
        half_damper_track_m: 0.55
        # half tyre track [m]; assumed: not in Table 1; 1.8 m between the dual-tyre centres
        half_tyre_track_m: 0.9
        # axle cg above the road [m]; assumed: not in Table 1; as the front
        unsprung_cg_height_m: 0.5
        # spring and damper tops above the road [m]; assumed: not in the seeds; the frame rails' underside, 0.4 m above the axle cg
        spring_top_height_m: 0.9
        # road-tyre friction coefficient [-]; assumed: a dry road, as the roll-plane vehicles
        tyre_friction_coefficient: 1.0
        # bump stop clearance from the design pose [m]; assumed: a typical jounce clearance
        bump_stop_clearance_m: 0.05
        # bump stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        bump_stop_stiffness_n_per_m: 0.0
        # rebound stop clearance from the design pose [m]; assumed: a typical rebound clearance
        rebound_stop_clearance_m: 0.05
        # rebound stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        rebound_stop_stiffness_n_per_m: 0.0
        # lateral location [-]; seed 001: lateral springs beside the leaf springs
        lateral_location: lateral_spring
        # height of the lateral springs above the axle cg [m]; assumed: as the front
        rod_above_unsprung_cg_m: 0.15
        # lateral stiffness between axle and body [N/m]; seed 001: 2 x K_sr = 2 x 797.3 kN/m
        lateral_stiffness_n_per_m: 1594600.0
        # lateral damping between axle and body [N s/m]; seed 001: 2 x C_sr = 2 x 5.9 kN s/m
        lateral_damping_n_s_per_m: 11800.0
      rear2:
        # ahead of the body's cg [m]; seeds 001/002, Table 1 (2.441 m, the tandem's centre) and half an assumed 1.3 m spread behind it
        x_m: -3.091
        # axle mass with its wheels [kg]; seeds 001/002, Table 1 (rear tire and axle assembly mass, per axle)
        unsprung_mass_kg: 653.0
        # axle roll inertia about its cg [kg m^2]; assumed: as rear1
        unsprung_roll_inertia_kg_m2: 367.3
        # spring rate, each side [N/m]; seeds 001/002, Table 1 (K_sr, per wheel station)
        spring_rate_n_per_m: 797300.0
        # damping, each side [N s/m]; seeds 001/002, Table 1 (C_sr, per wheel station)
        damping_n_s_per_m: 5900.0
        # tyre vertical stiffness, each side [N/m]; seeds 001/002, Table 1 (K_Tr)
        tyre_vertical_stiffness_n_per_m: 2200000.0
        # tyre vertical damping, each side [N s/m]; seeds 001/002, Table 1 (C_Tr)
        tyre_vertical_damping_n_s_per_m: 800.0
        # tyre lateral stiffness, each side [N/m]; assumed: as rear1
        tyre_lateral_stiffness_n_per_m: 1980000.0
        # tyre lateral damping, each side [N s/m]; assumed: as rear1
        tyre_lateral_damping_n_s_per_m: 0.0
        # half spring track [m]; assumed: as rear1
        half_spring_track_m: 0.5
        # half damper track [m]; assumed: as rear1
        half_damper_track_m: 0.55
        # half tyre track [m]; assumed: as rear1
        half_tyre_track_m: 0.9
        # axle cg above the road [m]; assumed: as rear1
        unsprung_cg_height_m: 0.5
        # spring and damper tops above the road [m]; assumed: not in the seeds; the frame rails' underside, 0.4 m above the axle cg
        spring_top_height_m: 0.9
        # road-tyre friction coefficient [-]; assumed: a dry road, as the roll-plane vehicles
        tyre_friction_coefficient: 1.0
        # bump stop clearance from the design pose [m]; assumed: a typical jounce clearance
        bump_stop_clearance_m: 0.05
        # bump stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        bump_stop_stiffness_n_per_m: 0.0
        # rebound stop clearance from the design pose [m]; assumed: a typical rebound clearance
        rebound_stop_clearance_m: 0.05
        # rebound stop stiffness, each side [N/m]; assumed: none (the seeds model no stops)
        rebound_stop_stiffness_n_per_m: 0.0
        # lateral location [-]; seed 001: lateral springs beside the leaf springs
        lateral_location: lateral_spring
        # height of the lateral springs above the axle cg [m]; assumed: as rear1
        rod_above_unsprung_cg_m: 0.15
        # lateral stiffness between axle and body [N/m]; seed 001: 2 x K_sr
        lateral_stiffness_n_per_m: 1594600.0
        # lateral damping between axle and body [N s/m]; seed 001: 2 x C_sr
        lateral_damping_n_s_per_m: 11800.0
    bogie:
      tandem:
        # the axles on the walking beam, front then rear; seed 001, Fig. 1 (the tandem on walking beams)
        axles: [rear1, rear2]
        # the beam's pivot ahead of the body's cg [m]; seeds 001/002, Table 1 (2.441 m from the rear axle, read as the tandem's centre)
        pivot_x_m: -2.441
        # the beam's pitch inertia about its pivot [kg m^2]; assumed: not in the seeds; two 100 kg beams 1.3 m long, 2 x m L^2 / 12
        beam_pitch_inertia_kg_m2: 28.2
    payload:
      ma:
        # payload mass [kg]; assumed: not given in the seeds (Ma, Mb), 1 t each
        mass_kg: 1000.0
        # payload cg ahead of the body's cg [m]; assumed: the back of the bed
        x_m: -3.6
        # payload cg left of the centre plane [m]; placed to give seed 002, Table 4's roll of 0.484 deg (doc/full_vehicle.md)
        y_m: -0.3684
        # payload cg above the road [m]; assumed: a 0.8 m box on a bed floor 1.2 m up
        z_m: 1.6
        # payload length along x [m]; assumed: a 1.2 x 1.0 x 0.8 m box
        length_m: 1.2
        # payload width along y [m]; assumed: that box
        width_m: 1.0
        # payload height along z [m]; assumed: that box
        height_m: 0.8
      mb:
        # payload mass [kg]; assumed: not given in the seeds (Ma, Mb), 1 t each
        mass_kg: 1000.0
        # payload cg ahead of the body's cg [m]; assumed: the back of the bed
        x_m: -4.6
        # payload cg left of the centre plane [m]; placed to give seed 002, Table 4's roll of 0.484 deg (doc/full_vehicle.md)
        y_m: -0.3684
        # payload cg above the road [m]; assumed: a 0.8 m box on a bed floor 1.2 m up
        z_m: 1.6
        # payload length along x [m]; assumed: a 1.2 x 1.0 x 0.8 m box
        length_m: 1.2
        # payload width along y [m]; assumed: that box
        width_m: 1.0
        # payload height along z [m]; assumed: that box
        height_m: 0.8
    model:
      # model kind [-]; the linear full vehicle, the only kind a full vehicle has yet
      kind: linear
