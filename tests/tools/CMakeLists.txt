# Command-line behaviour of build/bin/ffibvs: exit codes and messages.
set(_ff $<TARGET_FILE:ffibvs>)
set(_data ${CMAKE_CURRENT_SOURCE_DIR}/../data)
add_test(NAME Cli.HelpListsVerbs COMMAND ${_ff} --help)
set_tests_properties(Cli.HelpListsVerbs PROPERTIES PASS_REGULAR_EXPRESSION "demo.*check")
add_test(NAME Cli.CheckDefaultConfig COMMAND ${_ff} check --config ${PROJECT_SOURCE_DIR}/configs/default.toml)
set_tests_properties(Cli.CheckDefaultConfig PROPERTIES PASS_REGULAR_EXPRESSION "default.toml: ok")
# Bad configs: exit code 2 and a message naming file, line and key.
foreach(case unknown_key:unknown\ key\ ibvs.lamda bad_range:ibvs.level1.lambda\ =\ -1 bad_type:expected\ a\ number)
  string(REPLACE ":" ";" parts "${case}")
  list(GET parts 0 name)
  list(GET parts 1 expect)
  add_test(NAME Cli.Check.${name}.Message COMMAND ${_ff} check --config ${_data}/bad_${name}.toml)
  set_tests_properties(Cli.Check.${name}.Message PROPERTIES PASS_REGULAR_EXPRESSION "bad_${name}.toml:[0-9]+: .*${expect}")
  add_test(NAME Cli.Check.${name}.ExitCode COMMAND ${CMAKE_COMMAND} -E env ${_ff} check --config ${_data}/bad_${name}.toml)
  set_tests_properties(Cli.Check.${name}.ExitCode PROPERTIES WILL_FAIL TRUE)
endforeach()
add_test(NAME Cli.Check.MissingFile COMMAND ${_ff} check --config /nonexistent.toml)
set_tests_properties(Cli.Check.MissingFile PROPERTIES PASS_REGULAR_EXPRESSION "/nonexistent.toml: no such config file")
add_test(NAME Cli.Demo.OneCalmRunLands COMMAND ${_ff} demo --config ${_data}/calm.toml --runs 1)
set_tests_properties(Cli.Demo.OneCalmRunLands PROPERTIES PASS_REGULAR_EXPRESSION "touched down 1/1")
# The fault matrix runner (docs/faults.md): three real fault configs on 3 seeds, behavioural
# expectations only (rates need >= 50 seeds): exit 0; a deliberately violated expectation: exit 1
# and the violation named; a bad trigger state: exit 2 naming the key.
set(_faults ${PROJECT_SOURCE_DIR}/configs/faults)
set(_faults_ok faults --config ${_faults}/camera_lost_6s.toml --config ${_faults}/nan_ship_gps.toml
    --config ${_faults}/nan_camera_corner.toml --runs 3 --seed 1 --skip-rate-checks --threads 1)
add_test(NAME Cli.Faults.BehaviourMet.ExitCode COMMAND ${_ff} ${_faults_ok} --force --out ${CMAKE_CURRENT_BINARY_DIR}/faults_ok1)
add_test(NAME Cli.Faults.BehaviourMet.Message COMMAND ${_ff} ${_faults_ok} --force --out ${CMAKE_CURRENT_BINARY_DIR}/faults_ok2)
set_tests_properties(Cli.Faults.BehaviourMet.Message PROPERTIES PASS_REGULAR_EXPRESSION "3 faults, every expectation met")
add_test(NAME Cli.Faults.Violated.ExitCodeIs1
         COMMAND sh -c "\"$0\" faults --config \"$1\" --config \"$2\" --runs 2 --seed 1 --threads 1 --force --out \"$3\"; test $? -eq 1"
                 ${_ff} ${_faults}/nan_ship_gps.toml ${_data}/faults_violated.toml ${CMAKE_CURRENT_BINARY_DIR}/faults_bad1)
add_test(NAME Cli.Faults.Violated.Message
         COMMAND ${_ff} faults --config ${_data}/faults_violated.toml --runs 2 --seed 1 --threads 1
                 --force --out ${CMAKE_CURRENT_BINARY_DIR}/faults_bad2)
set_tests_properties(Cli.Faults.Violated.Message PROPERTIES PASS_REGULAR_EXPRESSION
                     "VIOLATED: never visits Rendezvous \\(measured 2/2\\).*EXPECTATIONS VIOLATED")
add_test(NAME Cli.Faults.BadTriggerState.ExitCodeIs2
         COMMAND sh -c "\"$0\" faults --config \"$1\" --runs 1 --out \"$2\"; test $? -eq 2"
                 ${_ff} ${_data}/faults_bad_after.toml ${CMAKE_CURRENT_BINARY_DIR}/faults_bad3)
add_test(NAME Cli.Faults.BadTriggerState.Message
         COMMAND ${_ff} faults --config ${_data}/faults_bad_after.toml --runs 1 --out ${CMAKE_CURRENT_BINARY_DIR}/faults_bad4)
set_tests_properties(Cli.Faults.BadTriggerState.Message PROPERTIES PASS_REGULAR_EXPRESSION
                     "faults_bad_after.toml:3: world.camera.dropouts\\[0\\].after = \"Ibvs4\"")
# Interrupted runs: sim and replay killed (SIGKILL) while writing leave earlier outputs intact and
# nothing half-written that looks complete (tests/tools/interrupted_run_test.sh).
add_test(NAME Cli.InterruptedRunsLeaveNothingThatLooksComplete
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupted_run_test.sh ${_ff} ${PROJECT_SOURCE_DIR}/configs/paper_ss4.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/interrupted)
set_tests_properties(Cli.InterruptedRunsLeaveNothingThatLooksComplete PROPERTIES
                     PASS_REGULAR_EXPRESSION "all invariants held" TIMEOUT 300)
