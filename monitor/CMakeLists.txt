# rigtwin::monitor — the live monitor of issue 17 (docs/monitor.md): rigtwin's one listening
# socket, a read-only HTTP/1.1 server (Boost.Beast, part of Debian's Boost headers) for the page,
# /api/status and the Server-Sent Events stream; the status it serves (rolling sine fits, traces,
# health); and the page itself, with Debian's Chart.js built in.
file(GLOB MONITOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# Chart.js from Debian's libjs-chart.js (scripts/install-deps.sh installs it): the UMD build,
# self-contained, inlined into the page at build time.
find_file(RIGTWIN_CHART_JS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
if(NOT RIGTWIN_CHART_JS)
  message(FATAL_ERROR "monitor: Chart.js not found at /usr/share/javascript/chart.js/chart.min.js; "
                      "install Debian's libjs-chart.js (scripts/install-deps.sh does)")
endif()
set(MONITOR_EMBEDDED)
foreach(pair "monitor_html=${CMAKE_CURRENT_SOURCE_DIR}/page/monitor.html" "chart_js=${RIGTWIN_CHART_JS}")
  string(REPLACE "=" ";" parts "${pair}")
  list(GET parts 0 symbol)
  list(GET parts 1 input)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${symbol}.cpp)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DSYMBOL=${symbol}
            -DNAMESPACE=rigtwin::monitor::embedded -P ${PROJECT_SOURCE_DIR}/cmake/RigtwinEmbed.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/RigtwinEmbed.cmake
    COMMENT "Embedding ${symbol}" VERBATIM)
  list(APPEND MONITOR_EMBEDDED ${output})
endforeach()

rigtwin_add_library(monitor SOURCES ${MONITOR_SOURCES} ${MONITOR_EMBEDDED}
  PUBLIC_DEPS rigtwin::daq nlohmann_json::nlohmann_json
  PRIVATE_DEPS rigtwin::model Boost::headers Threads::Threads)
# Generated sources are one big array each: no unity batch, no warnings to hunt in them.
set_source_files_properties(${MONITOR_EMBEDDED} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON SKIP_PRECOMPILE_HEADERS ON)
