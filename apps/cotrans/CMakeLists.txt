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

set(_scaling_script ${PROJECT_SOURCE_DIR}/tools/plot_scaling.py)
set(_scaling_header ${CMAKE_CURRENT_BINARY_DIR}/generated/plot_scaling_script.hpp)
add_custom_command(OUTPUT ${_scaling_header}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${_scaling_script} -DOUTPUT=${_scaling_header}
          -DNAME=kPlotScalingScript -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${_scaling_script} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding tools/plot_scaling.py")

# `cotrans view`: the viewer's template and three.js (tools/viewer/node_modules, installed by
# scripts/install-deps.sh at the version tools/viewer/package-lock.json pins), embedded in the
# binary; a build without node_modules embeds empty texts and `cotrans view` says so
set(_viewer_dir ${PROJECT_SOURCE_DIR}/tools/viewer)
set(_three_dir ${_viewer_dir}/node_modules/three)
set(_viewer_headers)
foreach(_asset "viewer.html|viewer_html|kViewerHtml"
               "three.module.min.js|three_module_js|kThreeModuleJs"
               "OrbitControls.js|three_orbit_controls_js|kOrbitControlsJs")
  string(REPLACE "|" ";" _asset "${_asset}")
  list(GET _asset 0 _file)
  list(GET _asset 1 _stem)
  list(GET _asset 2 _name)
  if(_file STREQUAL "viewer.html")
    set(_in ${_viewer_dir}/viewer.html)
  elseif(_file STREQUAL "three.module.min.js")
    set(_in ${_three_dir}/build/three.module.min.js)
  else()
    set(_in ${_three_dir}/examples/jsm/controls/OrbitControls.js)
  endif()
  if(NOT EXISTS ${_in})
    message(STATUS "cotrans view: ${_in} not found (scripts/install-deps.sh installs it); "
                   "cotrans view will refuse to run")
    set(_in ${CMAKE_CURRENT_BINARY_DIR}/generated/empty.txt)
    file(WRITE ${_in} "")
  endif()
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/generated/${_stem}.hpp)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${_in} -DOUTPUT=${_out} -DNAME=${_name}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${_in} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding ${_file}")
  list(APPEND _viewer_headers ${_out})
endforeach()
# three.js is one string literal of 700 kB: more than ISO C++'s minimum that -Wpedantic warns of
set_source_files_properties(viewer_assets.cpp PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

add_executable(cotrans_cli main.cpp model_check.cpp run_command.cpp check_command.cpp cli_values.cpp
               dds_commands.cpp generate_command.cpp mujoco_render.cpp progress_line.cpp
               trajectory_csv.cpp view_command.cpp viewer_assets.cpp scaling_command.cpp
               ${_plot_header} ${_render_header} ${_scaling_header} ${_viewer_headers})
set_target_properties(cotrans_cli PROPERTIES OUTPUT_NAME cotrans)
target_include_directories(cotrans_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
find_package(nlohmann_json REQUIRED)
target_link_libraries(cotrans_cli PRIVATE cotrans cotrans_mujoco cotrans_dds CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      cotrans_warnings)
# `cotrans render --renderer mujoco`: MuJoCo's renderer offscreen on OSMesa (Debian
# libosmesa6-dev; MuJoCo loads OpenGL through OSMesaGetProcAddress of the current context) and a
# PNG encoder on zlib; without OSMesa the renderer says so and the matplotlib one draws the frames
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
target_link_libraries(cotrans_cli PRIVATE ZLIB::ZLIB)
if(OSMESA_FOUND)
  target_link_libraries(cotrans_cli PRIVATE PkgConfig::OSMESA mujoco::mujoco)
  target_compile_definitions(cotrans_cli PRIVATE COTRANS_HAS_OSMESA=1)
else()
  message(STATUS "cotrans render: OSMesa (libosmesa6-dev) not found; --renderer mujoco falls back "
                 "to matplotlib")
  target_compile_definitions(cotrans_cli PRIVATE COTRANS_HAS_OSMESA=0)
endif()
install(TARGETS cotrans_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${_plot_script} ${_render_script} DESTINATION ${CMAKE_INSTALL_DATADIR}/cotrans/tools)
