# A project that uses an installed multilift through its package config, as a user's
# would. Built by the test `package_consumer`.
cmake_minimum_required(VERSION 3.20)
project(multilift_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(multilift 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE multilift::multilift)
