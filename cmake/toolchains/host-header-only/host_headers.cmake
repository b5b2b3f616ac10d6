# tiltctl_host_headers(OUT NAME): a directory holding only the host's /usr/include/NAME (a
# link), for a header-only dependency of a cross build. Putting the host's /usr/include itself
# on the target compiler's path would mix the host's C library headers into the target's.
function(tiltctl_host_headers out name)
  set(src /usr/include/${name})
  if(NOT EXISTS ${src})
    message(FATAL_ERROR "cross build: ${src} not found (install the host's Debian package)")
  endif()
  set(dir ${CMAKE_BINARY_DIR}/host-headers)
  file(MAKE_DIRECTORY ${dir})
  if(NOT EXISTS ${dir}/${name})
    file(CREATE_LINK ${src} ${dir}/${name} SYMBOLIC)
  endif()
  set(${out} ${dir} PARENT_SCOPE)
endfunction()
