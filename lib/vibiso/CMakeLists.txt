# One library per module; arrows point down: scenario -> plant/io -> core.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(plant)
add_subdirectory(scenario)
add_subdirectory(ident)
