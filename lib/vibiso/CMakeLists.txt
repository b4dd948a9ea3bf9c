# One library per module; arrows point down: replay -> control -> ident -> scenario/plant/dsp/io
# -> core.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(dsp)
add_subdirectory(plant)
add_subdirectory(scenario)
add_subdirectory(ident)
add_subdirectory(control)
add_subdirectory(replay)
add_subdirectory(report)
