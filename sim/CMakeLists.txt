# keyrig sim: the player in virtual time on the simulated HAL, actuator models, traces and reports.
add_library(kr_sim STATIC actuator_models.cpp sim_run.cpp report.cpp)
target_include_directories(kr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(kr_sim PUBLIC kr_player kr_rig_devices kr::hal_sim kr::hal_posix)
kr_target_flags(kr_sim)
