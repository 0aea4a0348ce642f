# cmake/check_module_graph.cmake: the module_graph test. Fails when a module's source or header
# includes a header that its declaration (axxb_add_module, cmake/axxb_add_module.cmake) does not
# allow. Run as
#   cmake -DGRAPH=<build>/axxb_module_graph.cmake -P cmake/check_module_graph.cmake
#
# Rules, for every file under a module's folder:
#  * #include "axxb/<m>/..." or <axxb/<m>/...>: m must be the module itself or reachable from it
#    through the declared dependencies (public and private; the graph is a DAG by construction,
#    so reachable means "below it"). The umbrella <axxb/axxb.h> is never allowed in a module.
#  * a quoted include of any other name must resolve to the including file's folder, the
#    module's own include/, src/ or internal/ folder, a declared PRIVATE_INCLUDE_DIRS folder, or
#    a declared INTERNAL target of a module below it (reported: these are the few places where a
#    module sees another's private headers). A name that resolves only into another module's
#    folder is a reach into its private files and fails; an unresolvable one fails too.
#  * angle-bracket includes of other names are third-party or system headers: not checked.
cmake_minimum_required(VERSION 3.20)
if(NOT GRAPH OR NOT EXISTS "${GRAPH}")
  message(FATAL_ERROR "check_module_graph: pass -DGRAPH=<file written by axxb_write_module_graph>")
endif()
include("${GRAPH}")

# Reachable modules of each module (depth-first over the declared dependencies).
function(reachable m out)
  set(seen "")
  set(stack ${AXXB_GRAPH_DEPS_${m}})
  while(stack)
    list(POP_BACK stack d)
    if(NOT d IN_LIST seen)
      list(APPEND seen ${d})
      list(APPEND stack ${AXXB_GRAPH_DEPS_${d}})
    endif()
  endwhile()
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()

set(violations 0)
set(report "")
foreach(m IN LISTS AXXB_GRAPH_MODULES)
  reachable(${m} below)
  set(allowed ${m} ${below})
  set(dir "${AXXB_GRAPH_DIR_${m}}")
  set(own_dirs "${dir}/include" "${dir}/src" "${dir}/internal" ${AXXB_GRAPH_PRIVATE_DIRS_${m}})
  file(GLOB_RECURSE files LIST_DIRECTORIES false "${dir}/*.h" "${dir}/*.hpp" "${dir}/*.cc"
       "${dir}/*.cpp")
  list(SORT files)
  foreach(f IN LISTS files)
    file(RELATIVE_PATH rel "${dir}/.." "${f}")
    get_filename_component(fdir "${f}" DIRECTORY)
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS lines)
      if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]+)[>\"]")
        continue()
      endif()
      set(delim "${CMAKE_MATCH_1}")
      set(path "${CMAKE_MATCH_2}")
      if(path STREQUAL "axxb/axxb.h")
        string(APPEND report "VIOLATION: ${rel}: ${m} may not include the umbrella ${path}\n")
        math(EXPR violations "${violations} + 1")
      elseif(path MATCHES "^axxb/([^/]+)/")
        set(target_module "${CMAKE_MATCH_1}")
        if(NOT target_module IN_LIST allowed)
          string(APPEND report "VIOLATION: ${rel}: ${m} may not include ${path} (module "
                               "'${target_module}' is not below '${m}'; allowed: ${allowed})\n")
          math(EXPR violations "${violations} + 1")
        endif()
      elseif(delim STREQUAL "\"")
        set(found "")
        foreach(d IN ITEMS "${fdir}" ${own_dirs})
          if(EXISTS "${d}/${path}")
            set(found own)
            break()
          endif()
        endforeach()
        if(NOT found)
          foreach(t IN LISTS AXXB_GRAPH_INTERNAL_${m})
            foreach(d IN LISTS AXXB_GRAPH_INTERNAL_DIRS_${t})
              if(NOT found AND EXISTS "${d}/${path}")
                set(owner "${AXXB_GRAPH_INTERNAL_OWNER_${t}}")
                if(owner IN_LIST allowed)
                  set(found internal)
                  string(APPEND report "internal: ${rel}: ${m} includes ${path} of module "
                                       "'${owner}' through its declared internal target ${t}\n")
                else()
                  set(found bad)
                  string(APPEND report "VIOLATION: ${rel}: ${m} includes ${path} through ${t}, "
                                       "but its owner '${owner}' is not below '${m}'\n")
                  math(EXPR violations "${violations} + 1")
                endif()
              endif()
            endforeach()
          endforeach()
        endif()
        if(NOT found)
          set(owner "")
          foreach(o IN LISTS AXXB_GRAPH_MODULES)
            if(NOT owner AND NOT o STREQUAL m)
              foreach(sub src internal include)
                if(NOT owner AND EXISTS "${AXXB_GRAPH_DIR_${o}}/${sub}/${path}")
                  set(owner "${o}")
                endif()
              endforeach()
            endif()
          endforeach()
          if(owner)
            string(APPEND report "VIOLATION: ${rel}: ${m} includes private header ${path} of "
                                 "module '${owner}' (declare an axxb_add_internal_target and "
                                 "list it as INTERNAL, or include its public header)\n")
          else()
            string(APPEND report "VIOLATION: ${rel}: ${m} includes \"${path}\", which resolves "
                                 "to none of its own or declared include folders\n")
          endif()
          math(EXPR violations "${violations} + 1")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

list(LENGTH AXXB_GRAPH_MODULES n)
foreach(m IN LISTS AXXB_GRAPH_MODULES)
  string(REPLACE ";" " " deps "${AXXB_GRAPH_DEPS_${m}}")
  string(APPEND report "graph: ${m} -> {${deps}}\n")
endforeach()
message("${report}")
if(violations GREATER 0)
  message(FATAL_ERROR "module graph: ${violations} include(s) break the declared dependencies")
endif()
message("module graph: ${n} modules, every include allowed by its declaration")
