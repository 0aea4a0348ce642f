# axxb::invariants: Euclidean-group invariants of motions, pose-stream interpolation, time offset
# (and clock drift) between asynchronous streams, correspondence by invariant matching, and data
# selection (MATH.md 7, review 4.1). FFTW is used only inside src/time_alignment.cc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)

add_library(axxb_invariants
  src/stream.cc
  src/screw_invariants.cc
  src/time_alignment.cc
  src/matching.cc
  src/selection.cc
  src/zncc.cc
)
add_library(axxb::invariants ALIAS axxb_invariants)
set_target_properties(axxb_invariants PROPERTIES EXPORT_NAME invariants)
target_include_directories(axxb_invariants PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# FFTW is linked PRIVATE; a static libaxxb_invariants.a still carries it as $<LINK_ONLY:...>, so
# axxbConfig.cmake must find fftw3 with pkg-config as well.
target_link_libraries(axxb_invariants PUBLIC axxb::lie axxb::stats PRIVATE PkgConfig::FFTW axxb_warnings)
install(TARGETS axxb_invariants EXPORT axxbTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
