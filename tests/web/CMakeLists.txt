# The live view through its HTTP interface (Node) and in a real browser (chromium + puppeteer-core),
# the Foxglove bridge against Foxglove's own client (@foxglove/ws-protocol);
# the screenshots land in the build tree (tests/web/screenshots).
foreach(name http viewer view foxglove)
  set(extra "")
  if(name STREQUAL viewer OR name STREQUAL view)
    set(extra needs-browser)
  elseif(name STREQUAL foxglove)
    set(extra needs-modules)
  endif()
  add_test(NAME web.${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:stereonav> ${CMAKE_CURRENT_BINARY_DIR}/screenshots
                   ${name}.test.mjs ${extra})
  set_tests_properties(web.${name} PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
