# The live view through its HTTP interface (Node) and in a real browser (chromium + puppeteer-core);
# the screenshots land in the build tree (tests/web/screenshots).
foreach(name http viewer)
  set(extra "")
  if(name STREQUAL viewer)
    set(extra needs-browser)
  endif()
  add_test(NAME web.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/screenshots
                   ${name}.test.mjs ${extra})
  set_tests_properties(web.${name} PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
