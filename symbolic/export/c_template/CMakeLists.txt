# Builds the exported vehicle: static and shared libraries and the example.
cmake_minimum_required(VERSION 3.10)
project(crosswind_vehicle C)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(CW_SOURCES crosswind_model.c cw_model.c cw_equilibrium.c cw_gust.c cw_filter.c cw_cwc.c
               cw_quasistatic.c parameters.c)

add_library(cw_objects OBJECT ${CW_SOURCES})
set_target_properties(cw_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(cw_objects PRIVATE -Wall -Wextra)

add_library(crosswind_vehicle_static STATIC $<TARGET_OBJECTS:cw_objects>)
set_target_properties(crosswind_vehicle_static PROPERTIES OUTPUT_NAME crosswind_vehicle)
target_link_libraries(crosswind_vehicle_static PUBLIC m)

add_library(crosswind_vehicle_shared SHARED $<TARGET_OBJECTS:cw_objects>)
set_target_properties(crosswind_vehicle_shared PROPERTIES OUTPUT_NAME crosswind_vehicle)
target_link_libraries(crosswind_vehicle_shared PUBLIC m)

add_executable(example example.c)
target_compile_options(example PRIVATE -Wall -Wextra)
target_link_libraries(example crosswind_vehicle_static)
