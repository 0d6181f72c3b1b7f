# keyrig sim: the player in virtual time on simulated devices, actuator models, traces and reports.
add_library(kr_sim STATIC actuator_models.cpp sim_run.cpp trace_recorder.cpp report.cpp)
add_library(kr::sim ALIAS kr_sim)
kr_public_headers(kr_sim kr/sim)
target_link_libraries(kr_sim PUBLIC kr::player kr::board_linux kr::hal_sim kr::hal_posix)
kr_target_flags(kr_sim)
