# kr::hal — small frame-at-a-time hardware interfaces, and the simulated backend.
add_library(kr_hal INTERFACE)
add_library(kr::hal ALIAS kr_hal)
target_include_directories(kr_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kr_hal INTERFACE kr::core)

add_library(kr_hal_sim INTERFACE)
add_library(kr::hal_sim ALIAS kr_hal_sim)
target_include_directories(kr_hal_sim INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(kr_hal_sim INTERFACE kr::hal)
