vibiso_test(NAME plant_test
  SOURCES c2d_test.cc simulate_test.cc frequency_response_test.cc uqp_test.cc
          naval_mount_test.cc hampton_test.cc hampton_lq_test.cc random_mimo_test.cc builtin_test.cc
  LIBS vibiso::plant)

# Prints the modal tables quoted in docs/plants.md (not a test; run by hand).
if(VIBISO_BUILD_TOOLS)
  add_executable(plant_modes plant_modes.cc)
  target_link_libraries(plant_modes PRIVATE vibiso::plant)
  vibiso_use_pch(plant_modes TEST)
endif()

# Fits naval-mount's parameters to Hatonen et al. 2007, Table 1 (not a test; run by hand, its
# output is the defaults in lib/vibiso/plant/naval_mount.h).
if(VIBISO_BUILD_TOOLS)
  add_executable(naval_mount_fit naval_mount_fit.cc)
  target_link_libraries(naval_mount_fit PRIVATE vibiso::plant Ceres::ceres)
endif()
