# One GoogleTest executable per test file, so each suite builds and runs on its own.
# Tests that need ../shared (real robots) skip with a message when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)
# KDL by hand: kdl_parser's CMake and pkg-config packages drag in ROS machinery (ament,
# pluginlib) that a test-only reference does not need.
pkg_check_modules(OROCOS_KDL QUIET IMPORTED_TARGET orocos-kdl)
find_library(KDL_PARSER_LIBRARY kdl_parser)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
set(KDL_FOUND OFF)
if(OROCOS_KDL_FOUND AND KDL_PARSER_LIBRARY AND KDL_PARSER_INCLUDE_DIR)
  set(KDL_FOUND ON)
endif()

set(TRAJOPT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared folder beside the checkout")
get_filename_component(TRAJOPT_SHARED_DIR "${TRAJOPT_SHARED_DIR}" ABSOLUTE)

add_library(trajopt_test_support INTERFACE)
target_compile_definitions(trajopt_test_support INTERFACE
  TRAJOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TRAJOPT_SHARED_DIR="${TRAJOPT_SHARED_DIR}"
  TRAJOPT_TRAJOPT_EXE="$<TARGET_FILE:trajopt>")
target_include_directories(trajopt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(trajopt_test_support INTERFACE trajopt_io trajopt_core GTest::gtest GTest::gtest_main trajopt_warnings)

function(trajopt_add_test_dir dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    set(target ${dir}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE trajopt_test_support ${ARGN})
    add_dependencies(${target} trajopt)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${dir})
  endforeach()
endfunction()

trajopt_add_test_dir(core)
trajopt_add_test_dir(io)
trajopt_add_test_dir(linalg)
trajopt_add_test_dir(render)

# Independent references used only by tests: KDL's tree solvers.
if(KDL_FOUND)
  file(GLOB kdl_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kdl/test_*.cpp)
  foreach(src ${kdl_srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(kdl_${name} ${src})
    target_include_directories(kdl_${name} SYSTEM PRIVATE ${KDL_PARSER_INCLUDE_DIR})
    target_link_libraries(kdl_${name} PRIVATE trajopt_test_support PkgConfig::OROCOS_KDL ${KDL_PARSER_LIBRARY})
    gtest_discover_tests(kdl_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kdl)
  endforeach()
else()
  message(WARNING "trajopt: KDL or kdl_parser not found: the KDL reference tests are not built")
endif()

if(TRAJOPT_HAVE_CUDA)
  add_subdirectory(gpu)
endif()

# The sweep scripts (scripts/sweep, scripts/plot_sweep.py): Python unittest files run with the
# Python that has Debian's python3-yaml and python3-matplotlib (/usr/bin first: a python3 of
# pyenv or a venv earlier on PATH may lack them), against the built trajopt.
find_program(TRAJOPT_PYTHON3 NAMES python3 HINTS /usr/bin DOC "Python 3 with yaml and matplotlib, for the sweep tests")
if(TRAJOPT_PYTHON3)
  foreach(name sweep_file local_run gpu_assignment plot)
    add_test(NAME sweep_${name} COMMAND ${TRAJOPT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_${name}.py -v)
    set_tests_properties(sweep_${name} PROPERTIES LABELS sweep TIMEOUT 600
                         ENVIRONMENT "TRAJOPT=$<TARGET_FILE:trajopt>")
  endforeach()
  # The suite tables' GPU column (scripts/run_suite.py --gpu-summary, scripts/update_results.py
  # --gpu-only), against a fake trajopt: no build, no GPU.
  add_test(NAME scripts_results_tables COMMAND ${TRAJOPT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_results_tables.py -v)
  set_tests_properties(scripts_results_tables PROPERTIES LABELS scripts TIMEOUT 120)
  # A real single-node Slurm cluster (installs slurm-wlm and munge when missing); 77 = skipped, with a message.
  add_test(NAME sweep_slurm_cluster COMMAND ${TRAJOPT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/sweep/slurm_cluster_test.py)
  set_tests_properties(sweep_slurm_cluster PROPERTIES LABELS sweep TIMEOUT 900 SKIP_RETURN_CODE 77
                       ENVIRONMENT "TRAJOPT=$<TARGET_FILE:trajopt>" RUN_SERIAL TRUE)
  # The locomotion suite (scripts/run_suite.py): one test per task with an `expect` section,
  # solved on the CPU and checked against the validity thresholds and its expectations.
  # `ctest -L suite` runs it; scripts/setup.sh test leaves it out (ctest -LE suite) until every
  # task passes (docs/results.md), so that CI's default run stays a statement of what works.
  file(GLOB _suite_tasks CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/*.yaml ${PROJECT_SOURCE_DIR}/configs/suite/*.yaml
       ${PROJECT_SOURCE_DIR}/configs/real/*.yaml)
  foreach(task ${_suite_tasks})
    file(STRINGS ${task} _expect REGEX "^expect:")
    file(STRINGS ${task} _shared REGEX "shared/robots")
    if(NOT _expect OR (_shared AND NOT EXISTS ${TRAJOPT_SHARED_DIR}/robots))
      continue()
    endif()
    get_filename_component(name ${task} NAME_WE)
    add_test(NAME suite_${name}
             COMMAND ${TRAJOPT_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/run_suite.py ${task} --trajopt $<TARGET_FILE:trajopt>
                     --device cpu --out ${CMAKE_BINARY_DIR}/suite)
    set_tests_properties(suite_${name} PROPERTIES LABELS suite TIMEOUT 1800)
  endforeach()
else()
  message(WARNING "trajopt: no python3 found: the sweep and suite tests are not registered")
endif()
