# axxb::invariants: Euclidean-group invariants of motions, pose-stream interpolation, time offset
# (and clock drift) between asynchronous streams, the ZNCC they are aligned by, correspondence by
# invariant matching, and data selection (docs/math.md 7 and 12; the data selection of Ma and
# Chirikjian's review, Section 4.1). FFTW is used only inside src/time_alignment.cc.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)

# FFTW is linked PRIVATE; a static libaxxb_invariants.a still carries it as $<LINK_ONLY:...>, so
# axxbConfig.cmake must find fftw3 with pkg-config as well.
axxb_add_module(invariants
  SOURCES
    src/stream.cc
    src/screw_invariants.cc
    src/time_alignment.cc
    src/matching.cc
    src/selection.cc
    src/zncc.cc
    src/alignment_evidence.cc
  DEPENDS lie stats
  PRIVATE_LIBS PkgConfig::FFTW
)
