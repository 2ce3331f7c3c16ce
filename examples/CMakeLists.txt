# The C and C++ examples as a project of their own that uses the installed package:
#
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-examples
#
# Run them from the repository root (they read robots/panda/panda.urdf).
cmake_minimum_required(VERSION 3.16)
project(InvarianceControlExamples LANGUAGES C CXX)

find_package(InvarianceControl 0.1 REQUIRED)

add_executable(paper_plant c/paper_plant.c)
set_target_properties(paper_plant PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(paper_plant PRIVATE -Wall -Werror)
target_link_libraries(paper_plant PRIVATE InvarianceControl::invariance_control m)

add_executable(panda_loop cpp/panda_loop.cpp)
set_target_properties(panda_loop PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(panda_loop PRIVATE -Wall -Werror)
target_link_libraries(panda_loop PRIVATE InvarianceControl::invariance_control)

# The static library too, so that both targets of the package are exercised.
add_executable(paper_plant_static c/paper_plant.c)
set_target_properties(paper_plant_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(paper_plant_static PRIVATE -Wall -Werror)
target_link_libraries(paper_plant_static PRIVATE InvarianceControl::invariance_control_static m)
