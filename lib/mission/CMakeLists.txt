# ffibvs_mission: the landing state machine and the rendezvous / hold / rising / landing
# velocity commands (pure functions of their arguments; time is an argument).
add_library(ffibvs_mission STATIC
  mission_params.cpp
  landing_state_machine.cpp
  guidance.cpp
  terminal_phase.cpp)
target_link_libraries(ffibvs_mission PUBLIC ffibvs_core PRIVATE ffibvs_warnings)
