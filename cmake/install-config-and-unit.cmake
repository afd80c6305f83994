# Run by `cmake --install` (install(SCRIPT) in CMakeLists.txt): installs the
# config and the systemd unit, whose paths must follow the prefix given at
# install time (`--prefix`), which may not be the one configured.
#
# In: TOONFACE_SOURCE_DIR, and GNUInstallDirs' CMAKE_INSTALL_BINDIR,
# CMAKE_INSTALL_SYSCONFDIR and CMAKE_INSTALL_DOCDIR as configured (relative
# to the prefix, or absolute).

function(toonface_full_dir out dir)
  if(NOT IS_ABSOLUTE "${dir}")
    set(dir "${CMAKE_INSTALL_PREFIX}/${dir}")
  endif()
  cmake_path(SET dir NORMALIZE "${dir}")
  set(${out} "${dir}" PARENT_SCOPE)
endfunction()

toonface_full_dir(TOONFACE_FULL_BINDIR "${CMAKE_INSTALL_BINDIR}")
toonface_full_dir(TOONFACE_FULL_DOCDIR "${CMAKE_INSTALL_DOCDIR}")
include("${TOONFACE_SOURCE_DIR}/cmake/config-dir.cmake")
toonface_config_dir(config_dir "${CMAKE_INSTALL_PREFIX}" "${CMAKE_INSTALL_SYSCONFDIR}")
set(TOONFACE_CONFIG_FILE "${config_dir}/toonface.toml")

# The config is the user's once installed: an edited file is kept, as a
# package keeps a changed conffile, and the new default goes beside it. A
# file still equal to the previous default takes the new one.
set(staged_config "$ENV{DESTDIR}${TOONFACE_CONFIG_FILE}")
set(take_default TRUE)
if(EXISTS "${staged_config}")
  set(take_default FALSE)
  if(EXISTS "${staged_config}.default")
    file(SHA256 "${staged_config}" current)
    file(SHA256 "${staged_config}.default" previous_default)
    if(current STREQUAL previous_default)
      set(take_default TRUE)
    endif()
  endif()
endif()
file(INSTALL "${TOONFACE_SOURCE_DIR}/config/toonface.toml" DESTINATION "${config_dir}"
     RENAME toonface.toml.default)
if(take_default)
  file(INSTALL "${TOONFACE_SOURCE_DIR}/config/toonface.toml" DESTINATION "${config_dir}")
else()
  message(STATUS "Kept: ${staged_config} (edited; the new default is toonface.toml.default)")
endif()

# Written straight to its place, not through a copy in the build tree (which
# `sudo cmake --install` would leave owned by root), and listed in the
# manifest as file(INSTALL) does.
set(unit "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/systemd/system/toonface.service")
cmake_path(SET unit NORMALIZE "${unit}")
message(STATUS "Installing: ${unit}")
configure_file("${TOONFACE_SOURCE_DIR}/systemd/toonface.service.in" "${unit}" @ONLY)
list(APPEND CMAKE_INSTALL_MANIFEST_FILES "${unit}")
