# Benchmarks: keyrig's core operations beside GLM/Eigen/libm equivalents in the same run.
# Not part of the test suite's pass/fail; run build/<preset>/bench/core_bench.
find_package(benchmark REQUIRED)
find_package(glm REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE kr::core benchmark::benchmark glm::glm Eigen3::Eigen)
kr_target_flags(core_bench)
target_compile_options(core_bench PRIVATE -Wno-conversion)

add_executable(curves_bench curves_bench.cpp)
target_link_libraries(curves_bench PRIVATE kr::core benchmark::benchmark Eigen3::Eigen)
kr_target_flags(curves_bench)
target_compile_options(curves_bench PRIVATE -Wno-conversion)

# A serial line at its baud rate between two ptys, for Modbus RTU at line rate (rtu_line/).
add_executable(paced_pty_relay rtu_line/paced_pty_relay.cpp)
kr_target_flags(paced_pty_relay)
