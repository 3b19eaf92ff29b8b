# The three.js viewer, bundled at build time: `npm ci` in viewer/ (three, esbuild and
# playwright-core from the npm registry, pinned by package-lock.json), then esbuild bundles
# src/*.js with three into one script, ${CMAKE_CURRENT_BINARY_DIR}/dist/viewer.js, that
# `posture view` and `posture snapshot` embed in the pages they write (read at run time from this
# build tree, or from $POSTURE_VIEWER_JS). Needs node and npm (scripts/setup --with-viewer); without
# them the viewer is not built and `posture view` says so.
find_program(POSTURE_NODE node)
find_program(POSTURE_NPM npm)
find_program(POSTURE_CHROMIUM NAMES chromium chromium-browser)
find_program(POSTURE_BLENDER blender)  # optional: the Blender import test (scripts/setup --with-blender)
set(POSTURE_VIEWER_JS "${CMAKE_CURRENT_BINARY_DIR}/dist/viewer.js")

# Paths the CLI needs at run time (compiled into viewer_page.cpp only).
set_property(SOURCE ${CMAKE_SOURCE_DIR}/apps/posture/viewer_page.cpp TARGET_DIRECTORY posture APPEND PROPERTY
  COMPILE_DEFINITIONS POSTURE_VIEWER_JS="${POSTURE_VIEWER_JS}" POSTURE_CHROMIUM="${POSTURE_CHROMIUM}")

# The CLI tests drive the viewer (and the BVH check) through node and Chromium; they skip those
# checks when node or the bundle is missing.
if(TARGET test_apps)
  target_compile_definitions(test_apps PRIVATE POSTURE_VIEWER_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    POSTURE_VIEWER_JS="${POSTURE_VIEWER_JS}" POSTURE_NODE="${POSTURE_NODE}"
    POSTURE_BLENDER="${POSTURE_BLENDER}" POSTURE_TESTS_APPS_DIR="${CMAKE_SOURCE_DIR}/tests/apps")
endif()

if(NOT POSTURE_NODE OR NOT POSTURE_NPM)
  message(STATUS "posture: node/npm not found: the viewer is not built (scripts/setup --with-viewer)")
  return()
endif()

set(stamp "${CMAKE_CURRENT_BINARY_DIR}/npm-ci.stamp")
add_custom_command(OUTPUT ${stamp}
  COMMAND ${POSTURE_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "viewer: npm ci (three, esbuild, playwright-core)"
  VERBATIM)

file(GLOB viewer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
add_custom_command(OUTPUT ${POSTURE_VIEWER_JS}
  COMMAND ${POSTURE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${POSTURE_VIEWER_JS}
  DEPENDS ${stamp} ${viewer_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "viewer: bundling three.js and the viewer into dist/viewer.js"
  VERBATIM)
add_custom_target(posture_viewer ALL DEPENDS ${POSTURE_VIEWER_JS})

if(TARGET test_apps)
  add_dependencies(test_apps posture_viewer)
endif()
