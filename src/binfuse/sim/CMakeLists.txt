# Simulator (SPEC §11): procedural parts, Bullet piles, ROBI dome, Embree active-stereo renderer,
# SGBM matcher and the scene generator that writes the ROBI layout.
find_package(embree 3 REQUIRED)
find_package(Bullet REQUIRED)
set(binfuse_sim_deps binfuse::core binfuse::io embree ${BULLET_LIBRARIES} binfuse_opencv TBB::tbb
    nlohmann_json::nlohmann_json spdlog::spdlog)
binfuse_module(NAME sim DEPS ${binfuse_sim_deps})
# Debian's BulletConfig.cmake gives the include folder relative to BULLET_ROOT_DIR.
set(binfuse_bullet_includes)
foreach(dir ${BULLET_INCLUDE_DIRS})
  if(IS_ABSOLUTE ${dir})
    list(APPEND binfuse_bullet_includes ${dir})
  else()
    list(APPEND binfuse_bullet_includes ${BULLET_ROOT_DIR}/${dir})
  endif()
endforeach()
target_include_directories(binfuse_sim SYSTEM PUBLIC ${binfuse_bullet_includes})
