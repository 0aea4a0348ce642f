# cmake/axxb_add_module.cmake: one declaration per axxb module, the single source of truth for
# both its build (target, include dirs, links, warnings, install/export) and the module graph that
# the module_graph test enforces on its #include lines (cmake/check_module_graph.cmake).
#
#   axxb_add_module(<name>
#     [HEADER_ONLY]                  INTERFACE library (no sources)
#     [SOURCES src/a.cc ...]
#     [DEPENDS <module> ...]         axxb modules of the public interface (linked PUBLIC)
#     [PRIVATE_DEPENDS <module> ...] axxb modules used by the sources only (linked PRIVATE)
#     [INTERNAL <target> ...]        build-only internal targets of other modules (see
#                                    axxb_add_internal_target), linked PRIVATE as BUILD_INTERFACE
#     [PUBLIC_LIBS ...]              third-party libraries of the public interface
#     [PRIVATE_LIBS ...]             third-party libraries of the sources (generator expressions
#                                    allowed)
#     [PRIVATE_INCLUDE_DIRS ...])    project directories of shared, never-installed headers
#
# Defines axxb_<name> with the alias axxb::<name> and EXPORT_NAME <name>, its include/ folder as
# the (build and install) include directory, axxb_warnings on the sources, and installs the target
# into the axxbTargets export set together with include/.
#
# Why a module may name only modules declared before it: target_link_libraries accepts names of
# targets that do not exist yet, and static libraries may even link in a cycle. Requiring every
# dependency to exist at declaration time makes the order of AXXB_MODULES (top-level
# CMakeLists.txt) a topological order, so the graph cannot have a cycle.
include_guard(GLOBAL)

