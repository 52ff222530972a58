# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(demon VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")

option(DEMON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEMON_NATIVE "Optimise for this machine's processor (-march=native)" OFF)

# -Wshadow: a name that hides another is a bug waiting for the next edit.
add_compile_options(-Wall -Wextra -Wshadow)
# Link-time optimisation in a release build: the event loop's helpers live
# in the files of their concerns (cells, calendar, geometry) and are
# inlined across them (5% fewer instructions per collision, paper set-up).
if(CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT DEMON_SANITIZE)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT demon_ipo OUTPUT demon_ipo_why LANGUAGES C)
  if(demon_ipo)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
  else()
    message(STATUS "No link-time optimisation: ${demon_ipo_why}")
  endif()
endif()
if(DEMON_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DEMON_NATIVE)
  add_compile_options(-march=native)
endif()
# The hardening Debian's policy asks of a packaged binary (dpkg-buildflags,
# lintian's hardening-no-*): checked buffer functions, a read-only GOT
# resolved at start-up, a position-independent executable.  Not with the sanitizers,
# which bring their own checks (fortify would hide their view of memcpy).
option(DEMON_HARDEN "Build with Debian's hardening flags (fortify, relro, bindnow, PIE)" ON)
if(DEMON_HARDEN AND NOT DEMON_SANITIZE)
  include(CheckPIESupported)
  check_pie_supported(LANGUAGES C)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-U_FORTIFY_SOURCE -D_FORTIFY_SOURCE=2)
  add_link_options(-Wl,-z,relro,-z,now)
endif()

find_package(Lua 5.4 REQUIRED)
find_package(GSL REQUIRED)
set(CURSES_NEED_WIDE TRUE)
set(CURSES_NEED_NCURSES TRUE)
find_package(Curses REQUIRED)

# The shared helpers (src/util/): plain C that any layer may use — the
# atomic file write, the hash, the clock.  lua_call.c, the one that knows
# Lua, goes into the program instead.
add_library(demon_util STATIC src/util/atomic.c src/util/budget.c src/util/clock.c)
target_include_directories(demon_util PUBLIC src)
target_compile_definitions(demon_util PRIVATE _POSIX_C_SOURCE=200809L)

