cmake_minimum_required(VERSION 3.16)
project(hitrack_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hitrack REQUIRED)
# A real-time user: the core library alone (Eigen is its only dependency).
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hitrack::core)
# A user of hitrack 0.1: the umbrella target and the old include paths.
add_executable(consumer_umbrella umbrella.cpp)
target_link_libraries(consumer_umbrella PRIVATE hitrack::hitrack)
