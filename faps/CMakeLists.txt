# faps: MPEG-4 facial animation core (no GPU). See include/faps/*.h.
add_library(th_faps STATIC
  src/fap_table.cpp
  src/fap_stream.cpp
  src/fdp.cpp
  src/fapu.cpp
  src/face_fapu.cpp
  src/high_level.cpp
  src/face_rig.cpp
  src/demo_stream.cpp
  src/zone_builder.cpp
  src/arkit.cpp
)
target_include_directories(th_faps PUBLIC include)
target_link_libraries(th_faps PUBLIC th_common Eigen3::Eigen PRIVATE PkgConfig::PUGIXML th_warnings)