# The engine: pure C physics, a library of its own so tests can link it alone.
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS src/engine/*.c)
add_library(demon_engine STATIC ${ENGINE_SOURCES})
target_include_directories(demon_engine PUBLIC src/engine)
target_link_libraries(demon_engine PUBLIC demon_util GSL::gsl m)
# The version lives here only, in project(); the engine tells it (dm_version).
target_compile_definitions(demon_engine PRIVATE _POSIX_C_SOURCE=200809L
                           DEMON_VERSION="${PROJECT_VERSION}")
# The engine never reads errno, so sqrt can be the bare instruction.
target_compile_options(demon_engine PRIVATE -fno-math-errno)
# Never a fused multiply-add: the search's paths (portable, AVX2, AVX-512,
# search.c) must round every product alike to give the same run.
target_compile_options(demon_engine PRIVATE -ffp-contract=off)

# The analysis numerics (src/analysis/): pure C and GSL like the engine,
# for the theory beside the simulation (the Markov-chain solver).
file(GLOB ANALYSIS_SOURCES CONFIGURE_DEPENDS src/analysis/*.c)
add_library(demon_analysis STATIC ${ANALYSIS_SOURCES})
target_include_directories(demon_analysis PUBLIC src/analysis)
target_link_libraries(demon_analysis PUBLIC demon_util GSL::gsl m)

# The Lua-side library (lua/*.lua), embedded in the binary as C strings.
file(GLOB LUA_LIBRARY CONFIGURE_DEPENDS lua/*.lua)
set(EMBEDDED_C ${CMAKE_BINARY_DIR}/embedded_lua.c)
add_custom_command(
  OUTPUT ${EMBEDDED_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED_C} "-DFILES=${LUA_LIBRARY}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${LUA_LIBRARY} ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the Lua library"
  VERBATIM)

# The git commit built from, for `demon --version`: looked up at every build.
set(COMMIT_C ${CMAKE_BINARY_DIR}/demon_commit.c)
add_custom_target(demon_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${COMMIT_C}
          -P ${CMAKE_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${COMMIT_C}
  COMMENT "Looking up the git commit"
  VERBATIM)

file(GLOB BINDING_SOURCES CONFIGURE_DEPENDS src/lua/*.c)
file(GLOB TUI_SOURCES CONFIGURE_DEPENDS src/tui/*.c)
add_executable(demon src/main.c src/bench.c src/bench_against.c src/util/lua_call.c ${BINDING_SOURCES} ${TUI_SOURCES} ${EMBEDDED_C} ${COMMIT_C})
add_dependencies(demon demon_commit)
target_include_directories(demon PRIVATE src src/lua src/tui ${LUA_INCLUDE_DIR} ${CURSES_INCLUDE_DIRS})
target_link_libraries(demon PRIVATE demon_engine demon_analysis ${LUA_LIBRARIES} ${CURSES_LIBRARIES})
target_compile_definitions(demon PRIVATE _POSIX_C_SOURCE=200809L _XOPEN_SOURCE_EXTENDED)

enable_testing()
add_subdirectory(tests)

# ** Installing: cmake --install build [--prefix P] *************************
# The binary (the Lua library is inside it), the man page, and under
# share/demon/ the scenarios and the documentation (README.md at the top so
# that its links to docs/ still lead somewhere).
# Installing builds nothing (cmake --install never does): cpack, and the test
# that runs it while other tests use build/demon, pack what was built.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY TRUE)
include(GNUInstallDirs)
install(TARGETS demon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The installed binary without its .comment section (the compiler's name,
# from every object and the C start-up files), as Debian's dh_strip does.
if(CMAKE_OBJCOPY)
  install(CODE "set(demon_objcopy \"${CMAKE_OBJCOPY}\")\nset(demon_bin \"${CMAKE_INSTALL_BINDIR}/demon\")")
  install(CODE [[
    if(IS_ABSOLUTE "${demon_bin}")
      set(demon_bin "$ENV{DESTDIR}${demon_bin}")
    else()
      set(demon_bin "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${demon_bin}")
    endif()
    execute_process(COMMAND "${demon_objcopy}" --remove-section=.comment "${demon_bin}" RESULT_VARIABLE st)
    if(NOT st EQUAL 0)
      message(FATAL_ERROR "objcopy --remove-section=.comment ${demon_bin} failed")
    endif()
  ]])
endif()
set(MAN_PAGE ${CMAKE_SOURCE_DIR}/docs/demon.1)
find_program(GZIP gzip)
if(GZIP)           # compressed, as Debian's man pages are
  set(MAN_PAGE ${CMAKE_BINARY_DIR}/demon.1.gz)
  add_custom_command(OUTPUT ${MAN_PAGE}
    COMMAND sh -c "${GZIP} -9n -c '${CMAKE_SOURCE_DIR}/docs/demon.1' > '${MAN_PAGE}'"
    DEPENDS ${CMAKE_SOURCE_DIR}/docs/demon.1
    VERBATIM)
  add_custom_target(manpage ALL DEPENDS ${MAN_PAGE})
endif()
install(FILES ${MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
set(DEMON_SHARE ${CMAKE_INSTALL_DATADIR}/demon)
install(DIRECTORY scenarios/ DESTINATION ${DEMON_SHARE}/scenarios)
# The documentation where Debian keeps it, share/doc/demon/ (README.md at
# the top, so that its links to docs/ still lead somewhere), with the
# license (copyright, machine-readable: the GPL itself is in Debian's
# /usr/share/common-licenses), and the changelog;
# docs/screens.sh, a tool for the docs' authors, stays in the sources.
# The maintainer is a cache variable: whoever builds a package for others
# sets it (-DDEMON_MAINTAINER="Name <address>"); the default names no one,
# on a reserved domain (RFC 2606 .invalid) that never delivers.
set(DEMON_MAINTAINER "demon packager (unset) <packager@demon.invalid>" CACHE STRING
    "Maintainer of the Debian package: \"Name <address>\"")
if(DEMON_MAINTAINER MATCHES "\\.invalid>$")
  message(STATUS "Package maintainer: ${DEMON_MAINTAINER} (a placeholder: -DDEMON_MAINTAINER=\"Name <address>\" names one)")
endif()
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        PATTERN demon.1 EXCLUDE PATTERN screens.sh EXCLUDE)
configure_file(packaging/copyright ${CMAKE_BINARY_DIR}/copyright @ONLY)
configure_file(packaging/changelog ${CMAKE_BINARY_DIR}/changelog @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
if(GZIP)
  set(CHANGELOG_GZ ${CMAKE_BINARY_DIR}/changelog.gz)
  add_custom_command(OUTPUT ${CHANGELOG_GZ}
    COMMAND sh -c "${GZIP} -9n -c '${CMAKE_BINARY_DIR}/changelog' > '${CHANGELOG_GZ}'"
    DEPENDS ${CMAKE_BINARY_DIR}/changelog
    VERBATIM)
  add_custom_target(changelog ALL DEPENDS ${CHANGELOG_GZ})
  install(FILES ${CHANGELOG_GZ} DESTINATION ${CMAKE_INSTALL_DOCDIR})
else()
  install(FILES ${CMAKE_BINARY_DIR}/changelog DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()

# ** The Debian package: cd build && cpack -G DEB ***************************
# lintian on the .deb says nothing (tests/cli/package.sh runs it).
set(CPACK_PACKAGE_NAME demon)
set(CPACK_PACKAGE_CONTACT "${DEMON_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "event-driven molecular dynamics of vibrated granular gases, scripted in Lua")
# The extended description (cpack puts the summary above it): lines of at
# most 80 characters, as written.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "demon is an exact event-driven simulation of inelastic hard disks of several
species in a box shaken by saw-tooth walls and split by separating walls:
Barrat and Trizac's Maxwell demon for granular mixtures, where the left-right
symmetry breaks as the number of grains grows.  There is no time step: every
collision is computed exactly.
.
Simulations are Lua 5.4 scripts.  The package holds the paper's figures as
scripts, sweeps over parameters and seeds (local, GNU parallel or Slurm), a
live terminal view and a benchmark.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)               # demon_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gnuplot-nox, parallel")
# The runtime dependencies from the libraries the binary links, as
# dpkg-shlibdeps (dpkg-dev, part of build-essential) finds them; the
# Debian 12 names by hand where it is missing.
find_program(DPKG_SHLIBDEPS dpkg-shlibdeps)
if(DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6, liblua5.4-0, libgsl27, libgslcblas0, libncursesw6, libtinfo6")
endif()
# cpack --config CPackSourceConfig.cmake: the sources without build output
# (its demon --version says commit "unknown": there is no .git in it).
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/\\\\.git" "/build" "/out/" "\\\\.swp$")
include(CPack)
