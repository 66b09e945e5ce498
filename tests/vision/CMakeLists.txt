# The vision front end: pad printing and bands, renderer, detector, image/CSV files, and the
# command-line verbs pad, bands and detect.
ffibvs_add_test(test_vision_pad SOURCES pad_print_test.cpp bands_test.cpp LIBS ffibvs_vision ffibvs_io)
ffibvs_add_test(test_vision_render SOURCES renderer_test.cpp LIBS ffibvs_vision ffibvs_sim)
ffibvs_add_test(test_vision_detect SOURCES detector_test.cpp LIBS ffibvs_vision)
ffibvs_add_test(test_vision_sequence SOURCES sequence_test.cpp LIBS ffibvs_vision)
ffibvs_add_test(test_vision_io SOURCES vision_io_test.cpp LIBS ffibvs_vision ffibvs_io)
ffibvs_add_test(test_vision_camera SOURCES image_camera_test.cpp LIBS ffibvs_vision ffibvs_sim)

# Command line: ffibvs pad / bands / detect, exit codes and messages naming the file or the key.
set(_ff $<TARGET_FILE:ffibvs>)
set(_vdata ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(_vout ${CMAKE_CURRENT_BINARY_DIR}/cli)
set(_cfg ${PROJECT_SOURCE_DIR}/configs/default.toml)
# A fresh output directory for every run (the verbs refuse to overwrite without --force).
add_test(NAME Cli.Vision.MakeOutputDir COMMAND sh -c "rm -rf \"$0\" && mkdir -p \"$0/small\"" ${_vout})
set_tests_properties(Cli.Vision.MakeOutputDir PROPERTIES FIXTURES_SETUP vision_out)
# ffibvs_vision_cli(<name> <exit code> <regex> <args...>)
function(ffibvs_vision_cli name code regex)
  string(JOIN "|" args ${ARGN})
  add_test(NAME Cli.Vision.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${_ff}|${args}" -DEXPECT_EXIT=${code} "-DEXPECT_REGEX=${regex}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(Cli.Vision.${name} PROPERTIES FIXTURES_REQUIRED vision_out)
endfunction()

ffibvs_vision_cli(Pad.Png 0 "board 2.900 x 2.900 m.*layout: .*pad.toml.*level 3 from 4.00 m down to 1.50 m: covered"
                  pad --config ${_cfg} --out ${_vout}/pad.png --dpi 10)
ffibvs_vision_cli(Pad.Pdf 0 "pad.pdf \\(vector PDF, 1 page\\)" pad --config ${_cfg} --out ${_vout}/pad.pdf
                  --layout ${_vout}/pad_pdf.toml)
ffibvs_vision_cli(Pad.Scaled 0 "board 0.500 x 0.500 m" pad --config ${_cfg} --out ${_vout}/desk.pdf --size-m 0.5)
ffibvs_vision_cli(Pad.BadExtension 2 "--out = \"[^\"]*pad.jpg\": allowed a file name ending in .png or .pdf"
                  pad --config ${_cfg} --out ${_vout}/pad.jpg)
ffibvs_vision_cli(Pad.DuplicateIds 2 "bad_duplicate_ids.toml:[0-9]+: pad\\.tags\\[3\\]\\.id = 1"
                  pad --config ${_vdata}/bad_duplicate_ids.toml --out ${_vout}/x.png)
ffibvs_vision_cli(Pad.OverlappingTags 2 "bad_overlapping_tags.toml:[0-9]+: pad\\.tags\\[8\\]\\.centre_D_m"
                  pad --config ${_vdata}/bad_overlapping_tags.toml --out ${_vout}/x.png)
ffibvs_vision_cli(Bands.Default 0 "level 2 from 7.00 m down to 4.00 m: covered" bands --config ${_cfg})
# The detection-rate curve and the accuracy table on 2 x 2 rendered views (both detectors).
ffibvs_vision_cli(Bands.Curve 0 "curve: .*curve.csv.*accuracy: .*acc.csv"
                  bands --config ${_cfg} --curve ${_vout}/curve.csv --accuracy ${_vout}/acc.csv --heights 2:4:2
                  --views 2 --detector both)
# A malformed --heights is refused naming the option (it used to escape as "error: stod", exit 1).
ffibvs_vision_cli(Bands.BadHeights 2 "--heights = 5,abc: allowed a:b:n or a comma list"
                  bands --config ${_cfg} --curve ${_vout}/bad_heights.csv --heights 5,abc)
ffibvs_vision_cli(Bands.ProposedPad 0 "2    0.250 .* 10.26" bands --config ${_vdata}/proposed_pad.toml)
ffibvs_vision_cli(Detect.UnreadableImage 2 "unreadable/frame0.png: cannot read as an image"
                  detect --config ${_cfg} --images ${_vdata}/unreadable --times ${_vdata}/unreadable/times.csv
                  --out ${_vout}/d.csv --force)
ffibvs_vision_cli(Detect.MissingTimestamp 2 "two_images/b.png: no timestamp in .*times_one_row.csv"
                  detect --config ${_cfg} --images ${_vdata}/two_images --times ${_vdata}/two_images/times_one_row.csv
                  --out ${_vout}/d.csv --force)
ffibvs_vision_cli(Detect.EmptyTimestamp 2 "times_empty_value.csv:3: t_s: missing"
                  detect --config ${_cfg} --images ${_vdata}/two_images
                  --times ${_vdata}/two_images/times_empty_value.csv --out ${_vout}/d.csv --force)
ffibvs_vision_cli(Detect.NoSuchImages 2 "/nonexistent/frames: no such image directory or video"
                  detect --config ${_cfg} --images /nonexistent/frames --times ${_vdata}/unreadable/times.csv
                  --out ${_vout}/d.csv --force)
ffibvs_vision_cli(Detect.BadLayout 2 "bad_duplicate_ids.toml:[0-9]+: pad\\.tags\\[3\\]\\.id"
                  detect --config ${_vdata}/bad_duplicate_ids.toml --images ${_vdata}/unreadable
                  --times ${_vdata}/unreadable/times.csv --out ${_vout}/d.csv --force)
# A wrongly sized image: a small PNG of the pad, made by `ffibvs pad`.
ffibvs_vision_cli(Detect.MakeSmallImage 0 "pad: " pad --config ${_cfg} --out ${_vout}/small/frame.png --dpi 5)
add_test(NAME Cli.Vision.Detect.MakeSmallImageTimes
         COMMAND ${CMAKE_COMMAND} -E copy ${_vdata}/unreadable/times.csv ${_vout}/small/times.csv)
set_tests_properties(Cli.Vision.Detect.MakeSmallImage PROPERTIES FIXTURES_SETUP vision_small_image)
set_tests_properties(Cli.Vision.Detect.MakeSmallImageTimes PROPERTIES FIXTURES_SETUP vision_small_image
                     FIXTURES_REQUIRED vision_out)
ffibvs_vision_cli(Detect.WrongSize 2 "small/frame.png: image 571x571 px, expected 2048x1536 px"
                  detect --config ${_cfg} --images ${_vout}/small --times ${_vout}/small/times.csv --out ${_vout}/d.csv --force)
set_tests_properties(Cli.Vision.Detect.WrongSize PROPERTIES FIXTURES_REQUIRED "vision_out;vision_small_image")

# The image-level closed loop: 2 s of `ffibvs sim --camera images` above the pad (20 rendered and
# detected frames); and an unknown --camera value.
add_test(NAME Cli.Vision.Sim.MakeConfig
         COMMAND ${CMAKE_COMMAND} "-DIN=${_cfg}|${_vdata}/sim_images_world.toml" -DOUT=${_vout}/sim_images.toml
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cat_files.cmake)
set_tests_properties(Cli.Vision.Sim.MakeConfig PROPERTIES FIXTURES_SETUP vision_sim_config FIXTURES_REQUIRED vision_out)
ffibvs_vision_cli(Sim.Images 0 "runs 1, .*timeouts 1"
                  sim --config ${_vout}/sim_images.toml --out ${_vout}/sim_images --runs 1 --record 1 --force --camera images)
set_tests_properties(Cli.Vision.Sim.Images PROPERTIES FIXTURES_REQUIRED "vision_out;vision_sim_config")
ffibvs_vision_cli(Sim.BadCamera 2 "--camera: pictures not in \\{features,images\\}"
                  sim --config ${_cfg} --out ${_vout}/sim_bad --camera pictures)
