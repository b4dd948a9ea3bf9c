# The architecture's rules, checked: the layering of lib/vibiso (docs/architecture.md), and an
# algorithm library used on its own without the file-format libraries.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME architecture_layering
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py ${PROJECT_SOURCE_DIR})

add_executable(architecture_standalone_arx standalone_arx_test.cc)
target_link_libraries(architecture_standalone_arx PRIVATE vibiso::ident)
vibiso_use_pch(architecture_standalone_arx TEST)
add_test(NAME architecture_standalone_arx COMMAND architecture_standalone_arx)
# Its shared libraries must not include HDF5, toml++ (header-only, so never), matio, libsndfile
# or OpenSSL's libcrypto: the ident library links none of them.
add_test(NAME architecture_standalone_links_no_file_libraries
  COMMAND sh -c "! ldd \"$1\" | grep -E 'libhdf5|libmatio|libsndfile|libcrypto'" --
          $<TARGET_FILE:architecture_standalone_arx>)
