find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

# tools/plot_run.py, embedded in the binary: `cotrans run` writes it next to its outputs and runs
# it, so the figures work from the build tree and from an installed binary alike
set(_plot_script ${PROJECT_SOURCE_DIR}/tools/plot_run.py)
set(_plot_header ${CMAKE_CURRENT_BINARY_DIR}/generated/plot_run_script.hpp)
add_custom_command(OUTPUT ${_plot_header}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${_plot_script} -DOUTPUT=${_plot_header} -DNAME=kPlotRunScript
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${_plot_script} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding tools/plot_run.py")

set(_render_script ${PROJECT_SOURCE_DIR}/tools/render_run.py)
set(_render_header ${CMAKE_CURRENT_BINARY_DIR}/generated/render_run_script.hpp)
add_custom_command(OUTPUT ${_render_header}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${_render_script} -DOUTPUT=${_render_header}
          -DNAME=kRenderRunScript -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${_render_script} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding tools/render_run.py")

add_executable(cotrans_cli main.cpp model_check.cpp run_command.cpp check_command.cpp cli_values.cpp
               dds_commands.cpp generate_command.cpp ${_plot_header} ${_render_header})
set_target_properties(cotrans_cli PROPERTIES OUTPUT_NAME cotrans)
target_include_directories(cotrans_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
find_package(nlohmann_json REQUIRED)
target_link_libraries(cotrans_cli PRIVATE cotrans cotrans_mujoco cotrans_dds CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      cotrans_warnings)
install(TARGETS cotrans_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${_plot_script} ${_render_script} DESTINATION ${CMAKE_INSTALL_DATADIR}/cotrans/tools)
