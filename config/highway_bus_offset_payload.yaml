# panhard_ros: the highway bus of highway_bus.yaml with an asymmetric payload (assumed; the thesis's bus is
# symmetric): 1400 kg of passengers and luggage, a tenth of the sprung mass, 0.5 m left of the centreline
# shift the sprung cg 1400 x 0.5 / 14111 = 0.0496 m to the left. The mass itself is left as the thesis's,
# so that only the offset differs from highway_bus.yaml. Everything else is highway_bus.yaml:
#
# the candidate highway bus of Yin (1997), Tables 2.1 and 2.2, lumped in the roll plane.
# ROS 2 parameters file: `ros2 run panhard_ros sim_node --ros-args --params-file <this file>`;
# the physics library reads the same file (panhard_ros.physics.parameters.load). SI units, REP 103.
/**:
  ros__parameters:
    vehicle:
      # sprung mass [kg]; Yin 1997, Table 2.2
      sprung_mass_kg: 14111.0
      # composite (front, drive, tag) axle mass [kg]; Yin 1997, Table 2.2
      unsprung_mass_kg: 3616.0
      # sprung roll inertia about its cg [kg m^2]; Yin 1997, Table 2.2
      sprung_roll_inertia_kg_m2: 19300.0
      # axle roll inertia about its cg [kg m^2]; Yin 1997, Table 2.2
      unsprung_roll_inertia_kg_m2: 3814.0
      # suspension spring rate, each side [N/m]; Yin 1997, Table 2.2
      spring_rate_n_per_m: 480000.0
      # suspension damping, each side (4 x 8230) [N s/m]; Yin 1997, Table 2.1
      damping_n_s_per_m: 32920.0
      # tyre vertical stiffness, each side (4 x 938.7 kN/m) [N/m]; Yin 1997, Table 2.2
      tyre_vertical_stiffness_n_per_m: 3755000.0
      # tyre vertical damping, each side [N s/m]; estimated: not legible in the thesis, taken as 0
      tyre_vertical_damping_n_s_per_m: 0.0
      # tyre lateral stiffness, each side (4 x 875.9 kN/m) [N/m]; Yin 1997, Table 2.2
      tyre_lateral_stiffness_n_per_m: 3504000.0
      # tyre lateral damping, each side [N s/m]; estimated: not legible in the thesis, taken as 0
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
      # spring table, compression from the static length (+ bump) and force beyond the static load (nonlinear model; empty: the linear spring) [m, N]; user: none on the thesis's vehicle (steel springs, linear)
      spring_table_compression_m: []
      # (see spring_table_compression_m); user: none on the thesis's vehicle
      spring_table_force_n: []
      # damper table, compression velocity (+ bump) and force (nonlinear model; empty: the linear damper) [m/s, N]; user: none on the thesis's vehicle
      damper_table_velocity_m_per_s: []
      # (see damper_table_velocity_m_per_s); user: none on the thesis's vehicle
      damper_table_force_n: []
      # bump stop table, penetration beyond its clearance and force (nonlinear model; empty: bump_stop_stiffness_n_per_m) [m, N]; user: none on the thesis's vehicle
      bump_stop_table_penetration_m: []
      # (see bump_stop_table_penetration_m); user: none on the thesis's vehicle
      bump_stop_table_force_n: []
      # rebound stop table, penetration beyond its clearance and pull (nonlinear model; empty: rebound_stop_stiffness_n_per_m) [m, N]; user: none on the thesis's vehicle
      rebound_stop_table_penetration_m: []
      # (see rebound_stop_table_penetration_m); user: none on the thesis's vehicle
      rebound_stop_table_force_n: []
      # half spring track a_s [m]; Yin 1997, Table 2.2
      half_spring_track_m: 0.7
      # half damper track a_d [m]; estimated: not legible; 0.75 m reproduces the reported response peaks
      half_damper_track_m: 0.75
      # half tyre track b [m]; Yin 1997, Table 2.2
      half_tyre_track_m: 1.03
      # axle cg height above ground R_0 [m]; Yin 1997, Table 2.2
      unsprung_cg_height_m: 0.5
      # sprung cg above the rod's body-end joint S: H (the rod's centre only when level) [m]; Yin 1997, Table 2.2
      sprung_cg_above_rod_m: 0.62
      # rod's axle-end joint E above the axle cg: h (= d_2; the rod's centre only when level) [m]; Yin 1997, Table 2.2
      rod_above_unsprung_cg_m: 0.1
      # lateral distance of the rod axle-end joint E from the axle cg e [m]; Yin 1997, Table 2.2
      rod_axle_half_track_m: 0.4
      # lateral distance of the rod body-end joint S from the sprung cg's axis c [m]; Yin 1997, Table 2.2
      rod_body_half_track_m: 0.4
      # angle of the rod (length e + c along it) from horizontal: S lies (e + c) sin a above E and the axle s (e + c)(1 - cos a) off the body's axis, on S's side [rad]; Yin 1997, ch. 2 (0 nominal, -3..+3 deg studied)
      rod_installation_angle_rad: 0.0
      # side (REP 103) of the rod axle-end joint E; "left" mirrors the vehicle [-]; Yin 1997, Fig. 2.3 (E at -X, i.e. on the right)
      rod_axle_end_side: 'right'
      # sprung cg above the spring-top plane h_s (kinetostatic model only) [m]; Yin 1997, ch. 2, checked against section 2.4
      sprung_cg_above_base_m: 0.2
      # lateral offset of the sprung cg (asymmetric payload), + to the left [m]; assumed: 1400 kg 0.5 m to the left
      sprung_cg_lateral_offset_m: 0.0496
      # Panhard rod mass (9-DOF only) [kg]; estimated: steel bar 0.8 m x 40 mm (thesis: < 0.06 % of sprung mass)
      rod_mass_kg: 8.0
      # Panhard rod roll inertia about its centre (9-DOF only) [kg m^2]; estimated: m L^2 / 12 of the rod above
      rod_roll_inertia_kg_m2: 0.4267
      # radial stiffness of each rod bushing (9-DOF only) [N/m]; estimated: thesis says "extremely stiff"; 500 kN/mm puts the 9-DOF lateral mode within 1 % of the 5-DOF (thesis: the models agree within 1.32 %)
      bushing_stiffness_n_per_m: 500000000.0
      # radial damping of each rod bushing (9-DOF only) [N s/m]; estimated: not legible; rubber bushing, loss factor about 0.1 at 100 Hz
      bushing_damping_n_s_per_m: 5000.0
      # gravitational acceleration [m/s^2]; Yin 1997
      gravity_m_per_s2: 9.81
    model:
      # roll-plane model: 5 (rigid massless rod) or 9 (rod mass, bushings)
      dof: 5
      # include -m_s g H of the sprung mass rolling about a roll centre below its cg
      overturning_moment: false
