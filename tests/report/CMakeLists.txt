# The HTML report and its headless-Chromium test (issue 9): a small result folder made by the
# Makefile.pipeline recipes, its report, the browser test (must pass), then the same report with
# one broken .glb (the browser test must fail). Label `browser`; skipped (exit 77) when node,
# Chromium or scripts/report/node_modules are missing (scripts/setup.sh --report, npm ci).
if(DIHEDRA_BUILD_TOOLS)
  add_test(NAME report_browser
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE_DIR:angles2mesh> ${CMAKE_CURRENT_BINARY_DIR}/report_browser)
  set_tests_properties(report_browser PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600
                       ENVIRONMENT OMP_NUM_THREADS=1)
endif()