# `ffibvs sim` results do not depend on --threads (tests/tools/sim_threads_test.sh).
add_test(NAME Cli.Sim.ThreadCountDoesNotChangeTheOutputs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_threads_test.sh ${_ff} ${PROJECT_SOURCE_DIR}/configs/paper_ss4.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/sim_threads)
set_tests_properties(Cli.Sim.ThreadCountDoesNotChangeTheOutputs PROPERTIES
                     PASS_REGULAR_EXPRESSION "identical results for 1 and 2 threads")
# `ffibvs sim --shard K/N` + `ffibvs merge` equal one `ffibvs sim`, and `ffibvs faults --shard K/N`
# + merge one `ffibvs faults` (tests/tools/shard_merge_test.sh).
add_test(NAME Cli.Shard.MergedShardsEqualOneMachine
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shard_merge_test.sh ${_ff} ${_data}/calm.toml
                 ${PROJECT_SOURCE_DIR}/configs/faults ${CMAKE_CURRENT_BINARY_DIR}/shard_merge)
set_tests_properties(Cli.Shard.MergedShardsEqualOneMachine PROPERTIES
                     PASS_REGULAR_EXPRESSION "merged 3 shards equal one ffibvs sim and one ffibvs faults" TIMEOUT 60)
# `ffibvs tune --validate-only --shard K/N` + `ffibvs merge` equal the heldout section of one
# `ffibvs tune` (tests/tools/tune_shard_test.sh).
add_test(NAME Cli.Tune.MergedValidationShardsEqualOneTuning
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tune_shard_test.sh ${_ff} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/tune_shard)
set_tests_properties(Cli.Tune.MergedValidationShardsEqualOneTuning PROPERTIES
                     PASS_REGULAR_EXPRESSION "merged 3 tune validation shards equal one ffibvs tune's heldout section"
                     TIMEOUT 120)
# The contract of every verb (docs/verbs.md, issue 17): one test per numbered reproducer of the
# issue and per rule (tests/tools/contract_test.sh CASE).
foreach(case item01_replay_bounds item02_unknown_keys item03_importers_write_what_replay_reads item04_image_latency
        item05_meta item05_touchdown item06_plausible item07_seeds item08_batch_names item09_no_mixing
        item10_force_everywhere item11_force_exact item12_streams config_schema config_every_verb exit_codes messages messages_csv)
  add_test(NAME Cli.Contract.${case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/contract_test.sh ${case} ${_ff} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/contract)
  set_tests_properties(Cli.Contract.${case} PROPERTIES PASS_REGULAR_EXPRESSION "${case}: ok" TIMEOUT 120)
endforeach()

# The layer rule of lib/ (cmake/check_layers.cmake): an include of a later module is reported as
# file:line and fails; the same tree with the modules in the other order passes.
set(_layers ${CMAKE_CURRENT_SOURCE_DIR}/data/layers/lib)
add_test(NAME Layers.IncludeOfALaterModuleFails
         COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${_layers} -DMODULES=core,low,high -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layers_bad.ok
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Layers.IncludeOfALaterModuleFails PROPERTIES WILL_FAIL TRUE)
add_test(NAME Layers.IncludeOfALaterModuleNamesFileAndLine
         COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${_layers} -DMODULES=core,low,high -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layers_bad2.ok
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(Layers.IncludeOfALaterModuleNamesFileAndLine PROPERTIES
                     PASS_REGULAR_EXPRESSION "lib/low/l.hpp:4: lib/low includes \"high/...\"")
add_test(NAME Layers.RightOrderPasses
         COMMAND ${CMAKE_COMMAND} -DLIB_DIR=${_layers} -DMODULES=core,high,low -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layers_ok.ok
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
# lib/formats links neither the simulator nor SUNDIALS, even transitively (the closure of its
# links, written at configure time by lib/CMakeLists.txt); the same check finds both in ffibvs_io.
add_test(NAME Layers.FormatsLinksNoSimulator
         COMMAND ${CMAKE_COMMAND} -DLINKS=${PROJECT_BINARY_DIR}/lib/links/ffibvs_formats.txt -DFORBID=ffibvs_sim,SUNDIALS
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_no_link.cmake)
set_tests_properties(Layers.FormatsLinksNoSimulator PROPERTIES PASS_REGULAR_EXPRESSION "ffibvs_formats: none of")
add_test(NAME Layers.NoLinkCheckFindsTheSimulatorInIo
         COMMAND ${CMAKE_COMMAND} -DLINKS=${PROJECT_BINARY_DIR}/lib/links/ffibvs_io.txt -DFORBID=ffibvs_sim,SUNDIALS
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_no_link.cmake)
set_tests_properties(Layers.NoLinkCheckFindsTheSimulatorInIo PROPERTIES
                     PASS_REGULAR_EXPRESSION "ffibvs_io links ffibvs_sim, SUNDIALS::cvode")

# A real single-node Slurm cluster (scripts/slurm_selftest.sh, docs/cluster.md): munged, slurmctld
# and slurmd started on localhost, a 4-task array of `ffibvs sim --shard K/4` and a dependent
# `ffibvs merge`, checked against one local run; the daemons stopped. It fails (never skips) when
# a daemon does not start. RUN_SERIAL: the array uses both cores.
add_test(NAME Slurm.SelfTest
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm_selftest.sh ${_ff} ${CMAKE_CURRENT_BINARY_DIR}/slurm_selftest)
set_tests_properties(Slurm.SelfTest PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS slurm
                     PASS_REGULAR_EXPRESSION "slurm_selftest: PASSED")
