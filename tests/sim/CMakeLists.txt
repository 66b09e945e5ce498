# Ship motion model B: CVODE wrapper, wave spectra / irregular seas, heave-roll-pitch dynamics.
ffibvs_add_test(test_sim_cvode SOURCES cvode_integrator_test.cpp serial_vector_ops_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_waves SOURCES waves_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_ship_dynamics SOURCES ship_dynamics_test.cpp LIBS ffibvs_sim)

# The lead's tests of model A, sensors (link the full simulation library).
ffibvs_add_test(test_sim_ship_motion SOURCES ship_motion_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_sensors SOURCES sensors_test.cpp LIBS ffibvs_sim)

# The closed-loop simulator: quadrotor, world (plant, sensors, closed loop), Monte Carlo.
ffibvs_add_test(test_sim_quadrotor SOURCES quadrotor_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_world SOURCES world_test.cpp LIBS ffibvs_sim)
