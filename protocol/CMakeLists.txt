# tether_protocol: the wire. IDL types (idlc), DDS wrappers and QoS, DDS Security, control
# authority, validation, link metrics, impairment injection, peers of another wire version;
# apps/: link_emulator.
if(NOT COMMAND idlc_generate)
  message(FATAL_ERROR "protocol: idlc_generate not found (CycloneDDS CMake package without idlc/Generate.cmake; install cyclonedds-tools)")
endif()

# The generated C goes into this library with its own (C) flags: our -Werror set is C++ only.
idlc_generate(TARGET tether_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/tether.idl
              BASE_DIR ${PROJECT_SOURCE_DIR} WARNINGS no-implicit-extensibility)
get_target_property(_tether_idl_sources tether_idl INTERFACE_SOURCES)

# OpenSSL (libcrypto, found in cmake/TetherDependencies.cmake) checks the DDS Security files
# before Cyclone gets them.
tether_add_library(tether_protocol DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_common CycloneDDS::ddsc
  OpenSSL::Crypto)
target_sources(tether_protocol PRIVATE ${_tether_idl_sources})
add_dependencies(tether_protocol tether_idl_generate)
target_include_directories(tether_protocol PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tether>)
foreach(_src ${_tether_idl_sources})
  if(_src MATCHES "\\.h$")
    install(FILES ${_src} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tether/protocol/idl)
  endif()
endforeach()

tether_add_apps(DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS tether_protocol CLI11::CLI11)
