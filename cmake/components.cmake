# Components: one library per folder, and the only place that says which component may use
# which. roboclean_component() builds the library, links the components it USES (and nothing
# else of ours), and exposes only the component's own folder as its include root: a file can
# include "agents/zone.hpp" only if its target links roboclean_agents. The dependency test
# (tools/check_dependencies.py) checks every #include against the same graph, which it reads
# from ${PROJECT_BINARY_DIR}/components.json, and checks that docs/architecture.md draws it.

set(ROBOCLEAN_INCLUDE_ROOTS ${PROJECT_BINARY_DIR}/include)
set_property(GLOBAL PROPERTY ROBOCLEAN_COMPONENT_GRAPH "")

# roboclean_component(<name> DIR <folder> [SOURCES ...] [USES <components>...] [LINKS <libs>...]
#                     [PURE])
# PURE: the component may include no I/O headers (sockets, curl, sqlite, D-Bus, HTTP, Eigen).
function(roboclean_component name)
  cmake_parse_arguments(ARG "PURE" "DIR" "SOURCES;USES;LINKS" ${ARGN})
  set(target roboclean_${name})
  # The include root: <build>/include/<name>/<folder> -> <source>/<folder>.
  set(root ${ROBOCLEAN_INCLUDE_ROOTS}/${name})
  get_filename_component(parent ${root}/${ARG_DIR} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${ARG_DIR} ${root}/${ARG_DIR} SYMBOLIC)
  add_library(${target} STATIC ${ARG_SOURCES})
  target_include_directories(${target} PUBLIC ${root})
  target_compile_options(${target} PRIVATE ${ROBOCLEAN_WARNINGS})
  foreach(use IN LISTS ARG_USES)
    target_link_libraries(${target} PUBLIC roboclean_${use})
  endforeach()
  target_link_libraries(${target} PUBLIC ${ARG_LINKS})
  list(JOIN ARG_USES "\", \"" uses)
  if(ARG_USES)
    set(uses "\"${uses}\"")
  endif()
  if(ARG_PURE)
    set(pure true)
  else()
    set(pure false)
  endif()
  set_property(GLOBAL APPEND PROPERTY ROBOCLEAN_COMPONENT_GRAPH
    "\"${name}\": {\"dir\": \"${ARG_DIR}\", \"uses\": [${uses}], \"pure\": ${pure}}")
endfunction()

# An executable: a thin main (one source, path relative to the project) that includes through the
# components it USES only. Its file is a node of the graph of its own.
function(roboclean_executable name)
  cmake_parse_arguments(ARG "" "MAIN" "USES" ${ARGN})
  add_executable(${name} ${PROJECT_SOURCE_DIR}/${ARG_MAIN})
  target_compile_options(${name} PRIVATE ${ROBOCLEAN_WARNINGS})
  foreach(use IN LISTS ARG_USES)
    target_link_libraries(${name} PRIVATE roboclean_${use})
  endforeach()
  list(JOIN ARG_USES "\", \"" uses)
  set_property(GLOBAL APPEND PROPERTY ROBOCLEAN_COMPONENT_GRAPH
    "\"${name}\": {\"dir\": \"${ARG_MAIN}\", \"uses\": [\"${uses}\"], \"pure\": false}")
endfunction()

# Writes the graph for the dependency test; call once, after every component.
function(roboclean_write_component_graph)
  get_property(entries GLOBAL PROPERTY ROBOCLEAN_COMPONENT_GRAPH)
  list(JOIN entries ",\n  " body)
  file(WRITE ${PROJECT_BINARY_DIR}/components.json "{\n  ${body}\n}\n")
endfunction()