# Build-only headers that several modules share (never installed; e.g. internal/ceres_support,
# the SE(3) Ceres manifold and robust-loss builder of solvers and calibrate). MODULE is the
# module that owns it, or for a header of internal/ the highest module its code uses, so that
# the module graph check can tell an allowed internal include (MODULE below the includer) from a
# reach into another module's private files.
#   axxb_add_internal_target(<target> MODULE <owner> INCLUDE_DIRS <dir> ... [LIBS ...])
function(axxb_add_internal_target target)
  cmake_parse_arguments(I "" "MODULE" "INCLUDE_DIRS;LIBS" ${ARGN})
  if(NOT I_MODULE OR NOT I_INCLUDE_DIRS)
    message(FATAL_ERROR "axxb_add_internal_target(${target}): MODULE and INCLUDE_DIRS are required")
  endif()
  set(dirs "")
  foreach(d IN LISTS I_INCLUDE_DIRS)
    get_filename_component(abs "${d}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND dirs "${abs}")
  endforeach()
  add_library(${target} INTERFACE)
  target_include_directories(${target} INTERFACE ${dirs})
  if(I_LIBS)
    target_link_libraries(${target} INTERFACE ${I_LIBS})
  endif()
  set_property(GLOBAL APPEND PROPERTY AXXB_INTERNAL_TARGETS ${target})
  set_property(GLOBAL PROPERTY AXXB_INTERNAL_OWNER_${target} ${I_MODULE})
  set_property(GLOBAL PROPERTY AXXB_INTERNAL_DIRS_${target} "${dirs}")
endfunction()

function(axxb_add_module name)
  cmake_parse_arguments(M "HEADER_ONLY" ""
                        "SOURCES;DEPENDS;PRIVATE_DEPENDS;INTERNAL;PUBLIC_LIBS;PRIVATE_LIBS;PRIVATE_INCLUDE_DIRS"
                        ${ARGN})
  set(target axxb_${name})
  foreach(dep IN LISTS M_DEPENDS M_PRIVATE_DEPENDS)
    if(NOT TARGET axxb::${dep})
      message(FATAL_ERROR "axxb module '${name}' depends on '${dep}', which is not declared before "
                          "it: list the modules of AXXB_MODULES in dependency order (no cycles)")
    endif()
  endforeach()
  foreach(t IN LISTS M_INTERNAL)
    get_property(owner GLOBAL PROPERTY AXXB_INTERNAL_OWNER_${t})
    if(NOT owner)
      message(FATAL_ERROR "axxb module '${name}': '${t}' is not an axxb_add_internal_target")
    endif()
  endforeach()

  set(private_dirs "")
  foreach(d IN LISTS M_PRIVATE_INCLUDE_DIRS)
    get_filename_component(abs "${d}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND private_dirs "${abs}")
  endforeach()

  if(M_HEADER_ONLY)
    if(M_SOURCES OR M_PRIVATE_DEPENDS OR M_INTERNAL OR M_PRIVATE_LIBS OR private_dirs)
      message(FATAL_ERROR "axxb module '${name}': a HEADER_ONLY module has no private part")
    endif()
    add_library(${target} INTERFACE)
    target_compile_features(${target} INTERFACE cxx_std_17)
    set(public INTERFACE)
  else()
    add_library(${target} ${M_SOURCES})
    set(public PUBLIC)
  endif()
  add_library(axxb::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} ${public} $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set(public_links "")
  foreach(dep IN LISTS M_DEPENDS)
    list(APPEND public_links axxb::${dep})
  endforeach()
  list(APPEND public_links ${M_PUBLIC_LIBS})
  if(M_HEADER_ONLY)
    target_link_libraries(${target} INTERFACE ${public_links})
  else()
    set(private_links "")
    foreach(dep IN LISTS M_PRIVATE_DEPENDS)
      list(APPEND private_links axxb::${dep})
    endforeach()
    foreach(t IN LISTS M_INTERNAL)
      list(APPEND private_links $<BUILD_INTERFACE:${t}>)
    endforeach()
    list(APPEND private_links ${M_PRIVATE_LIBS} axxb_warnings)
    target_link_libraries(${target} PUBLIC ${public_links} PRIVATE ${private_links})
    if(private_dirs)
      target_include_directories(${target} PRIVATE ${private_dirs})
    endif()
  endif()
  install(TARGETS ${target} EXPORT axxbTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

  set_property(GLOBAL PROPERTY AXXB_MODULE_DECLARED_${name} TRUE)
  set_property(GLOBAL PROPERTY AXXB_MODULE_DIR_${name} "${CMAKE_CURRENT_SOURCE_DIR}")
  set_property(GLOBAL PROPERTY AXXB_MODULE_DEPS_${name} "${M_DEPENDS};${M_PRIVATE_DEPENDS}")
  set_property(GLOBAL PROPERTY AXXB_MODULE_INTERNAL_${name} "${M_INTERNAL}")
  set_property(GLOBAL PROPERTY AXXB_MODULE_PRIVATE_DIRS_${name} "${private_dirs}")
endfunction()

# Writes the declared graph of `modules` to `file` (a CMake script of set() calls read by
# cmake/check_module_graph.cmake). Every module must be declared with axxb_add_module.
function(axxb_write_module_graph file)
  set(modules ${ARGN})
  set(out "# Generated by axxb_write_module_graph (cmake/axxb_add_module.cmake). Do not edit.\n")
  string(APPEND out "set(AXXB_GRAPH_MODULES \"${modules}\")\n")
  get_property(internals GLOBAL PROPERTY AXXB_INTERNAL_TARGETS)
  string(APPEND out "set(AXXB_GRAPH_INTERNALS \"${internals}\")\n")
  foreach(t IN LISTS internals)
    get_property(owner GLOBAL PROPERTY AXXB_INTERNAL_OWNER_${t})
    get_property(dirs GLOBAL PROPERTY AXXB_INTERNAL_DIRS_${t})
    string(APPEND out "set(AXXB_GRAPH_INTERNAL_OWNER_${t} \"${owner}\")\n")
    string(APPEND out "set(AXXB_GRAPH_INTERNAL_DIRS_${t} \"${dirs}\")\n")
  endforeach()
  foreach(m IN LISTS modules)
    get_property(declared GLOBAL PROPERTY AXXB_MODULE_DECLARED_${m})
    if(declared)
      get_property(dir GLOBAL PROPERTY AXXB_MODULE_DIR_${m})
      get_property(deps GLOBAL PROPERTY AXXB_MODULE_DEPS_${m})
      get_property(internal GLOBAL PROPERTY AXXB_MODULE_INTERNAL_${m})
      get_property(private_dirs GLOBAL PROPERTY AXXB_MODULE_PRIVATE_DIRS_${m})
      set(how "axxb_add_module")
    else()
      message(FATAL_ERROR "axxb module '${m}' is not declared with axxb_add_module")
    endif()
    list(REMOVE_ITEM deps "")
    string(APPEND out "set(AXXB_GRAPH_HOW_${m} \"${how}\")\n")
    string(APPEND out "set(AXXB_GRAPH_DIR_${m} \"${dir}\")\n")
    string(APPEND out "set(AXXB_GRAPH_DEPS_${m} \"${deps}\")\n")
    string(APPEND out "set(AXXB_GRAPH_INTERNAL_${m} \"${internal}\")\n")
    string(APPEND out "set(AXXB_GRAPH_PRIVATE_DIRS_${m} \"${private_dirs}\")\n")
  endforeach()
  file(WRITE "${file}" "${out}")
endfunction()
