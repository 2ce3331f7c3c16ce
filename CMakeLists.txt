# The CMake package of the C API: builds crates/invariance-capi with cargo and
# installs the libraries, the headers and a package configuration, so that a C or
# C++ project writes
#
#   find_package(InvarianceControl 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE InvarianceControl::invariance_control)
#
#   cmake -S . -B build && cmake --build build && cmake --install build --prefix PREFIX
#
# The libraries come from cargo's release profile in CARGO_TARGET_DIR (default:
# the workspace's target/), so a build shares cargo's cache with `cargo build`.
cmake_minimum_required(VERSION 3.16)
project(InvarianceControl VERSION 0.1.0 LANGUAGES C)

find_program(CARGO cargo REQUIRED)
if(DEFINED ENV{CARGO_TARGET_DIR})
    set(_ic_target_dir "$ENV{CARGO_TARGET_DIR}")
else()
    set(_ic_target_dir "${CMAKE_CURRENT_SOURCE_DIR}/target")
endif()
set(_ic_release "${_ic_target_dir}/release")
set(_ic_shared "${_ic_release}/${CMAKE_SHARED_LIBRARY_PREFIX}invariance_capi${CMAKE_SHARED_LIBRARY_SUFFIX}")
set(_ic_static "${_ic_release}/${CMAKE_STATIC_LIBRARY_PREFIX}invariance_capi${CMAKE_STATIC_LIBRARY_SUFFIX}")

# Cargo decides what is out of date; the target always asks it.
add_custom_target(invariance_capi ALL
    COMMAND "${CARGO}" build --release --locked -p invariance-capi
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    BYPRODUCTS "${_ic_shared}" "${_ic_static}"
    COMMENT "cargo build --release -p invariance-capi"
    USES_TERMINAL)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(FILES "${_ic_shared}" "${_ic_static}" DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(FILES include/invariance_control.h include/invariance_control.hpp
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
configure_package_config_file(cmake/InvarianceControlConfig.cmake.in
    "${CMAKE_CURRENT_BINARY_DIR}/InvarianceControlConfig.cmake"
    INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/InvarianceControl"
    PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
write_basic_package_version_file(
    "${CMAKE_CURRENT_BINARY_DIR}/InvarianceControlConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion)
install(FILES
    "${CMAKE_CURRENT_BINARY_DIR}/InvarianceControlConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/InvarianceControlConfigVersion.cmake"
    DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/InvarianceControl")
