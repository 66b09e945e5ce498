# Ship motion model B: CVODE wrapper, wave spectra / irregular seas, heave-roll-pitch dynamics.
ffibvs_add_test(test_sim_cvode SOURCES cvode_integrator_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_waves SOURCES waves_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_ship_dynamics SOURCES ship_dynamics_test.cpp LIBS ffibvs_sim)

# The lead's tests of model A, sensors (link the full simulation library).
ffibvs_add_test(test_sim_ship_motion SOURCES ship_motion_test.cpp LIBS ffibvs_sim)
ffibvs_add_test(test_sim_sensors SOURCES sensors_test.cpp LIBS ffibvs_sim)
