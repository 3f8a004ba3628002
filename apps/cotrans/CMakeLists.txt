find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)

# cotrans_embed_script(<tools/ script> <header stem> <C++ name>): the script as a string
# constant in generated/<stem>.hpp, so that it works from the build tree and from an installed
# binary alike; sets _<stem>_header
function(cotrans_embed_script script stem name)
  set(_in ${PROJECT_SOURCE_DIR}/tools/${script})
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/generated/${stem}.hpp)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${_in} -DOUTPUT=${_out} -DNAME=${name}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${_in} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding tools/${script}")
  set(_${stem}_header ${_out} PARENT_SCOPE)
endfunction()
# `cotrans run` writes plot_run.py next to its outputs and runs it; `cotrans render`
# render_run.py; `cotrans bench --scaling` plot_scaling.py
cotrans_embed_script(plot_run.py plot_run_script kPlotRunScript)
cotrans_embed_script(render_run.py render_run_script kRenderRunScript)
cotrans_embed_script(plot_scaling.py plot_scaling_script kPlotScalingScript)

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
               ${_plot_run_script_header} ${_render_run_script_header}
               ${_plot_scaling_script_header} ${_viewer_headers})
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
