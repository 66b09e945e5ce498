ffibvs_add_test(test_pad SOURCES pad_layout_test.cpp LIBS ffibvs_pad)
