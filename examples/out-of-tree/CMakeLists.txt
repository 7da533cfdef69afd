# A third-party stage module, built against an installed Marionette (README.md).
cmake_minimum_required(VERSION 3.25)
project(example_stages VERSION 1.0.0 LANGUAGES CXX)

find_package(Marionette 0.1 REQUIRED)

marionette_add_plugin(example_stages SOURCES example_stages.cpp)
target_compile_options(example_stages PRIVATE -Wall -Wextra -Wpedantic)
