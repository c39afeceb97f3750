# The report page of `tubecert reproduce` (docs/evaluation.md "The report page"): three pages
# written once (report_pages), then checked without a browser (report_page_html, always) and
# in headless Chromium (report_page_browser; skipped, with a message, where Chromium is not
# installed: exit 77).
set(TUBECERT_REPORT_PAGES ${CMAKE_CURRENT_BINARY_DIR}/pages)
add_test(NAME report_pages
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_report_pages.sh generate $<TARGET_FILE:tubecert_cli> ${PROJECT_SOURCE_DIR}
                 ${TUBECERT_REPORT_PAGES})
set_tests_properties(report_pages PROPERTIES FIXTURES_SETUP tubecert_report_pages)
add_test(NAME report_page_html COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_report_pages.sh html ${TUBECERT_REPORT_PAGES})
add_test(NAME report_page_browser COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_report_pages.sh browser ${TUBECERT_REPORT_PAGES})
set_tests_properties(report_page_html report_page_browser PROPERTIES FIXTURES_REQUIRED tubecert_report_pages)
set_tests_properties(report_page_browser PROPERTIES SKIP_RETURN_CODE 77)
