# ffibvs_formats: the measurement and log formats (docs/log-format.md, docs/import.md,
# docs/ulog.md): the CSV reader, the dataset columns, the dataset reader, the NMEA / PX4 / ULog /
# detections importers and the stream writers, the verbs' output policy. It needs the landing
# stack's measurement types (lib/stack) and nothing of the simulator: it comes before sim in
# FFIBVS_MODULES, so linking ffibvs_sim (and SUNDIALS) here fails the configure.
find_package(nlohmann_json REQUIRED)
add_library(ffibvs_formats STATIC csv_reader.cpp dataset_reader.cpp importers.cpp output_dir.cpp ulog.cpp)
target_link_libraries(ffibvs_formats PUBLIC ffibvs_core ffibvs_stack
                      PRIVATE nlohmann_json::nlohmann_json)
