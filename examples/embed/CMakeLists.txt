# A program that uses an installed clshade: configure with
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=/where/clshade/is/installed
cmake_minimum_required(VERSION 3.21)
project(embed LANGUAGES CXX)

find_package(clshade 0.1 REQUIRED)

add_executable(embed main.cpp)
# The renderer, and io for writing the PNG. C++20 comes with clshade::clshade.
target_link_libraries(embed PRIVATE clshade::clshade clshade::io)
