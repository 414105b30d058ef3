# panhard_ros: the three-axle heavy truck of seeds 001/002 (Table 1 of both papers), lumped into one
# roll plane the way Yin (1997) lumps the bus: the whole sprung mass over one composite axle whose
# springs, dampers and tyres are the sums over the front axle and the two tandem rear axles, each
# side. Table 1 gives masses, stiffnesses and dampings only; every other value is assumed, marked so
# below with the reason. Table 1's stiffnesses and dampings are read as per wheel station: that
# gives a bounce frequency of 3.2 Hz, near the 3.5 Hz the papers report for the sprung mass's
# vertical vibration (per axle would give 2.2 Hz). The papers' vehicle has no Panhard rod (its leaf
# springs locate the axles laterally); the rod here stands in for that lateral location.
# ROS 2 parameters file: `ros2 run panhard_ros sim_node --ros-args --params-file <this file>`.
/**:
  ros__parameters:
    vehicle:
      # sprung mass [kg]; seeds 001/002, Table 1 (mass of the truck)
      sprung_mass_kg: 7200.0
      # composite axle mass: front 353 + 2 x rear 653 (tandem) [kg]; seeds 001/002, Table 1 (rear value taken per axle)
      unsprung_mass_kg: 1659.0
      # sprung roll inertia about its cg [kg m^2]; assumed: not in Table 1; 7200 kg x (0.8 m)^2, a roll radius of gyration of a third of a 2.5 m body width
      sprung_roll_inertia_kg_m2: 4608.0
      # axle roll inertia about its cg [kg m^2]; assumed: not in Table 1; 1659 kg x (0.75 m)^2, the axle mass spread over the track
      unsprung_roll_inertia_kg_m2: 933.2
      # suspension spring rate, each side: 295.3 + 2 x 797.3 kN/m [N/m]; seeds 001/002, Table 1 (per wheel station)
      spring_rate_n_per_m: 1889900.0
      # suspension damping, each side: 2.9 + 2 x 5.9 kN s/m [N s/m]; seeds 001/002, Table 1 (per wheel station)
      damping_n_s_per_m: 14700.0
      # tyre vertical stiffness, each side: 1100 + 2 x 2200 kN/m [N/m]; seeds 001/002, Table 1 (per wheel station)
      tyre_vertical_stiffness_n_per_m: 5500000.0
      # tyre vertical damping, each side: 0.4 + 2 x 0.8 kN s/m [N s/m]; seeds 001/002, Table 1 (per wheel station)
      tyre_vertical_damping_n_s_per_m: 2000.0
      # tyre lateral stiffness, each side [N/m]; assumed: not in Table 1; 0.9 x the vertical, the bus tyres' ratio (875.9 / 938.7)
      tyre_lateral_stiffness_n_per_m: 5130000.0
      # tyre lateral damping, each side [N s/m]; assumed: not in Table 1; 0, as for the bus
      tyre_lateral_damping_n_s_per_m: 0.0
      # road-tyre friction coefficient: a tyre's lateral force is at most this times its elastic load (k_t times its compression), beyond it the tyre slides sideways (nonlinear model; 0: no limit, the tyres grip as the thesis's do) [-]; assumed: a dry road, 0.8-1.0 for truck tyres; the thesis has no limit. At 1.0 no shipped vehicle's outer tyre slides before its inner wheel lifts (0.75-0.88 g)
      tyre_friction_coefficient: 1.0
      # spring compression beyond its static length at which the bump stop engages (nonlinear model) [m]; assumed: a typical jounce clearance
      bump_stop_clearance_m: 0.05
      # bump stop stiffness, each side (nonlinear model; 0: no stop) [N/m]; user: none on the thesis's vehicle
      bump_stop_stiffness_n_per_m: 0.0
      # spring extension beyond its static length at which the rebound stop engages (nonlinear model) [m]; assumed: a typical rebound clearance
      rebound_stop_clearance_m: 0.05
      # rebound stop stiffness, each side (nonlinear model; 0: no stop) [N/m]; user: none on the thesis's vehicle
      rebound_stop_stiffness_n_per_m: 0.0
      # spring table, compression from the static length (+ bump) and force beyond the static load (nonlinear model; empty: the linear spring) [m, N]; user: none in seeds 001/002 (linear elements)
      spring_table_compression_m: []
      # (see spring_table_compression_m); user: none in seeds 001/002
      spring_table_force_n: []
      # damper table, compression velocity (+ bump) and force (nonlinear model; empty: the linear damper) [m/s, N]; user: none in seeds 001/002
      damper_table_velocity_m_per_s: []
      # (see damper_table_velocity_m_per_s); user: none in seeds 001/002
      damper_table_force_n: []
      # bump stop table, penetration beyond its clearance and force (nonlinear model; empty: bump_stop_stiffness_n_per_m) [m, N]; user: none in seeds 001/002
      bump_stop_table_penetration_m: []
      # (see bump_stop_table_penetration_m); user: none in seeds 001/002
      bump_stop_table_force_n: []
      # rebound stop table, penetration beyond its clearance and pull (nonlinear model; empty: rebound_stop_stiffness_n_per_m) [m, N]; user: none in seeds 001/002
      rebound_stop_table_penetration_m: []
      # (see rebound_stop_table_penetration_m); user: none in seeds 001/002
      rebound_stop_table_force_n: []
      # half spring track a_s [m]; assumed: not in Table 1; leaf springs under frame rails about 1 m apart
      half_spring_track_m: 0.5
      # half damper track a_d [m]; assumed: not in Table 1; dampers just outboard of the springs
      half_damper_track_m: 0.55
      # half tyre track b [m]; assumed: not in Table 1; 1.8 m between the dual-tyre centres of a 2.5 m wide truck
      half_tyre_track_m: 0.9
      # axle cg height above ground R_0 [m]; assumed: not in Table 1; the rolling radius of a 22.5 in truck tyre
      unsprung_cg_height_m: 0.5
      # sprung cg above the rod's body-end joint S: H (the rod's centre only when level) [m]; assumed: not in Table 1; puts the laden cg 1.3 m above the road
      sprung_cg_above_rod_m: 0.7
      # rod's axle-end joint E above the axle cg: h (= d_2; the rod's centre only when level) [m]; assumed: as the bus (Yin 1997, Table 2.2)
      rod_above_unsprung_cg_m: 0.1
      # lateral distance of the rod axle-end joint E from the axle cg e [m]; assumed: a 0.7 m rod, inside the 1 m spring track
      rod_axle_half_track_m: 0.35
      # lateral distance of the rod body-end joint S from the sprung cg's axis c [m]; assumed: as e
      rod_body_half_track_m: 0.35
      # angle of the rod (length e + c along it) from horizontal: S lies (e + c) sin a above E and the axle s (e + c)(1 - cos a) off the body's axis, on S's side [rad]; assumed: horizontal, as the bus
      rod_installation_angle_rad: 0.0
      # side (REP 103) of the rod axle-end joint E [-]; assumed: as the bus
      rod_axle_end_side: 'right'
      # sprung cg above the spring-top plane h_s (kinetostatic model only) [m]; assumed: as the bus
      sprung_cg_above_base_m: 0.2
      # lateral offset of the sprung cg, + to the left [m]; seeds 001/002: 0.12 mm for the symmetric loading A, taken as 0
      sprung_cg_lateral_offset_m: 0.0
      # Panhard rod mass (9-DOF only) [kg]; assumed: a 0.7 m x 40 mm steel bar
      rod_mass_kg: 7.0
      # Panhard rod roll inertia about its centre (9-DOF only) [kg m^2]; assumed: m L^2 / 12 of that rod
      rod_roll_inertia_kg_m2: 0.2858
      # radial stiffness of each rod bushing (9-DOF only) [N/m]; assumed: as the bus
      bushing_stiffness_n_per_m: 500000000.0
      # radial damping of each rod bushing (9-DOF only) [N s/m]; assumed: as the bus
      bushing_damping_n_s_per_m: 5000.0
      # gravitational acceleration [m/s^2]; as the bus (Yin 1997)
      gravity_m_per_s2: 9.81
    model:
      # roll-plane model: 5 (rigid massless rod) or 9 (rod mass, bushings)
      dof: 5
      # include -m_s g H of the sprung mass rolling about a roll centre below its cg
      overturning_moment: false
