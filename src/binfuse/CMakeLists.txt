# Dependency arrows (acyclic): core <- io <- stereo (training reads ROBI scenes); core <- geometry;
# io, stereo, geometry <- fusion <- eval;
# core <- sim (uses io to write); core, geometry <- pose <- eval; core <- report (HTML pieces).
foreach(module core io stereo geometry fusion sim pose eval report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
