# Builds the controller FMU binary, the C unit tests and the benchmark harness.
# Configured by reflexwalk.fmu_build (which generates the variable sources first):
#   cmake -S controller_c -B <build> -DRW_GENERATED_DIR=<dir with rw_variables.[ch]>
#         -DRW_FMI2_HEADERS_DIR=<dir with fmi2Functions.h>
cmake_minimum_required(VERSION 3.16)
project(NeuromuscularController C)

set(RW_GENERATED_DIR "" CACHE PATH "Directory with the generated rw_variables.h and rw_variables.c")
set(RW_FMI2_HEADERS_DIR "" CACHE PATH "Directory with the FMI 2.0 standard headers")
if(NOT RW_GENERATED_DIR OR NOT RW_FMI2_HEADERS_DIR)
  message(FATAL_ERROR "set RW_GENERATED_DIR and RW_FMI2_HEADERS_DIR (reflexwalk.fmu_build does)")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)

set(RW_CORE_SOURCES
  src/muscle.c src/geometry.c src/delay.c src/statemachine.c src/energy.c src/reflex.c src/cpg.c)
set(RW_FMU_SOURCES ${RW_CORE_SOURCES} src/model.c src/validate.c src/fmi2_glue.c ${RW_GENERATED_DIR}/rw_variables.c)

function(rw_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

add_library(NeuromuscularController SHARED ${RW_FMU_SOURCES})
set_target_properties(NeuromuscularController PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
target_include_directories(NeuromuscularController PRIVATE src ${RW_GENERATED_DIR} ${RW_FMI2_HEADERS_DIR})
target_link_options(NeuromuscularController PRIVATE -static-libgcc)
target_link_libraries(NeuromuscularController PRIVATE m)
rw_warnings(NeuromuscularController)
# Link-time optimisation inlines the muscle, energy and delay functions into the sub-step loop of
# model.c (about 20 % of a step). It changes no result: no -ffast-math, and without -march no FMA
# contraction, so an FMU rebuilt from its sources without LTO (fmpy compile) computes the same bits.
include(CheckIPOSupported)
check_ipo_supported(RESULT RW_IPO_SUPPORTED OUTPUT RW_IPO_MESSAGE LANGUAGES C)
if(RW_IPO_SUPPORTED)
  set_property(TARGET NeuromuscularController PROPERTY INTERPROCEDURAL_OPTIMIZATION TRUE)
endif()

add_executable(rw_unit_tests tests/test_units.c ${RW_CORE_SOURCES})
target_include_directories(rw_unit_tests PRIVATE src)
target_link_libraries(rw_unit_tests PRIVATE m)
rw_warnings(rw_unit_tests)

add_executable(rw_cpg_tests tests/test_cpg.c ${RW_CORE_SOURCES})
target_include_directories(rw_cpg_tests PRIVATE src)
target_link_libraries(rw_cpg_tests PRIVATE m)
rw_warnings(rw_cpg_tests)

add_executable(rw_bench bench/bench_fmu.c)
target_include_directories(rw_bench PRIVATE ${RW_GENERATED_DIR} src ${RW_FMI2_HEADERS_DIR})
target_link_libraries(rw_bench PRIVATE ${CMAKE_DL_LIBS} m)
rw_warnings(rw_bench)

# Fuzz test of FMU state validation (tests/fmu/test_state_fuzz.py): the FMU sources linked statically.
add_executable(rw_state_fuzz tests/fuzz_states.c ${RW_FMU_SOURCES})
target_include_directories(rw_state_fuzz PRIVATE src ${RW_GENERATED_DIR} ${RW_FMI2_HEADERS_DIR})
target_link_libraries(rw_state_fuzz PRIVATE m)
rw_warnings(rw_state_fuzz)

# The FMI 3.0 Co-Simulation twin (reflexwalk.fmu_build.fmi3 configures with -DRW_FMI3=ON and builds only
# this target): the same sources with fmi3_glue.c and the generated FMI 3 value-reference table.
option(RW_FMI3 "add the FMI 3.0 target (needs rw_fmi3_variables.c in RW_GENERATED_DIR)" OFF)
if(RW_FMI3)
  add_library(NeuromuscularController_fmi3 SHARED
    ${RW_CORE_SOURCES} src/model.c src/validate.c src/fmi3_glue.c
    ${RW_GENERATED_DIR}/rw_variables.c ${RW_GENERATED_DIR}/rw_fmi3_variables.c)
  set_target_properties(NeuromuscularController_fmi3 PROPERTIES PREFIX "" OUTPUT_NAME NeuromuscularController
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fmi3 C_VISIBILITY_PRESET hidden)
  target_include_directories(NeuromuscularController_fmi3 PRIVATE src ${RW_GENERATED_DIR} ${RW_FMI2_HEADERS_DIR})
  target_link_options(NeuromuscularController_fmi3 PRIVATE -static-libgcc)
  target_link_libraries(NeuromuscularController_fmi3 PRIVATE m)
  rw_warnings(NeuromuscularController_fmi3)
  if(RW_IPO_SUPPORTED)
    set_property(TARGET NeuromuscularController_fmi3 PROPERTY INTERPROCEDURAL_OPTIMIZATION TRUE)
  endif()
endif()
