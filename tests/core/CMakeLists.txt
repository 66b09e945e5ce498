# core: header-only conventions (frames, geodesy).
ffibvs_add_test(test_core SOURCES geodesy_test.cpp LIBS ffibvs_core)
