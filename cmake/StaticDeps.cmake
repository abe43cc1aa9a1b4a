# CURESIM_STATIC_DEPS: link HDF5 (with its high-level library), yaml-cpp, their compression
# libraries (szip/libaec, zlib) and the C++ runtime (libstdc++, libgcc) statically; glibc stays
# dynamic. Debian's shared HDF5 pulls in curl, TLS, Kerberos, LDAP and some forty libraries in all,
# whose loading and relocation is most of a short run's start-up (docs/performance.md).
#
# NLopt stays shared: Debian ships no static archive of it (libnlopt-dev has libnlopt.so alone).
# It needs only libm and libc, so it adds one library and no C++ runtime.
#
# Defines the imported targets curesim::hdf5, curesim::hdf5_hl and curesim::yaml-cpp on Debian's
# archives and points HDF5_C_LIBRARIES, HDF5_HL_LIBRARIES and CURESIM_YAML_CPP at them, so that
# every user of those (lib/, tests/, bench/) links the same way. The imported targets carry the
# archives' own dependencies, so the link line lists each archive before what it needs.

set(_curesim_libdirs /usr/lib/x86_64-linux-gnu/hdf5/serial /usr/lib/x86_64-linux-gnu
    /usr/lib64 /usr/lib)

function(_curesim_find_archive var)
  find_library(${var} NAMES ${ARGN} PATHS ${_curesim_libdirs} NO_CACHE)
  if(NOT ${var})
    list(JOIN ARGN " or " names)
    message(FATAL_ERROR
      "CURESIM_STATIC_DEPS: no static archive ${names}; install it (scripts/install-deps.sh) "
      "or configure with -DCURESIM_STATIC_DEPS=OFF for the shared build")
  endif()
  set(${var} ${${var}} PARENT_SCOPE)
endfunction()

# find_library takes a full file name literally, so only the archives match.
_curesim_find_archive(CURESIM_HDF5_ARCHIVE libhdf5_serial.a libhdf5.a)
_curesim_find_archive(CURESIM_HDF5_HL_ARCHIVE libhdf5_serial_hl.a libhdf5_hl.a)
_curesim_find_archive(CURESIM_SZ_ARCHIVE libsz.a)
_curesim_find_archive(CURESIM_AEC_ARCHIVE libaec.a)
_curesim_find_archive(CURESIM_Z_ARCHIVE libz.a)
_curesim_find_archive(CURESIM_YAML_CPP_ARCHIVE libyaml-cpp.a)

add_library(curesim::aec STATIC IMPORTED)
set_target_properties(curesim::aec PROPERTIES IMPORTED_LOCATION ${CURESIM_AEC_ARCHIVE})
add_library(curesim::sz STATIC IMPORTED)
set_target_properties(curesim::sz PROPERTIES IMPORTED_LOCATION ${CURESIM_SZ_ARCHIVE}
                      INTERFACE_LINK_LIBRARIES curesim::aec)
add_library(curesim::z STATIC IMPORTED)
set_target_properties(curesim::z PROPERTIES IMPORTED_LOCATION ${CURESIM_Z_ARCHIVE})

# The read-only S3 driver (curl, libcrypto) that Debian's HDF5 settings list is not pulled in:
# nothing of curesim refers to it, and a static link takes only the objects referred to.
add_library(curesim::hdf5 STATIC IMPORTED)
set_target_properties(curesim::hdf5 PROPERTIES
  IMPORTED_LOCATION ${CURESIM_HDF5_ARCHIVE}
  INTERFACE_INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}"
  INTERFACE_LINK_LIBRARIES "curesim::sz;curesim::z;Threads::Threads;${CMAKE_DL_LIBS};m")
add_library(curesim::hdf5_hl STATIC IMPORTED)
set_target_properties(curesim::hdf5_hl PROPERTIES
  IMPORTED_LOCATION ${CURESIM_HDF5_HL_ARCHIVE}
  INTERFACE_LINK_LIBRARIES curesim::hdf5)

get_target_property(_curesim_yaml_cpp_includes yaml-cpp INTERFACE_INCLUDE_DIRECTORIES)
add_library(curesim::yaml-cpp STATIC IMPORTED)
set_target_properties(curesim::yaml-cpp PROPERTIES
  IMPORTED_LOCATION ${CURESIM_YAML_CPP_ARCHIVE}
  INTERFACE_INCLUDE_DIRECTORIES "${_curesim_yaml_cpp_includes}")

set(HDF5_C_LIBRARIES curesim::hdf5)
set(HDF5_HL_LIBRARIES curesim::hdf5_hl)
set(CURESIM_YAML_CPP curesim::yaml-cpp)

# The C++ runtime: with it static, the executables need no libstdc++.so or libgcc_s.so (NLopt, the
# one shared library left, is C). Every executable of this tree gets it, so the tests run the
# same code as curesim.
add_link_options(-static-libstdc++ -static-libgcc)
# Not position-independent: a PIE's 5,700 relative relocations (vtables, typeinfo, HDF5's and
# CLI11's tables) are applied by the loader at every start, which writes, and so faults in, every
# page of the binary's relocated data; without PIE they are resolved at link time. `curesim
# --version`: 139 -> 117 page faults, the loader's start-up 2.1M -> 0.34M cycles
# (`LD_DEBUG=statistics`).
add_link_options(-no-pie)
