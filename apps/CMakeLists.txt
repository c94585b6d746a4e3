# The `trajopt` command: one file per subcommand, dispatched from main.cpp.
file(GLOB TRAJOPT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(trajopt ${TRAJOPT_APP_SOURCES})
target_link_libraries(trajopt PRIVATE trajopt_io trajopt_core CLI11::CLI11 spdlog::spdlog trajopt_warnings)
target_compile_definitions(trajopt PRIVATE TRAJOPT_VERSION="${PROJECT_VERSION}")
if(TRAJOPT_HAVE_CUDA)
  target_link_libraries(trajopt PRIVATE trajopt_gpu)
endif()
install(TARGETS trajopt RUNTIME DESTINATION bin)
