# A program outside geodesc's tree, built against an installed geodesc only
# (tests/install/install_consumer_test.sh): what the README tells C++ users to write.
cmake_minimum_required(VERSION 3.18)
project(geodesc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(geodesc CONFIG REQUIRED)
add_executable(match_two match_two.cc)
target_link_libraries(match_two PRIVATE geodesc::geodesc)
