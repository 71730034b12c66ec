# The HTML report's 3D viewer (web/src/viewer.js + three.js from npm), bundled with esbuild into
# <build>/share/binfuse/report_viewer.js, which `binfuse report` inlines into each report. The npm
# packages are installed at set-up time (scripts/install-web-deps.sh, run by `make deps`), never
# by the build: without web/node_modules the bundle is skipped with a warning and reports say
# that their 3D viewer is missing.
find_program(BINFUSE_NODE node)
set(BINFUSE_VIEWER_JS "${PROJECT_BINARY_DIR}/share/binfuse/report_viewer.js")
set(web_dir "${PROJECT_SOURCE_DIR}/web")
if(NOT BINFUSE_NODE)
  message(WARNING "node not found: the HTML report's 3D viewer is not bundled (apt-get install nodejs npm)")
elseif(NOT EXISTS "${web_dir}/node_modules/three" OR NOT EXISTS "${web_dir}/node_modules/esbuild")
  message(WARNING "web/node_modules is missing: the HTML report's 3D viewer is not bundled "
                  "(run scripts/install-web-deps.sh, or make deps, then re-run cmake)")
else()
  add_custom_command(
    OUTPUT "${BINFUSE_VIEWER_JS}"
    COMMAND "${BINFUSE_NODE}" build.mjs "${BINFUSE_VIEWER_JS}"
    WORKING_DIRECTORY "${web_dir}"
    DEPENDS "${web_dir}/src/viewer.js" "${web_dir}/build.mjs" "${web_dir}/package-lock.json"
    COMMENT "Bundling the report viewer (three.js) -> share/binfuse/report_viewer.js"
    VERBATIM)
  add_custom_target(report_viewer ALL DEPENDS "${BINFUSE_VIEWER_JS}")
endif()
