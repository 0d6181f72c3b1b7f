# Host-only oracle tests for the core: GoogleTest, with GLM and Eigen as independent references.
find_package(GTest REQUIRED)
find_package(glm REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

set(kr_oracle_tests
    fixed_test
    fixed_math_test
    quat_test
    rotation_matrix_test
    axis_angle_test
    euler_test
    curves_test
    sampler_test
    pan_tilt_test
    motion_limiter_test
)
foreach(name IN LISTS kr_oracle_tests)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE kr::core GTest::gtest_main glm::glm Eigen3::Eigen)
    kr_target_flags(${name} CORE)
    # Oracle headers are not ours to keep -Wconversion clean.
    target_compile_options(${name} PRIVATE -Wno-conversion)
    gtest_discover_tests(${name} TEST_PREFIX "core." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
endforeach()

# The allocation counter also sees malloc called from the core (a C-level heap use).
target_link_options(sampler_test PRIVATE -Wl,--wrap=malloc)
target_compile_options(sampler_test PRIVATE -Wno-mismatched-new-delete)
