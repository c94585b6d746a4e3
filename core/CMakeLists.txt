# trajopt_core: the model, kinematics, dynamics, forces, spline, objectives, block matrices, BCR
# and the SQP solver with its CPU backend. No file or terminal I/O lives here.
file(GLOB_RECURSE TRAJOPT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(trajopt_core STATIC ${TRAJOPT_CORE_SOURCES})
target_include_directories(trajopt_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(trajopt_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX Threads::Threads
  PRIVATE trajopt_warnings)
target_compile_definitions(trajopt_core PUBLIC EIGEN_MPL2_ONLY)
set_target_properties(trajopt_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
