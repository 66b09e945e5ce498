# Readers and importers (lib/formats): CSV reader, dataset reader, PX4/NMEA/detections importers,
# ULog, the output policy. Linked against ffibvs_formats alone: no simulator, no SUNDIALS.
ffibvs_add_test(test_formats SOURCES dataset_reader_test.cpp importers_test.cpp nmea_test.cpp ulog_test.cpp
                output_dir_test.cpp LIBS ffibvs_formats)
target_compile_definitions(test_formats PRIVATE FFIBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
