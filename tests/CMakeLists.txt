# SPDX-License-Identifier: GPL-3.0-or-later
# Every test is found by its place, so adding a file adds a test:
#   tests/engine/*.c  C programs linked against the engine alone (exit 0 = pass)
#   tests/util/*.c    C programs for the shared helpers (src/util/)
#   tests/lua/*.lua   scripts run by the demon command (an error = fail),
#                     sharing tests/lua/lib/testlib.lua
#   tests/cli/*.sh    shell scripts given the demon binary as $1
file(GLOB ENGINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/*.c)
foreach(src IN LISTS ENGINE_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_${name} ${src})
  target_include_directories(test_${name} PRIVATE ${CMAKE_SOURCE_DIR}/src/engine ${CMAKE_CURRENT_SOURCE_DIR}/engine)
  target_link_libraries(test_${name} PRIVATE demon_engine)
  add_test(NAME engine.${name} COMMAND test_${name})
endforeach()

# tests/util/*.c: the shared helpers of src/util/, given the data folder.
file(GLOB UTIL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/util/*.c)
foreach(src IN LISTS UTIL_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_util_${name} ${src})
  target_include_directories(test_util_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/engine)
  target_link_libraries(test_util_${name} PRIVATE demon_engine)
  add_test(NAME util.${name} COMMAND test_util_${name} ${CMAKE_CURRENT_SOURCE_DIR}/data
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# tests/lua/*.lua: their shared preamble, tests/lua/lib/testlib.lua, is found
# through LUA_PATH (";;" keeps Lua's default path after it).  A failed check
# prints "FAIL: ..." and T.done() raises; the regular expression fails the
# test on that line too, should a script end without T.done().
file(GLOB LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/*.lua)
foreach(src IN LISTS LUA_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME lua.${name} COMMAND demon ${src} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(lua.${name} PROPERTIES
    ENVIRONMENT "LUA_PATH=${CMAKE_CURRENT_SOURCE_DIR}/lua/lib/?.lua\\;\\;"
    FAIL_REGULAR_EXPRESSION "(^|\n)FAIL: ")
endforeach()

file(GLOB CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(src IN LISTS CLI_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${src} $<TARGET_FILE:demon> WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
