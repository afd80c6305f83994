# The folder of toonface's config for an install prefix, used when
# configuring (`toonface run`'s default --config) and when installing (the
# config and the unit, for the prefix given to `cmake --install --prefix`).
#
# The system prefixes (/, /usr, /usr/local) keep it in /etc/toonface, where
# an admin looks for a daemon's config and where earlier installs put it:
# unlike GNUInstallDirs, which gives /usr/local/etc for /usr/local, so that a
# reinstall does not leave an edited /etc/toonface/toonface.toml unread. An
# absolute CMAKE_INSTALL_SYSCONFDIR is taken as it is; /opt/NAME uses
# /etc/opt/NAME (as GNUInstallDirs does); any other prefix PREFIX/etc, so an
# install into a private folder writes nothing outside it.
function(toonface_config_dir out prefix sysconfdir)
  if(IS_ABSOLUTE "${sysconfdir}")
    set(dir "${sysconfdir}")
  elseif(prefix MATCHES "^/((usr|usr/local)/?)?$")
    set(dir "/${sysconfdir}")
  elseif(prefix MATCHES "^/opt/(.*)$")
    set(dir "/${sysconfdir}/opt/${CMAKE_MATCH_1}")
  else()
    set(dir "${prefix}/${sysconfdir}")
  endif()
  cmake_path(SET dir NORMALIZE "${dir}/toonface")
  set(${out} "${dir}" PARENT_SCOPE)
endfunction()
